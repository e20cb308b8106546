# Fuzzing: the libFuzzer targets registered with slipnav_add_fuzzer() anywhere in the tree
# (SlipnavFuzz.cmake; README.md says how to add one), and the short smoke run in `make test`.
include(${PROJECT_SOURCE_DIR}/tests/fuzz/SlipnavFuzz.cmake)

# The file formats the rover and the ground tools read (each with its seeds in seeds/<name>/).
set(_d ${CMAKE_CURRENT_SOURCE_DIR})
# (Readers inside large libraries are compiled in directly: slipnav_replay and slipnav_stereo pull in
# code clang does not build, GCC vector builtins.)
slipnav_add_fuzzer(NAME fuzz_stream SOURCES ${_d}/fuzz_stream.cpp ${PROJECT_SOURCE_DIR}/sim_io/replay/Truth.cpp
  LIBS slipnav_stream slipnav_evaluation opencv_imgcodecs)
slipnav_add_fuzzer(NAME fuzz_rover_config SOURCES ${_d}/fuzz_rover_config.cpp LIBS slipnav_config)
slipnav_add_fuzzer(NAME fuzz_terrain_model SOURCES ${_d}/fuzz_terrain_model.cpp LIBS slipnav_terrain)
slipnav_add_fuzzer(NAME fuzz_terrain_cascade SOURCES ${_d}/fuzz_terrain_cascade.cpp LIBS slipnav_terrain)
slipnav_add_fuzzer(NAME fuzz_slip_model SOURCES ${_d}/fuzz_slip_model.cpp
  LIBS slipnav_slip_regressor slipnav_lwpr slipnav_os)
slipnav_add_fuzzer(NAME fuzz_calibration SOURCES ${_d}/fuzz_calibration.cpp
  ${PROJECT_SOURCE_DIR}/components/stereo/StereoCalibration.cpp LIBS slipnav_stream)
slipnav_add_fuzzer(NAME fuzz_image_list SOURCES ${_d}/fuzz_image_list.cpp LIBS slipnav_image_list opencv_core)
slipnav_add_fuzzer(NAME fuzz_png SOURCES ${_d}/fuzz_png.cpp LIBS slipnav_stream)
slipnav_add_fuzzer(NAME fuzz_dbc SOURCES ${_d}/fuzz_dbc.cpp LIBS slipnav_dbc)
slipnav_add_fuzzer(NAME fuzz_vo SOURCES ${_d}/fuzz_vo.cpp LIBS slipnav_vo)
slipnav_add_fuzzer(NAME fuzz_auto_terrain_model SOURCES ${_d}/fuzz_auto_terrain_model.cpp
  ${PROJECT_SOURCE_DIR}/components/auto_terrain/AutoTerrainModel.cpp LIBS slipnav_terrain)

if(SLIPNAV_FUZZ)
  # tests/ is processed after platform/, components/ and sim_io/: every fuzzer is known by now.
  get_property(fuzzers GLOBAL PROPERTY SLIPNAV_FUZZERS)
  add_custom_target(slipnav_fuzzers)
  set(listing "")
  foreach(f ${fuzzers})
    add_dependencies(slipnav_fuzzers ${f})
    get_property(seeds GLOBAL PROPERTY SLIPNAV_FUZZ_SEEDS_${f})
    string(APPEND listing "${f} ${seeds}\n")
  endforeach()
  file(WRITE ${CMAKE_BINARY_DIR}/fuzzers.txt "${listing}")
  return()
endif()

# The binary seeds (small valid model files) come from this program (tests/fuzz/seeds/README.md).
if(SLIPNAV_BUILD_TESTS AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  add_executable(fuzz_seed_writer write_seeds.cpp)
  target_link_libraries(fuzz_seed_writer PRIVATE slipnav_auto_terrain slipnav_terrain slipnav_slip_regressor slipnav_os slipnav_warnings)
endif()

# Host build: configure + build the fuzzers with clang in a separate folder, run each one for
# FUZZ_SECONDS (skips with code 77 when clang / libFuzzer are missing).
if(SLIPNAV_BUILD_TESTS AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  set(SLIPNAV_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzzer runs in the fuzz.smoke test")
  add_test(NAME fuzz.smoke
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-fuzz-smoke.sh ${PROJECT_SOURCE_DIR}
      ${CMAKE_BINARY_DIR}/fuzz-smoke ${SLIPNAV_FUZZ_SECONDS})
  set_tests_properties(fuzz.smoke PROPERTIES LABELS "fuzz" SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
