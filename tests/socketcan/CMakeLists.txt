# Real-kernel SocketCAN tests (label socketcan): test_socketcan runs inside user-mode-linux against
# vcan0 (run-in-uml.sh boots it, loads can/can-raw/can-dev/vcan, passes the result out through a
# file). Each CTest test boots UML once (~3 s idle, ~15 s on a loaded machine) and runs a gtest filter. Skips (77) when the machine
# cannot boot UML; SLIPNAV_REQUIRE_UML=1 (.ci/run) makes that, or a failed module load or vcan0, a failure.
if(SLIPNAV_UNIT_TESTS_ONLY OR NOT SLIPNAV_BUILD_TESTS)
  return()
endif()
add_executable(test_socketcan test_socketcan.cpp)
target_link_libraries(test_socketcan PRIVATE slipnav_can slipnav_counting_alloc GTest::gtest GTest::gtest_main
  Threads::Threads slipnav_warnings)

set(_uml ${CMAKE_CURRENT_SOURCE_DIR}/run-in-uml.sh)
set(_out ${CMAKE_BINARY_DIR}/test-out/socketcan)
# Two boots: the backend + can-utils interop tests, and the reception benchmark.
foreach(suite backend bench)
  if(suite STREQUAL "backend")
    set(_filter "SocketCan.*:Interop.*")
  else()
    set(_filter "RxBench.*")
  endif()
  add_test(NAME socketcan.${suite}
    COMMAND bash ${_uml} ${_out}/${suite} 100 $<TARGET_FILE:test_socketcan> --gtest_filter=${_filter}
      --gtest_output=xml:${_out}/${suite}/results.xml)
  set_tests_properties(socketcan.${suite} PROPERTIES LABELS "socketcan" SKIP_RETURN_CODE 77 TIMEOUT 120
    SKIP_REGULAR_EXPRESSION "${SLIPNAV_GTEST_SKIPPED}")
endforeach()
# The 8,000 frames/s run needs the CPU to itself.
set_tests_properties(socketcan.bench PROPERTIES RUN_SERIAL TRUE)

# The onboard program on real SocketCAN: `slipnav run` inside UML on vcan0, CAN played by canplayer
# from a simulated stream's can.log, images from its directory; no frame lost, slip predictions
# agree with `slipnav replay` of the same stream (run_vs_replay.sh, compare_run_replay.py).
add_test(NAME socketcan.run_vs_replay
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_vs_replay.sh $<TARGET_FILE:slipnav> ${_out}/run_vs_replay ${_uml})
set_tests_properties(socketcan.run_vs_replay PROPERTIES LABELS "socketcan" SKIP_RETURN_CODE 77 TIMEOUT 420
  RUN_SERIAL TRUE)

# rover.yaml's navigation on: `slipnav run` plans and sends its own DRIVE_CMD frames on vcan0; off:
# none (run_navigation.sh; two short runs in one boot).
add_test(NAME socketcan.run_navigation
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_navigation.sh $<TARGET_FILE:slipnav> ${_out}/run_navigation ${_uml})
set_tests_properties(socketcan.run_navigation PROPERTIES LABELS "socketcan" SKIP_RETURN_CODE 77 TIMEOUT 300
  RUN_SERIAL TRUE)
