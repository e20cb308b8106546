# Stereo: rectification over fixed maps, census/SGM dense matching, reprojection to the levelled
# rover frame. OpenCV only computes the rectification maps at init (and is the reference in tests).
add_library(slipnav_stereo STATIC SgmMatcher.cpp Rectifier.cpp Reprojector.cpp StereoPipeline.cpp
  StereoCalibration.cpp)
target_link_libraries(slipnav_stereo PUBLIC slipnav_framework slipnav_interfaces opencv_core opencv_calib3d)
# The matcher's inner loops are written for the vectoriser (generic vectors, fixed trip counts).
target_compile_options(slipnav_stereo PRIVATE $<$<CONFIG:Release>:-O3>)

slipnav_add_gtest(NAME test_stereo SOURCES test_sgm_matcher.cpp test_rectifier.cpp test_reprojector.cpp
  LIBS slipnav_stereo opencv_imgproc)
slipnav_add_gtest(NAME test_noheap_stereo SOURCES test_noheap_stereo.cpp
  LIBS slipnav_stereo slipnav_counting_alloc LABELS "noheap")
