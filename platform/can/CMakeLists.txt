# CAN hardware abstraction: frame type and bus interface (backends in subfolders/files added here).
add_library(slipnav_can_iface INTERFACE)
target_link_libraries(slipnav_can_iface INTERFACE slipnav_warnings)
