# `slipnav sitl`: the flight topology with navigation driving the terrain simulator, closed loop.
add_library(slipnav_sitl STATIC Sitl.cpp SitlCommand.cpp)
target_link_libraries(slipnav_sitl PUBLIC slipnav_flight slipnav_flight_setup slipnav_sim slipnav_ground slipnav_cli
  slipnav_can slipnav_counting_alloc opencv_core opencv_imgproc opencv_imgcodecs)
