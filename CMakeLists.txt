cmake_minimum_required(VERSION 3.22)
project(slipnav VERSION 0.1.0 LANGUAGES C CXX)

# slipnav: flight software predicting rover slip from vision (Angelova 2008).
# Flight code lives in components/ and platform/; ground tools and the CLI in sim_io/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE OFF)

option(SLIPNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SLIPNAV_BUILD_TESTS "Build the tests" ON)
option(SLIPNAV_BUILD_BENCH "Build the benchmarks" ON)
option(SLIPNAV_FUZZ "Build libFuzzer targets (clang only)" OFF)
option(SLIPNAV_UNIT_TESTS_ONLY "Only unit tests (sanitizer / cross builds)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d video)

# Warnings as errors on project code, via an interface target every project target links.
add_library(slipnav_warnings INTERFACE)
target_compile_options(slipnav_warnings INTERFACE -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor
  -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference -Wformat=2)
target_include_directories(slipnav_warnings INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_features(slipnav_warnings INTERFACE cxx_std_17)
# Flight code never throws across component boundaries; exceptions stay enabled for OpenCV's sake
# at init and in ground tools, where they are caught at the call site.

if(SLIPNAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(SLIPNAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# What a skipped gtest prints; every CTest test that runs gtests (directly or through a script)
# sets SKIP_REGULAR_EXPRESSION to it, scripts that cannot run exit 77 (SKIP_RETURN_CODE).
set(SLIPNAV_GTEST_SKIPPED "\\[  SKIPPED \\] ")

# Helper: add a GoogleTest executable and register it with CTest under the given labels.
#   slipnav_add_gtest(NAME name SOURCES a.cpp ... LIBS lib ... LABELS unit ... [TIMEOUT s])
function(slipnav_add_gtest)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT SLIPNAV_BUILD_TESTS)
    return()
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main slipnav_warnings)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  # Tests are found in the sources at configure time (gtest_add_tests), so their labels can be a
  # list (gtest_discover_tests flattens list-valued properties) and cross builds need no
  # discovery run under the emulator. Every TEST/TEST_F becomes one CTest test.
  gtest_add_tests(TARGET ${T_NAME} SOURCES ${T_SOURCES} TEST_LIST T_TESTS)
  # A GTEST_SKIP exits 0: the skip regex makes CTest report it as skipped, not passed (.ci/run
  # fails on any skip not on its allow-list).
  if(T_TESTS)
    set_tests_properties(${T_TESTS} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
      SKIP_REGULAR_EXPRESSION "${SLIPNAV_GTEST_SKIPPED}")
  endif()
endfunction()

# Helper: a Google Benchmark program (built only with SLIPNAV_BUILD_BENCH; run by `make bench`).
if(SLIPNAV_BUILD_BENCH AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  find_package(benchmark REQUIRED)
endif()
# Every program is also registered as the CTest test bench.<name without bench_>_smoke (label
# bench): one short repetition, failed when a benchmark reports an error (SkipWithError prints
# "ERROR OCCURRED" and exits 0).
function(slipnav_add_bench name)
  if(NOT SLIPNAV_BUILD_BENCH OR SLIPNAV_UNIT_TESTS_ONLY)
    return()
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE benchmark::benchmark slipnav_warnings)
  if(SLIPNAV_BUILD_TESTS)
    string(REGEX REPLACE "^bench_" "" short ${name})
    add_test(NAME bench.${short}_smoke COMMAND ${name} --benchmark_min_time=0.01)
    set_tests_properties(bench.${short}_smoke PROPERTIES LABELS "bench" TIMEOUT 300
      FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
  endif()
endfunction()

# Each folder that holds a CMakeLists.txt is one target (or a few); they are picked up in a fixed
# (sorted) order so that adding a component needs no edit here.
function(slipnav_add_subdirs parent)
  file(GLOB children RELATIVE ${PROJECT_SOURCE_DIR}/${parent} ${PROJECT_SOURCE_DIR}/${parent}/*)
  list(SORT children)
  foreach(child ${children})
    if(EXISTS ${PROJECT_SOURCE_DIR}/${parent}/${child}/CMakeLists.txt)
      add_subdirectory(${parent}/${child})
    endif()
  endforeach()
endfunction()

slipnav_add_subdirs(platform)
slipnav_add_subdirs(components)
slipnav_add_subdirs(sim_io)
slipnav_add_subdirs(tests)

# Install rules and the Debian package (CPack): cmake/SlipnavPackaging.cmake.
include(cmake/SlipnavPackaging.cmake)
