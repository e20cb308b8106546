# The counting allocator (no-heap-after-init proof). Linked into test and replay programs.
add_library(slipnav_counting_alloc STATIC CountingAllocator.cpp)
target_link_libraries(slipnav_counting_alloc PUBLIC slipnav_warnings)
# Both the interposed malloc and the API live in one object, so using the API pulls the interposer in.

slipnav_add_gtest(NAME test_counting_alloc SOURCES test_counting_alloc.cpp LIBS slipnav_counting_alloc
  LABELS "unit;noheap")
