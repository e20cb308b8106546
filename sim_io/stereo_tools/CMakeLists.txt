# Ground tools for stereo: `slipnav stereo-eval` (our matcher against OpenCV's on real data) and
# `slipnav calibrate-stereo` (chessboard calibration to calibration.yaml). Desktop only.
add_library(slipnav_stereo_tools STATIC StereoEvalCore.cpp StereoEval.cpp)
target_link_libraries(slipnav_stereo_tools PUBLIC slipnav_stereo slipnav_cli slipnav_ground
  opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)

if(NOT SLIPNAV_UNIT_TESTS_ONLY)
  slipnav_add_gtest(NAME test_stereo_realdata SOURCES test_stereo_realdata.cpp
    LIBS slipnav_stereo_tools LABELS "realdata")
  if(TARGET test_stereo_realdata)
    target_compile_definitions(test_stereo_realdata PRIVATE SLIPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endif()
