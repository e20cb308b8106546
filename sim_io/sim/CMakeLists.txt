# Terrain simulator (ground tool, heap allowed, deterministic): terrain + classes, textures, stereo
# ray caster, rover kinematics with per-class slip, CAN through the rover codecs, truth; writes a
# recorded stream (sim_io/stream). `slipnav simulate` is SimulateCommand.cpp (library slipnav_sim_cli).
add_library(slipnav_sim STATIC Terrain.cpp Texture.cpp Renderer.cpp SlipModel.cpp SimRover.cpp Simulator.cpp)
target_link_libraries(slipnav_sim PUBLIC slipnav_stream slipnav_rover_can slipnav_interfaces
  opencv_core opencv_imgproc opencv_imgcodecs)

add_library(slipnav_sim_cli STATIC SimulateCommand.cpp)
target_link_libraries(slipnav_sim_cli PUBLIC slipnav_sim slipnav_cli)

if(NOT SLIPNAV_UNIT_TESTS_ONLY)
  slipnav_add_gtest(NAME test_sim SOURCES test_sim.cpp LIBS slipnav_sim LABELS "integration" TIMEOUT 120)
  slipnav_add_gtest(NAME test_sim_replay SOURCES test_sim_replay.cpp
    LIBS slipnav_sim slipnav_counting_alloc LABELS "integration;noheap" TIMEOUT 120)
endif()

slipnav_add_bench(bench_sim bench_sim.cpp)
if(TARGET bench_sim)
  target_link_libraries(bench_sim PRIVATE slipnav_sim)
endif()

if(NOT SLIPNAV_UNIT_TESTS_ONLY)
  slipnav_add_gtest(NAME test_sim_realdata SOURCES test_sim_realdata.cpp
    LIBS slipnav_sim LABELS "integration;realdata" TIMEOUT 120)
  if(TARGET test_sim_realdata)
    target_compile_definitions(test_sim_realdata PRIVATE SLIPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endif()
