# Integration tests of the slipnav program (label integration).
if(SLIPNAV_UNIT_TESTS_ONLY OR NOT SLIPNAV_BUILD_TESTS)
  return()
endif()
add_test(NAME integration.reference_replay
  COMMAND ${CMAKE_COMMAND} -DSLIPNAV=$<TARGET_FILE:slipnav> -DOUT=${CMAKE_BINARY_DIR}/test-out/reference
  -P ${CMAKE_CURRENT_SOURCE_DIR}/check_reference_replay.cmake)
set_tests_properties(integration.reference_replay PROPERTIES LABELS "integration;noheap" TIMEOUT 120)

# Simulate → train → learn → held-out replay twice, then the demo's stream-pose chain for the held-out
# floor (label slow: about 5-8 minutes).
add_test(NAME integration.replay_end_to_end
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay_e2e.sh $<TARGET_FILE:slipnav> ${CMAKE_BINARY_DIR}/test-out/replay_e2e)
set_tests_properties(integration.replay_end_to_end PROPERTIES LABELS "integration;noheap;slow" TIMEOUT 1500)

# `slipnav demo` (16 s traverses: the shortest in which the rover learns) twice into one folder:
# identical files.
add_test(NAME integration.demo_rerun
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_rerun.sh $<TARGET_FILE:slipnav> ${CMAKE_BINARY_DIR}/test-out/demo_rerun 16)
set_tests_properties(integration.demo_rerun PROPERTIES LABELS "integration" TIMEOUT 1200)

# Closed loop (`slipnav sitl`): one short drive per planner (geometric: stuck on the sand ridge;
# slip-aware with the simulator's curves: reaches a goal beside it), a re-run byte-identical, bad
# input refused or stopped with events. About a minute on 2 cores (terrain model trained first).
add_test(NAME integration.sitl_closed_loop
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sitl_closed_loop.sh $<TARGET_FILE:slipnav> ${CMAKE_BINARY_DIR}/test-out/sitl)
set_tests_properties(integration.sitl_closed_loop PROPERTIES LABELS "integration;noheap" TIMEOUT 600)
