# The onboard run mode: `slipnav run --config rover.yaml` (run loop on the monotonic clock,
# real-time setup, SIGINT/SIGTERM clean stop, recording). See OnboardRun.hpp.
add_library(slipnav_run STATIC OnboardRun.cpp RunCommand.cpp FlightProgram.cpp ImageDirCamera.cpp StereoHandoff.cpp
  AravisRunCamera.cpp)
target_link_libraries(slipnav_run PUBLIC slipnav_config slipnav_framework slipnav_ground slipnav_reference
  slipnav_cli slipnav_counting_alloc slipnav_os slipnav_flight slipnav_flight_setup slipnav_stream slipnav_can
  slipnav_camera_link Threads::Threads)
if(TARGET slipnav_camera_aravis)  # camera.source aravis (host builds; refused where Aravis is absent)
  target_link_libraries(slipnav_run PUBLIC slipnav_camera_aravis)
endif()

# The rover's program: the run mode alone (platform + components + run-mode setup).
add_executable(slipnav-flight FlightMain.cpp)
target_link_libraries(slipnav-flight PRIVATE slipnav_run slipnav_warnings)

slipnav_add_gtest(NAME test_onboard_run SOURCES test_onboard_run.cpp LIBS slipnav_run LABELS "unit;noheap")
slipnav_add_gtest(NAME test_image_dir_camera SOURCES test_image_dir_camera.cpp LIBS slipnav_run LABELS "unit")

if(SLIPNAV_BUILD_TESTS AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  # The program end to end: a bad config is refused naming the key; SIGTERM stops a run cleanly
  # with every log flushed and zero heap allocations after init.
  add_test(NAME integration.run_config_and_sigterm
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_run.sh $<TARGET_FILE:slipnav> ${CMAKE_BINARY_DIR}/test-out/run
      ${PROJECT_SOURCE_DIR}/toolchain/rover.yaml)
  set_tests_properties(integration.run_config_and_sigterm PROPERTIES LABELS "integration;noheap" TIMEOUT 60)
  # slipnav-flight holds no simulator, replay, training, planning or plotting code, and checks the
  # shipped rover.yaml.
  add_test(NAME flight.binary_symbols
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_flight_binary.sh $<TARGET_FILE:slipnav-flight>
      ${PROJECT_SOURCE_DIR}/toolchain/rover.yaml ${CMAKE_BINARY_DIR}/test-out/flight-binary)
  set_tests_properties(flight.binary_symbols PROPERTIES LABELS "unit" TIMEOUT 120)
endif()
