# Fuzzing: the libFuzzer targets registered with slipnav_add_fuzzer() anywhere in the tree
# (SlipnavFuzz.cmake; README.md says how to add one), and the short smoke run in `make test`.
include(${PROJECT_SOURCE_DIR}/tests/fuzz/SlipnavFuzz.cmake)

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

# Host build: configure + build the fuzzers with clang in a separate folder, run each one for
# FUZZ_SECONDS (skips with code 77 when clang / libFuzzer are missing).
if(SLIPNAV_BUILD_TESTS AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  set(SLIPNAV_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzzer runs in the fuzz.smoke test")
  add_test(NAME fuzz.smoke
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-fuzz-smoke.sh ${PROJECT_SOURCE_DIR}
      ${CMAKE_BINARY_DIR}/fuzz-smoke ${SLIPNAV_FUZZ_SECONDS})
  set_tests_properties(fuzz.smoke PROPERTIES LABELS "fuzz" SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
