# Framework core: static containers, component base, fixed-rate scheduler, telemetry, events, health.
add_library(slipnav_framework STATIC Component.cpp Events.cpp Health.cpp Scheduler.cpp Telemetry.cpp Topology.cpp)
target_link_libraries(slipnav_framework PUBLIC slipnav_base slipnav_warnings slipnav_os)

slipnav_add_gtest(NAME test_framework
  SOURCES test_containers.cpp test_scheduler.cpp test_component.cpp
  LIBS slipnav_framework)
