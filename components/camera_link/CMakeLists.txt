# The flight side's camera link: events, stale/recovered health and handoff latency of a stereo
# camera source (platform/camera).
add_library(slipnav_camera_link STATIC CameraLinkMonitor.cpp)
target_link_libraries(slipnav_camera_link PUBLIC slipnav_framework slipnav_camera)

slipnav_add_gtest(NAME test_camera_link SOURCES test_camera_link.cpp LIBS slipnav_camera_link slipnav_counting_alloc
  LABELS "unit;noheap;camera")
