# Map-cell patch index: per-cell image observations, lazy patch cut and classification (thesis 2.7).
add_library(slipnav_patch_index STATIC MapCellIndex.cpp)
target_link_libraries(slipnav_patch_index PUBLIC slipnav_map slipnav_image_ring slipnav_framework slipnav_interfaces)

slipnav_add_gtest(NAME test_map_cell_index SOURCES test_map_cell_index.cpp LIBS slipnav_patch_index slipnav_counting_alloc
  LABELS "unit;noheap")
# A full perception frame (map, ring, index, stand-in classifier) with the counting allocator armed.
slipnav_add_gtest(NAME test_noheap_perception SOURCES test_noheap_perception.cpp
  LIBS slipnav_patch_index slipnav_counting_alloc LABELS "noheap")

# Instruction budgets of one sliced cycle (label timing; tests/timing/callgrind-budget.sh).
# Measured (release, gcc): insert 2025 points 387,658 (~190/point); slopes 300 cells 273,327
# (~910/cell); projection 500 cells 129,680 (~260/cell; the probe now projects 504 cells, 42 units at 12 cells a unit); classification 19,988 px of patches
# 1,484,984 (~74/px incl. bilinear cut + stand-in histogram). Budgets are those +-25-30%.
if(SLIPNAV_BUILD_TESTS AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  add_executable(timing_probe_perception timing_probe_perception.cpp)
  target_link_libraries(timing_probe_perception PRIVATE slipnav_patch_index slipnav_warnings)
  set(_budget ${PROJECT_SOURCE_DIR}/tests/timing/callgrind-budget.sh)
  add_test(NAME timing.map_insert_frame_instructions
    COMMAND ${_budget} $<TARGET_FILE:timing_probe_perception> insert 300000 500000)
  add_test(NAME timing.map_slopes_cycle_instructions
    COMMAND ${_budget} $<TARGET_FILE:timing_probe_perception> slopes 200000 360000)
  add_test(NAME timing.patch_project_cycle_instructions
    COMMAND ${_budget} $<TARGET_FILE:timing_probe_perception> project 100000 170000)
  add_test(NAME timing.patch_classify_cycle_instructions
    COMMAND ${_budget} $<TARGET_FILE:timing_probe_perception> classify 1100000 1900000)
  set_tests_properties(timing.map_insert_frame_instructions timing.map_slopes_cycle_instructions
    timing.patch_project_cycle_instructions timing.patch_classify_cycle_instructions
    PROPERTIES LABELS "timing" TIMEOUT 300)
endif()
