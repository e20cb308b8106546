# Gravity-levelled, vehicle-centred elevation map with per-cell slopes (thesis 2.6.2).
add_library(slipnav_map STATIC ElevationMap.cpp SlopeScoring.cpp)
target_link_libraries(slipnav_map PUBLIC slipnav_framework slipnav_interfaces)

slipnav_add_gtest(NAME test_elevation_map SOURCES test_elevation_map.cpp LIBS slipnav_map LABELS "unit")
# Slope error per range band on the simulator's terrains (links the ground-side simulator).
if(NOT SLIPNAV_UNIT_TESTS_ONLY)
  slipnav_add_gtest(NAME test_map_sim_terrain SOURCES test_map_sim_terrain.cpp LIBS slipnav_map slipnav_sim
    LABELS "integration")
endif()
