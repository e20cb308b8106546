# libFuzzer targets. slipnav_add_fuzzer(NAME fuzz_x SOURCES src.cpp... LIBS lib... [SEEDS dir])
# builds a fuzzer only when SLIPNAV_FUZZ=ON with clang (the `fuzz` preset, or the fuzz.smoke test of
# the host build); otherwise it does nothing, so calls can stay in any CMakeLists.txt. The source
# defines extern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t). Every fuzzer is collected
# into the target slipnav_fuzzers and the list fuzzers.txt (name and seed folder) that the smoke run
# (tests/fuzz/run-fuzz-smoke.sh) executes. See tests/fuzz/README.md.
include_guard(GLOBAL)

function(slipnav_add_fuzzer)
  cmake_parse_arguments(F "" "NAME;SEEDS" "SOURCES;LIBS" ${ARGN})
  if(NOT SLIPNAV_FUZZ)
    return()
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(WARNING "SLIPNAV_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++): ${F_NAME} is not built")
    return()
  endif()
  set(flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_executable(${F_NAME} ${F_SOURCES})
  target_compile_options(${F_NAME} PRIVATE ${flags})
  target_link_options(${F_NAME} PRIVATE ${flags})
  target_link_libraries(${F_NAME} PRIVATE ${F_LIBS} slipnav_warnings)
  # Instrument the code under test too (coverage feedback and AddressSanitizer), once per library.
  foreach(lib ${F_LIBS})
    if(TARGET ${lib})
      get_target_property(done ${lib} SLIPNAV_FUZZ_INSTRUMENTED)
      get_target_property(type ${lib} TYPE)
      if(NOT done AND NOT type STREQUAL "INTERFACE_LIBRARY")
        target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
          -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
        set_target_properties(${lib} PROPERTIES SLIPNAV_FUZZ_INSTRUMENTED ON)
      endif()
    endif()
  endforeach()
  if(NOT F_SEEDS)
    set(F_SEEDS "-")
  endif()
  set_property(GLOBAL APPEND PROPERTY SLIPNAV_FUZZERS "${F_NAME}")
  set_property(GLOBAL PROPERTY SLIPNAV_FUZZ_SEEDS_${F_NAME} "${F_SEEDS}")
endfunction()
