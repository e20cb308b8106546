# Ground tools for stereo: `slipnav stereo-eval` (our matcher against OpenCV's on real data) and
# `slipnav calibrate-stereo` (chessboard calibration to calibration.yaml). Desktop only.
# The image list reader has no OpenCV in it (fuzz_image_list builds it with clang).
add_library(slipnav_image_list STATIC ImageList.cpp)
target_link_libraries(slipnav_image_list PRIVATE slipnav_warnings)
slipnav_add_gtest(NAME test_image_list SOURCES test_image_list.cpp LIBS slipnav_image_list opencv_core LABELS "unit")

add_library(slipnav_stereo_tools STATIC StereoEvalCore.cpp StereoEval.cpp CalibrateStereo.cpp)
target_link_libraries(slipnav_stereo_tools PUBLIC slipnav_stereo slipnav_cli slipnav_ground slipnav_image_list
  opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)

if(NOT SLIPNAV_UNIT_TESTS_ONLY)
  slipnav_add_gtest(NAME test_stereo_realdata SOURCES test_stereo_realdata.cpp
    LIBS slipnav_stereo_tools LABELS "realdata")
  slipnav_add_gtest(NAME test_calibrate_realdata SOURCES test_calibrate_realdata.cpp
    LIBS slipnav_stereo_tools LABELS "realdata")
  foreach(t test_stereo_realdata test_calibrate_realdata)
    if(TARGET ${t})
      target_compile_definitions(${t} PRIVATE SLIPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    endif()
  endforeach()
endif()
