# CAN hardware abstraction: frame type and bus interface (backends in subfolders/files added here).
add_library(slipnav_can_iface INTERFACE)
target_link_libraries(slipnav_can_iface INTERFACE slipnav_base slipnav_warnings)

# Backends: loopback (fault injection), candump -L parser/formatter, log replay, log recording,
# SocketCAN. The component that turns bus events into framework events is components/can_monitor.
add_library(slipnav_can STATIC
  CandumpLog.cpp LoopbackCanBus.cpp CanLogReplayBus.cpp CanLogRecorder.cpp SocketCanBus.cpp)
target_link_libraries(slipnav_can PUBLIC slipnav_can_iface slipnav_base slipnav_os slipnav_warnings)

# libFuzzer helper (slipnav_add_fuzzer); see tests/fuzz/README.md. Defined here so that every
# folder processed after platform/can can add a fuzzer with one line.
include(${PROJECT_SOURCE_DIR}/tests/fuzz/SlipnavFuzz.cmake)
slipnav_add_fuzzer(NAME fuzz_candump SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_candump.cpp LIBS slipnav_can
  SEEDS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds/fuzz_candump)

slipnav_add_gtest(NAME test_can
  SOURCES test_candump.cpp test_loopback.cpp test_replay_record.cpp
  LIBS slipnav_can LABELS "unit")
slipnav_add_gtest(NAME test_can_noheap SOURCES test_can_noheap.cpp
  LIBS slipnav_can slipnav_counting_alloc LABELS "unit;noheap")
slipnav_add_gtest(NAME test_can_realdata SOURCES test_can_realdata.cpp
  LIBS slipnav_can LABELS "unit;realdata")

slipnav_add_bench(bench_can bench_can.cpp)
if(TARGET bench_can)
  target_link_libraries(bench_can PRIVATE slipnav_can)
endif()
if(TARGET test_can_realdata)
  target_compile_definitions(test_can_realdata PRIVATE SLIPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
