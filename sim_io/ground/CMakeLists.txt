# Ground-side writers: events.log, telemetry CSV, JSON summaries (desktop; may allocate).
add_library(slipnav_ground STATIC GroundWriters.cpp)
target_link_libraries(slipnav_ground PUBLIC slipnav_framework)
