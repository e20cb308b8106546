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
# A program with no subcommands (as slipnav-flight is): `simulate` on its own.
add_executable(cli_single_program single_program.cpp)
target_link_libraries(cli_single_program PRIVATE slipnav_cli slipnav_sim_cli)
add_test(NAME cli.single_program
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.py $<TARGET_FILE:cli_single_program>
  ${CMAKE_BINARY_DIR}/test-out/cli-single)
set_tests_properties(cli.single_program PROPERTIES LABELS unit TIMEOUT 60)
# The rover's own program (no subcommands): the same checks on its options.
if(TARGET slipnav-flight)
  add_test(NAME cli.slipnav_flight
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.py $<TARGET_FILE:slipnav-flight>
    ${CMAKE_BINARY_DIR}/test-out/cli-flight)
  set_tests_properties(cli.slipnav_flight PROPERTIES LABELS unit TIMEOUT 60)
endif()
