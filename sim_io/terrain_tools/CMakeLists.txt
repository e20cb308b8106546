# Ground tools of the terrain classifier: `slipnav train-terrain` and `slipnav eval-terrain`
# (training with k-means, data loaders with site split, evaluation metrics and confusion plot).
add_library(slipnav_terrain_tools STATIC TerrainTraining.cpp TerrainCascadeTraining.cpp TerrainCommands.cpp)
target_link_libraries(slipnav_terrain_tools PUBLIC slipnav_terrain slipnav_cli slipnav_ground
  opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(slipnav_terrain_tools SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Training/evaluation unit tests (synthetic textures) and the real-data floors (AI4Mars, Earth).
slipnav_add_gtest(NAME test_terrain_tools SOURCES test_terrain_tools.cpp
  LIBS slipnav_terrain_tools LABELS "unit")
if(NOT SLIPNAV_UNIT_TESTS_ONLY)
  slipnav_add_gtest(NAME test_terrain_realdata SOURCES test_terrain_realdata.cpp
    LIBS slipnav_terrain_tools LABELS "realdata;slow" TIMEOUT 600)
  target_compile_definitions(test_terrain_realdata PRIVATE
    SLIPNAV_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endif()

# Benchmark: our classifier against the naive texton search and the chapter-5 baselines.
slipnav_add_bench(bench_terrain ${PROJECT_SOURCE_DIR}/tests/bench/bench_terrain.cpp)
if(TARGET bench_terrain)
  target_link_libraries(bench_terrain PRIVATE slipnav_terrain_tools)
endif()
