# No-heap-after-init proofs (label noheap): the counting allocator around the periodic path.
slipnav_add_gtest(NAME test_noheap_framework SOURCES test_noheap_framework.cpp
  LIBS slipnav_framework slipnav_reference slipnav_counting_alloc LABELS "noheap")
