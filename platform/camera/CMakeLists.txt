# Camera HAL: pixel conversion, stereo pairing by timestamp, camera-clock mapping (slipnav_camera,
# pure, every build) and the GigE Vision stereo source through Aravis (slipnav_camera_aravis,
# host builds: libaravis-dev; cross builds without Aravis in the sysroot leave it out).
add_library(slipnav_camera STATIC PixelConvert.cpp StereoPairer.cpp CameraClockMap.cpp StereoCameraStatus.cpp)
target_link_libraries(slipnav_camera PUBLIC slipnav_warnings)
slipnav_add_gtest(NAME test_camera SOURCES test_camera.cpp LIBS slipnav_camera slipnav_counting_alloc LABELS "unit;camera")

find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(ARAVIS IMPORTED_TARGET aravis-0.8)
endif()
if(NOT ARAVIS_FOUND AND NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "libaravis-dev (aravis-0.8) not found: run toolchain/install-deps.sh")
endif()
set(SLIPNAV_HAVE_ARAVIS ${ARAVIS_FOUND} CACHE INTERNAL "the Aravis camera source is built")
if(ARAVIS_FOUND)
  add_library(slipnav_camera_aravis STATIC AravisStereoCamera.cpp)
  target_link_libraries(slipnav_camera_aravis PUBLIC slipnav_camera slipnav_os PRIVATE PkgConfig::ARAVIS)
  target_compile_definitions(slipnav_camera_aravis INTERFACE SLIPNAV_HAVE_ARAVIS=1)
endif()
