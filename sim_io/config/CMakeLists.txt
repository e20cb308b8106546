# RoverConfig: the onboard YAML configuration (OpenCV FileStorage; read at init only).
add_library(slipnav_config STATIC RoverConfig.cpp YamlShape.cpp)
target_link_libraries(slipnav_config PUBLIC slipnav_base slipnav_warnings opencv_core)

slipnav_add_gtest(NAME test_rover_config SOURCES test_rover_config.cpp LIBS slipnav_config)
if(TARGET test_rover_config)
  target_compile_definitions(test_rover_config PRIVATE
    SLIPNAV_DEFAULT_ROVER_YAML="${PROJECT_SOURCE_DIR}/toolchain/rover.yaml")
endif()
