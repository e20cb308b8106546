# Terrain learned from automatic supervision (thesis chapter 3) as it flies: the model file, the
# vision-only classifier over it and the per-component slip model.
add_library(slipnav_auto_terrain STATIC AutoTerrainModel.cpp AutoTerrain.cpp)
target_link_libraries(slipnav_auto_terrain PUBLIC slipnav_terrain slipnav_slip slipnav_framework slipnav_interfaces)

slipnav_add_gtest(NAME test_auto_terrain SOURCES test_auto_terrain.cpp
  LIBS slipnav_auto_terrain slipnav_counting_alloc LABELS "unit;noheap")
