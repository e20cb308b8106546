# Slip prediction (mixture over terrain classes) and the slip map / slip cost for the planner.
add_library(slipnav_slip_map STATIC SlipPredictor.cpp SlipMap.cpp)
target_link_libraries(slipnav_slip_map PUBLIC slipnav_framework slipnav_interfaces)

slipnav_add_gtest(NAME test_slip_map SOURCES test_slip_map.cpp LIBS slipnav_slip_map slipnav_counting_alloc
  LABELS "unit;noheap")
