# `slipnav replay`: the flight topology over a recorded stream, scoring and reports (ground side).
add_library(slipnav_evaluation STATIC Evaluation.cpp)
target_link_libraries(slipnav_evaluation PUBLIC slipnav_interfaces slipnav_slip_map)

add_library(slipnav_replay STATIC Replay.cpp ReplayFigures.cpp Truth.cpp SimTerrainTraining.cpp ReplayCommands.cpp DemoClosedLoop.cpp)
target_link_libraries(slipnav_replay PUBLIC slipnav_evaluation slipnav_auto_terrain slipnav_flight slipnav_flight_setup slipnav_terrain slipnav_terrain_tools
  slipnav_stream slipnav_sim slipnav_report slipnav_ground slipnav_cli slipnav_counting_alloc slipnav_planning slipnav_sitl
  Threads::Threads)

slipnav_add_gtest(NAME test_evaluation SOURCES test_evaluation.cpp LIBS slipnav_evaluation)
slipnav_add_gtest(NAME test_sim_terrain_training SOURCES test_sim_terrain_training.cpp LIBS slipnav_replay)
