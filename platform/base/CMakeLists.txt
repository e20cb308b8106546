# The lowest layer: return codes, assertions that print their values, the init arena and the ring
# buffer. Header-only; everything in platform/ and components/ builds on it.
add_library(slipnav_base INTERFACE)
target_link_libraries(slipnav_base INTERFACE slipnav_warnings)

slipnav_add_gtest(NAME test_base SOURCES test_base.cpp LIBS slipnav_base)
