# Recorded streams: format reader/writer (recorder), deterministic player, candump -L lines.
# Ground side / I/O thread (may allocate), except StreamPlayer::deliver and StreamCanBus (no heap).
add_library(slipnav_stream STATIC Candump.cpp MiniYaml.cpp PngImage.cpp StreamIo.cpp StreamPlayer.cpp)
target_link_libraries(slipnav_stream PUBLIC slipnav_framework slipnav_interfaces slipnav_can_iface slipnav_can slipnav_os
  slipnav_calibration_yaml opencv_core opencv_imgcodecs)
target_include_directories(slipnav_stream SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

slipnav_add_gtest(NAME test_stream SOURCES test_stream.cpp LIBS slipnav_stream LABELS "unit")
slipnav_add_gtest(NAME test_stream_noheap SOURCES test_player_noheap.cpp
  LIBS slipnav_stream slipnav_counting_alloc LABELS "unit;noheap")
slipnav_add_gtest(NAME test_png_image SOURCES test_png_image.cpp LIBS slipnav_stream LABELS "unit")
