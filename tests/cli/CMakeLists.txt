# The command line of every slipnav program (label unit): unknown options, missing values, wrong
# types and out-of-range values refused with exit 2 and the option named, --help, --version, the
# bash completion. The subcommand list comes from the program itself (--list-commands).
if(NOT SLIPNAV_BUILD_TESTS OR CMAKE_CROSSCOMPILING OR NOT TARGET slipnav)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME cli.every_subcommand
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.py $<TARGET_FILE:slipnav>
  ${CMAKE_BINARY_DIR}/test-out/cli)
set_tests_properties(cli.every_subcommand PROPERTIES LABELS unit TIMEOUT 120)
