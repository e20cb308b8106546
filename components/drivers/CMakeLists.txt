# Rover CAN drivers: CanRouter (poll + route + heartbeat monitor), wheel-encoder and IMU drivers,
# drive-command publisher. Flight code: no heap after init.
add_library(slipnav_drivers STATIC CanRouter.cpp WheelEncoderDriver.cpp ImuDriver.cpp DriveCommandPublisher.cpp
  DriverEvents.cpp)
target_link_libraries(slipnav_drivers PUBLIC slipnav_rover_can slipnav_framework slipnav_interfaces slipnav_can_iface)

slipnav_add_gtest(NAME test_drivers SOURCES test_drivers.cpp LIBS slipnav_drivers LABELS "unit")
slipnav_add_gtest(NAME test_drivers_noheap SOURCES test_drivers_noheap.cpp
  LIBS slipnav_drivers slipnav_counting_alloc LABELS "unit;noheap")
# End-to-end fault injection through the can-bus engineer's LoopbackCanBus.
slipnav_add_gtest(NAME test_drivers_faults SOURCES test_drivers_faults.cpp
  LIBS slipnav_drivers slipnav_can LABELS "unit")
# The simulator's path: encoded frames -> candump log -> CanLogReplayBus -> router -> drivers.
slipnav_add_gtest(NAME test_drivers_replay SOURCES test_drivers_replay.cpp
  LIBS slipnav_drivers slipnav_can LABELS "unit")
# A real foreign vehicle bus (../shared/data/can_logs/vehicle_candump.log) into the receive path.
slipnav_add_gtest(NAME test_drivers_realdata SOURCES test_drivers_realdata.cpp
  LIBS slipnav_drivers slipnav_can LABELS "unit;realdata")
if(TARGET test_drivers_realdata)
  target_compile_definitions(test_drivers_realdata PRIVATE SLIPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# libFuzzer target for the frame decoders and the drivers (built with SLIPNAV_FUZZ=ON / fuzz.smoke).
include(${PROJECT_SOURCE_DIR}/tests/fuzz/SlipnavFuzz.cmake)
slipnav_add_fuzzer(NAME fuzz_rover_decoders SOURCES fuzz_decoders.cpp LIBS slipnav_drivers slipnav_rover_can)

# Decode throughput: hand-written codec vs the generic DBC decoder, and the driver path.
slipnav_add_bench(bench_rover_can bench_rover_can.cpp)
if(TARGET bench_rover_can)
  target_link_libraries(bench_rover_can PRIVATE slipnav_drivers slipnav_rover_can slipnav_dbc)
  target_compile_definitions(bench_rover_can PRIVATE SLIPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
