# Ring of recent camera images with poses, generations and stale-handle detection (thesis 2.7).
add_library(slipnav_image_ring STATIC ImageRing.cpp)
target_link_libraries(slipnav_image_ring PUBLIC slipnav_framework slipnav_interfaces)

slipnav_add_gtest(NAME test_image_ring SOURCES test_image_ring.cpp LIBS slipnav_image_ring Threads::Threads
  LABELS "unit")
