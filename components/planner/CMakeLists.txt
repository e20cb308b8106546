# Grid planner (A*) over geometric + slip cost, and the pricing rule of a cell.
add_library(slipnav_planner STATIC GridPlanner.cpp TraversalCost.cpp CostToGoMemory.cpp)
target_link_libraries(slipnav_planner PUBLIC slipnav_framework slipnav_slip_map)

slipnav_add_gtest(NAME test_planner SOURCES test_planner.cpp LIBS slipnav_planner slipnav_counting_alloc
  LABELS "unit;noheap")
