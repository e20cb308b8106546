# Rover CAN interface codecs (docs/can/rover.dbc): hand-written, byte-order independent encoders and
# decoders, the signal table checked against the DBC, CRC-8 and rolling counters. Flight code.
add_library(slipnav_rover_can STATIC RoverCodec.cpp RoverSignals.cpp)
target_link_libraries(slipnav_rover_can PUBLIC slipnav_framework slipnav_interfaces slipnav_can_iface)

slipnav_add_gtest(NAME test_rover_can SOURCES test_rover_codec.cpp
  LIBS slipnav_rover_can LABELS "unit")
