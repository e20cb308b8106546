# CanBusMonitor: the component that turns a CAN backend's bus events into framework events and
# health inputs (platform/can holds the backends). Flight code: no heap after init.
add_library(slipnav_can_monitor STATIC CanBusMonitor.cpp)
target_link_libraries(slipnav_can_monitor PUBLIC slipnav_framework slipnav_can slipnav_warnings)

slipnav_add_gtest(NAME test_can_monitor SOURCES test_can_monitor.cpp
  LIBS slipnav_can_monitor slipnav_counting_alloc LABELS "unit;noheap")
