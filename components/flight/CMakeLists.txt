# The flight topology and its glue stages (perception, slip learning, slip prediction).
add_library(slipnav_flight STATIC DriveCommandMonitor.cpp PoseSource.cpp PerceptionStage.cpp SlipLearning.cpp
  SlipPredictionStage.cpp PlannerStage.cpp PathFollower.cpp VoStage.cpp FlightSystem.cpp)
target_link_libraries(slipnav_flight PUBLIC slipnav_framework slipnav_interfaces slipnav_drivers slipnav_rover_can
  slipnav_stereo slipnav_map slipnav_image_ring slipnav_patch_index slipnav_slip slipnav_slip_map slipnav_slip_regressor
  slipnav_can_monitor slipnav_planner slipnav_vo)

slipnav_add_gtest(NAME test_flight_system SOURCES test_flight_system.cpp
  LIBS slipnav_flight slipnav_can slipnav_counting_alloc LABELS "unit;noheap")
slipnav_add_gtest(NAME test_navigation SOURCES test_navigation.cpp
  LIBS slipnav_flight slipnav_counting_alloc LABELS "unit;noheap")
slipnav_add_gtest(NAME test_vo_stage SOURCES test_vo_stage.cpp LIBS slipnav_flight slipnav_counting_alloc
  LABELS "unit;noheap")
