# `slipnav learn-auto`: terrain learned from the rover's own slip (thesis chapter 3), ground side.
add_library(slipnav_auto_learn STATIC AutoEm.cpp AutoGate.cpp AutoMfa.cpp LearnAuto.cpp LearnAutoCommand.cpp DemoCommand.cpp)
target_link_libraries(slipnav_auto_learn PUBLIC slipnav_auto_terrain slipnav_lwpr slipnav_replay slipnav_terrain_tools slipnav_cli
  slipnav_ground slipnav_sim Eigen3::Eigen)

slipnav_add_gtest(NAME test_auto_em SOURCES test_auto_em.cpp LIBS slipnav_auto_learn LABELS "unit")
