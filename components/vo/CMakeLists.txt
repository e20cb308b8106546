# Stereo visual odometry: own corner detector, Lucas-Kanade tracker and stereo matcher over fixed
# buffers, 3-point RANSAC + Gauss-Newton motion (Eigen fixed-size), keyframes, failure verdicts.
add_library(slipnav_vo STATIC Pyramid.cpp CoarseShift.cpp CornerDetector.cpp MotionEstimator.cpp VisualOdometry.cpp)
target_link_libraries(slipnav_vo PUBLIC slipnav_framework slipnav_interfaces)
target_compile_options(slipnav_vo PRIVATE $<$<CONFIG:Release>:-O3>)

slipnav_add_gtest(NAME test_vo SOURCES test_vo.cpp LIBS slipnav_vo)
slipnav_add_gtest(NAME test_noheap_vo SOURCES test_noheap_vo.cpp LIBS slipnav_vo slipnav_counting_alloc
  LABELS "noheap")

# Instructions of one tracked 320x240 frame (label timing), counted by callgrind: 18.7 M measured
# (charged 13.4 k units, ~1.4 k instructions a unit). With the stereo pipeline's ~140 M a frame
# that is VO + stereo at ~6 Hz on the 1 GIPS model core; the budget keeps it above 2 Hz with room.
if(SLIPNAV_BUILD_TESTS AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  add_executable(vo_timing_probe vo_timing_probe.cpp)
  target_link_libraries(vo_timing_probe PRIVATE slipnav_vo slipnav_warnings)
  add_test(NAME timing.vo_frame_instructions
    COMMAND ${PROJECT_SOURCE_DIR}/tests/timing/callgrind-budget.sh $<TARGET_FILE:vo_timing_probe> frame
      10000000 40000000)
  set_tests_properties(timing.vo_frame_instructions PROPERTIES LABELS "timing" TIMEOUT 300)
  # A frame after a sudden 16-degree turn: the lost tracks' LK runs, the coarse shift search and the
  # re-tracking (docs/vo.md: ~102 M measured, charged 56.4 k units).
  add_test(NAME timing.vo_turn_frame_instructions
    COMMAND ${PROJECT_SOURCE_DIR}/tests/timing/callgrind-budget.sh $<TARGET_FILE:vo_timing_probe> turn
      50000000 160000000)
  set_tests_properties(timing.vo_turn_frame_instructions PROPERTIES LABELS "timing" TIMEOUT 300)
endif()
