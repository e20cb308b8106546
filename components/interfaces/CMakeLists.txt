# Shared data types and interfaces between components (header-only).
add_library(slipnav_interfaces INTERFACE)
target_link_libraries(slipnav_interfaces INTERFACE slipnav_warnings Eigen3::Eigen)
