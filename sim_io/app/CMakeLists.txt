# The slipnav program: subcommands for replay, simulation, training, evaluation and the demo.
add_library(slipnav_cli STATIC CliArgs.cpp)
target_link_libraries(slipnav_cli PUBLIC slipnav_warnings)

add_executable(slipnav main.cpp ReferenceRun.cpp)
target_link_libraries(slipnav PRIVATE slipnav_cli slipnav_ground slipnav_reference slipnav_framework
  slipnav_counting_alloc)
target_link_libraries(slipnav PRIVATE slipnav_slip_tools)
target_link_libraries(slipnav PRIVATE slipnav_run)
target_link_libraries(slipnav PRIVATE slipnav_stereo_tools)
target_link_libraries(slipnav PRIVATE slipnav_terrain_tools)
target_link_libraries(slipnav PRIVATE slipnav_sim_cli)
target_link_libraries(slipnav PRIVATE slipnav_replay)
target_link_libraries(slipnav PRIVATE slipnav_planning)
