# LWPR (Locally Weighted Projection Regression): fixed-capacity, no heap after init.
add_library(slipnav_lwpr STATIC Lwpr.cpp)
target_link_libraries(slipnav_lwpr PUBLIC slipnav_framework)

slipnav_add_gtest(NAME test_lwpr SOURCES test_lwpr.cpp
  LIBS slipnav_lwpr slipnav_counting_alloc LABELS "unit;noheap")
