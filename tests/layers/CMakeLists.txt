# The layer rules (platform/ → components/ → sim_io/, one way) on every source file's includes.
if(NOT SLIPNAV_BUILD_TESTS)
  return()
endif()
add_test(NAME layers.include_rules COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check-include-rules.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layers.include_rules PROPERTIES LABELS "unit" TIMEOUT 60)
# Short functions in flight code (components/, platform/): none over 100 lines.
add_test(NAME layers.function_length COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check-function-length.py ${PROJECT_SOURCE_DIR} 100)
set_tests_properties(layers.function_length PROPERTIES LABELS "unit" TIMEOUT 60)
