# Slip-aware planning experiment (`slipnav plan-eval`), ground tool.
add_library(slipnav_planning STATIC PlanEval.cpp)
target_link_libraries(slipnav_planning PUBLIC slipnav_planner slipnav_slip_map slipnav_slip_regressor slipnav_sim
  slipnav_terrain_tools slipnav_report slipnav_ground slipnav_cli)
