# Ground reports: plots (OpenCV drawing) for replay and evaluation figures.
add_library(slipnav_report STATIC Plot.cpp)
target_link_libraries(slipnav_report PUBLIC slipnav_warnings opencv_core opencv_imgproc opencv_imgcodecs)

slipnav_add_gtest(NAME test_report SOURCES test_plot.cpp LIBS slipnav_report)
