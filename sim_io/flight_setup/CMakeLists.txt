# Shared init-time setup of the flight topology for `slipnav replay` and `slipnav run`.
add_library(slipnav_flight_setup STATIC FlightSetup.cpp)
target_link_libraries(slipnav_flight_setup PUBLIC slipnav_flight slipnav_terrain slipnav_stream)

slipnav_add_gtest(NAME test_flight_setup SOURCES test_flight_setup.cpp LIBS slipnav_flight_setup LABELS "unit")
