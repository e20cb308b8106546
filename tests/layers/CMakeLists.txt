# The layer rules (platform/ → components/ → sim_io/, one way) on every source file's includes.
if(NOT SLIPNAV_BUILD_TESTS)
  return()
endif()
add_test(NAME layers.include_rules COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check-include-rules.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layers.include_rules PROPERTIES LABELS "unit" TIMEOUT 60)
