# Stereo: rectification over fixed maps, census/SGM dense matching, reprojection to the levelled
# rover frame. OpenCV only computes the rectification maps at init (and is the reference in tests).
# The calibration file reader on its own: the stream reader (sim_io/stream) uses it too.
add_library(slipnav_calibration_yaml STATIC CalibrationYaml.cpp)
target_link_libraries(slipnav_calibration_yaml PUBLIC slipnav_base slipnav_warnings)
add_library(slipnav_stereo STATIC SgmMatcher.cpp Rectifier.cpp Reprojector.cpp StereoPipeline.cpp
  StereoCalibration.cpp)
target_link_libraries(slipnav_stereo PUBLIC slipnav_framework slipnav_interfaces slipnav_calibration_yaml opencv_core
  opencv_calib3d)
# The matcher's inner loops are written for the vectoriser (generic vectors, fixed trip counts).
target_compile_options(slipnav_stereo PRIVATE $<$<CONFIG:Release>:-O3> $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)

slipnav_add_gtest(NAME test_stereo SOURCES test_sgm_matcher.cpp test_rectifier.cpp test_reprojector.cpp
  test_calibration_yaml.cpp
  LIBS slipnav_stereo opencv_imgproc)
slipnav_add_gtest(NAME test_noheap_stereo SOURCES test_noheap_stereo.cpp
  LIBS slipnav_stereo slipnav_counting_alloc LABELS "noheap")

# Instruction budgets of one scheduler slice (label timing), counted by callgrind.
if(SLIPNAV_BUILD_TESTS AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  add_executable(stereo_timing_probe stereo_timing_probe.cpp)
  target_link_libraries(stereo_timing_probe PRIVATE slipnav_stereo slipnav_warnings)
  # 18 matched rows of 320 x 48 disparities: ~10.0 M instructions (~36 per pixel and disparity:
  # census, Hamming costs, 3x3 box, 5 paths, winner, uniqueness, left-right check, median);
  # ~8 M when the opt-in AVX2 clone is used.
  add_test(NAME timing.stereo_match_slice_instructions
    COMMAND ${PROJECT_SOURCE_DIR}/tests/timing/callgrind-budget.sh $<TARGET_FILE:stereo_timing_probe> match
      6000000 13000000)
  # 54 rectified row pairs of 320 pixels: ~1.36 M instructions (~20 a pixel).
  add_test(NAME timing.stereo_rectify_slice_instructions
    COMMAND ${PROJECT_SOURCE_DIR}/tests/timing/callgrind-budget.sh $<TARGET_FILE:stereo_timing_probe> rectify
      800000 2000000)
  set_tests_properties(timing.stereo_match_slice_instructions timing.stereo_rectify_slice_instructions
    PROPERTIES LABELS "timing" TIMEOUT 300)
endif()
