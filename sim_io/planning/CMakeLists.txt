# Slip-aware planning experiment (`slipnav plan-eval`), ground tool.
add_library(slipnav_planning STATIC PlanEval.cpp)
target_link_libraries(slipnav_planning PUBLIC slipnav_planner slipnav_slip_map slipnav_slip_regressor slipnav_sim
  slipnav_terrain_tools slipnav_report slipnav_ground slipnav_cli)

slipnav_add_gtest(NAME test_plan_eval SOURCES test_plan_eval.cpp LIBS slipnav_planning)
