# Reference workload component (timing calibration and template of a sliceable component).
add_library(slipnav_reference STATIC ReferenceWorkload.cpp)
target_link_libraries(slipnav_reference PUBLIC slipnav_framework)
