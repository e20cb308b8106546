# The slipnav program: subcommands for replay, simulation, training, evaluation and the demo.

# CLI11 (Debian libcli11-dev, header-only, architecture-independent). A cross sysroot built before
# it was needed lacks it: the host's copy of the same headers is used then (copied into the build
# tree, so no host include directory reaches the cross compiler).
find_package(CLI11 2.1 CONFIG QUIET)
add_library(slipnav_cli11 INTERFACE)
if(CLI11_FOUND)
  target_link_libraries(slipnav_cli11 INTERFACE CLI11::CLI11)
elseif(EXISTS /usr/include/CLI/CLI.hpp)
  file(COPY /usr/include/CLI DESTINATION ${CMAKE_BINARY_DIR}/cli11-include)
  target_include_directories(slipnav_cli11 SYSTEM INTERFACE ${CMAKE_BINARY_DIR}/cli11-include)
else()
  message(FATAL_ERROR "slipnav: CLI11 missing: run toolchain/install-deps.sh (Debian libcli11-dev)")
endif()

# build_version(): regenerated on every build (cmake/SlipnavVersion.cmake), rewritten only on change.
set(_slipnav_version_cpp ${CMAKE_BINARY_DIR}/generated/Version.cpp)
set(_slipnav_version_cmd ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
  -DOUT=${_slipnav_version_cpp} -P ${PROJECT_SOURCE_DIR}/cmake/SlipnavVersion.cmake)
execute_process(COMMAND ${_slipnav_version_cmd})
add_custom_target(slipnav_version_stamp COMMAND ${_slipnav_version_cmd} BYPRODUCTS ${_slipnav_version_cpp} VERBATIM)
add_library(slipnav_version STATIC ${_slipnav_version_cpp})
add_dependencies(slipnav_version slipnav_version_stamp)
target_link_libraries(slipnav_version PUBLIC slipnav_warnings)

add_library(slipnav_cli STATIC Cli.cpp Dirs.cpp)
target_link_libraries(slipnav_cli PUBLIC slipnav_warnings slipnav_cli11 slipnav_version)

add_executable(slipnav main.cpp ReferenceRun.cpp)
target_link_libraries(slipnav PRIVATE slipnav_cli slipnav_ground slipnav_reference slipnav_framework
  slipnav_counting_alloc)
target_link_libraries(slipnav PRIVATE slipnav_slip_tools)
target_link_libraries(slipnav PRIVATE slipnav_run)
target_link_libraries(slipnav PRIVATE slipnav_stereo_tools)
target_link_libraries(slipnav PRIVATE slipnav_terrain_tools)
target_link_libraries(slipnav PRIVATE slipnav_vo_tools)
target_link_libraries(slipnav PRIVATE slipnav_sim_cli)
target_link_libraries(slipnav PRIVATE slipnav_replay)
target_link_libraries(slipnav PRIVATE slipnav_auto_learn)
target_link_libraries(slipnav PRIVATE slipnav_planning)
target_link_libraries(slipnav PRIVATE slipnav_sitl)
