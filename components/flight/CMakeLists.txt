# The flight topology and its glue stages (perception, slip learning, slip prediction).
add_library(slipnav_flight STATIC DriveCommandMonitor.cpp PoseSource.cpp PerceptionStage.cpp SlipLearning.cpp
  SlipPredictionStage.cpp PlannerStage.cpp PathFollower.cpp SlipCheck.cpp PosePropagator.cpp VoStage.cpp FlightSystem.cpp)
target_link_libraries(slipnav_flight PUBLIC slipnav_framework slipnav_interfaces slipnav_drivers slipnav_rover_can
  slipnav_stereo slipnav_map slipnav_image_ring slipnav_patch_index slipnav_slip slipnav_slip_map slipnav_slip_regressor
  slipnav_can_monitor slipnav_planner slipnav_vo)

slipnav_add_gtest(NAME test_flight_system SOURCES test_flight_system.cpp
  LIBS slipnav_flight slipnav_can slipnav_counting_alloc LABELS "unit;noheap")
slipnav_add_gtest(NAME test_slip_learning SOURCES test_slip_learning.cpp
  LIBS slipnav_flight slipnav_counting_alloc LABELS "unit;noheap")
slipnav_add_gtest(NAME test_navigation SOURCES test_navigation.cpp
  LIBS slipnav_flight slipnav_counting_alloc LABELS "unit;noheap")
slipnav_add_gtest(NAME test_slip_check SOURCES test_slip_check.cpp LIBS slipnav_flight slipnav_counting_alloc
  LABELS "unit;noheap")
slipnav_add_gtest(NAME test_pose_propagator SOURCES test_pose_propagator.cpp LIBS slipnav_flight slipnav_counting_alloc
  LABELS "unit;noheap")
slipnav_add_gtest(NAME test_vo_stage SOURCES test_vo_stage.cpp LIBS slipnav_flight slipnav_counting_alloc
  LABELS "unit;noheap")

# The VO member's cost (label timing, callgrind): each 2400-unit run of a tracked 320x240 frame
# (the probe counts run 2, the most expensive: 3.97 M) must stay under the 4.08 ms it is charged
# (2400 x 1.7 us) on the 1 GIPS model core, and the whole frame under 40 M instructions (docs/vo.md).
if(SLIPNAV_BUILD_TESTS AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  add_executable(vo_stage_timing_probe vo_stage_timing_probe.cpp)
  target_link_libraries(vo_stage_timing_probe PRIVATE slipnav_flight slipnav_warnings)
  add_test(NAME timing.vo_member_cycle_instructions
    COMMAND ${PROJECT_SOURCE_DIR}/tests/timing/callgrind-budget.sh $<TARGET_FILE:vo_stage_timing_probe> cycle
      500000 4080000)
  add_test(NAME timing.vo_member_frame_instructions
    COMMAND ${PROJECT_SOURCE_DIR}/tests/timing/callgrind-budget.sh $<TARGET_FILE:vo_stage_timing_probe> frame
      10000000 40000000)
  set_tests_properties(timing.vo_member_cycle_instructions timing.vo_member_frame_instructions
    PROPERTIES LABELS "timing" TIMEOUT 300)
endif()
