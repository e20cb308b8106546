# Deterministic timing tests (label timing): scheduling on the simulated clock and instruction
# budgets counted by callgrind. Never wall time.
if(SLIPNAV_UNIT_TESTS_ONLY OR NOT SLIPNAV_BUILD_TESTS)
  return()
endif()
add_executable(timing_probe timing_probe.cpp)
target_link_libraries(timing_probe PRIVATE slipnav_framework slipnav_reference slipnav_warnings)

# Scheduler unit tests on the simulated clock carry the timing label too.
add_test(NAME timing.scheduler_sim_clock COMMAND test_framework --gtest_filter=Scheduler*)
set_tests_properties(timing.scheduler_sim_clock PROPERTIES LABELS "timing"
  SKIP_REGULAR_EXPRESSION "${SLIPNAV_GTEST_SKIPPED}")

# One cycle of 1000 filter samples: about 30-40 instructions a sample (budget check, 3-tap filter, running sum) plus scheduler overhead.
add_test(NAME timing.reference_cycle_instructions
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/callgrind-budget.sh $<TARGET_FILE:timing_probe> cycle 20000 60000)
# A tick with nothing due: the scheduler's own overhead stays small.
add_test(NAME timing.idle_tick_instructions
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/callgrind-budget.sh $<TARGET_FILE:timing_probe> idle 10 400)
set_tests_properties(timing.reference_cycle_instructions timing.idle_tick_instructions
  PROPERTIES LABELS "timing" TIMEOUT 300)

# The cost model against callgrind: every flight member's charged simulated time covers the
# instructions its steps really took, over an 8 s replay with images (tests/timing/cost_model.sh).
add_test(NAME timing.cost_model COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cost_model.sh $<TARGET_FILE:slipnav>
  ${CMAKE_BINARY_DIR}/test-out/cost_model)
set_tests_properties(timing.cost_model PROPERTIES LABELS "timing" TIMEOUT 600)
# The same with the texton model flown alone (no cascade): admitted on its estimate, charged what
# it counted, and no deadline overrun.
add_test(NAME timing.cost_model_texton COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cost_model.sh $<TARGET_FILE:slipnav>
  ${CMAKE_BINARY_DIR}/test-out/cost_model_texton texton)
set_tests_properties(timing.cost_model_texton PROPERTIES LABELS "timing" TIMEOUT 600)
