# Integration tests of the slipnav program (label integration).
if(SLIPNAV_UNIT_TESTS_ONLY OR NOT SLIPNAV_BUILD_TESTS)
  return()
endif()
add_test(NAME integration.reference_replay
  COMMAND ${CMAKE_COMMAND} -DSLIPNAV=$<TARGET_FILE:slipnav> -DOUT=${CMAKE_BINARY_DIR}/test-out/reference
  -P ${CMAKE_CURRENT_SOURCE_DIR}/check_reference_replay.cmake)
set_tests_properties(integration.reference_replay PROPERTIES LABELS "integration;noheap" TIMEOUT 120)
