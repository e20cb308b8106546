# Map-cell patch index: per-cell image observations, lazy patch cut and classification (thesis 2.7).
add_library(slipnav_patch_index STATIC MapCellIndex.cpp)
target_link_libraries(slipnav_patch_index PUBLIC slipnav_map slipnav_image_ring slipnav_framework slipnav_interfaces)

slipnav_add_gtest(NAME test_map_cell_index SOURCES test_map_cell_index.cpp LIBS slipnav_patch_index LABELS "unit")
