# Rover CAN drivers: CanRouter (poll + route + heartbeat monitor), wheel-encoder and IMU drivers,
# drive-command publisher. Flight code: no heap after init.
add_library(slipnav_drivers STATIC CanRouter.cpp WheelEncoderDriver.cpp ImuDriver.cpp DriveCommandPublisher.cpp)
target_link_libraries(slipnav_drivers PUBLIC slipnav_rover_can slipnav_framework slipnav_interfaces slipnav_can_iface)

slipnav_add_gtest(NAME test_drivers SOURCES test_drivers.cpp LIBS slipnav_drivers LABELS "unit")
slipnav_add_gtest(NAME test_drivers_noheap SOURCES test_drivers_noheap.cpp
  LIBS slipnav_drivers slipnav_counting_alloc LABELS "unit;noheap")
# End-to-end fault injection through the can-bus engineer's LoopbackCanBus.
slipnav_add_gtest(NAME test_drivers_faults SOURCES test_drivers_faults.cpp
  LIBS slipnav_drivers slipnav_can LABELS "unit")
