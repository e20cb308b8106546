# Terrain classification (thesis 2.8): texton histograms, chi-square k-NN per range band, model file;
# the cascade of cheap stages before it (thesis chapter 5).
add_library(slipnav_terrain STATIC TerrainFeatures.cpp TerrainModel.cpp TerrainClassifier.cpp TerrainCascade.cpp)
target_link_libraries(slipnav_terrain PUBLIC slipnav_framework)

slipnav_add_gtest(NAME test_terrain SOURCES test_terrain.cpp
  LIBS slipnav_terrain slipnav_counting_alloc LABELS "unit;noheap")
slipnav_add_gtest(NAME test_terrain_cascade SOURCES test_terrain_cascade.cpp
  LIBS slipnav_terrain slipnav_counting_alloc LABELS "unit;noheap")
