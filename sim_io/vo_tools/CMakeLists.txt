# `slipnav vo-eval`: our visual odometry beside a stock-OpenCV reference VO on KITTI-layout
# sequences and simulated streams; KITTI-style metrics, TUM trajectories, a top-view figure.
add_library(slipnav_vo_tools STATIC VoMetrics.cpp VoDataset.cpp OpencvReferenceVo.cpp VoRun.cpp VoEval.cpp)
target_link_libraries(slipnav_vo_tools PUBLIC slipnav_vo slipnav_stream slipnav_cli slipnav_ground slipnav_report
  opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_video)

slipnav_add_gtest(NAME test_vo_metrics SOURCES test_vo_metrics.cpp LIBS slipnav_vo_tools)
if(NOT SLIPNAV_UNIT_TESTS_ONLY)
  slipnav_add_gtest(NAME test_vo_realdata SOURCES test_vo_realdata.cpp LIBS slipnav_vo_tools LABELS "realdata")
  if(TARGET test_vo_realdata)
    target_compile_definitions(test_vo_realdata PRIVATE SLIPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endif()
