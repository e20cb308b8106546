# Rover CAN interface codecs (docs/can/rover.dbc): hand-written, byte-order independent encoders and
# decoders, the signal table checked against the DBC, CRC-8 and rolling counters. Flight code.
add_library(slipnav_rover_can STATIC RoverCodec.cpp RoverSignals.cpp)
target_link_libraries(slipnav_rover_can PUBLIC slipnav_base slipnav_can_iface)

slipnav_add_gtest(NAME test_rover_can SOURCES test_rover_codec.cpp
  LIBS slipnav_rover_can LABELS "unit")

# Ground/test only (allocates): DBC reader and generic table-driven signal extractor.
add_library(slipnav_dbc STATIC DbcFile.cpp)
target_link_libraries(slipnav_dbc PUBLIC slipnav_warnings)

slipnav_add_gtest(NAME test_rover_dbc SOURCES test_rover_dbc.cpp
  LIBS slipnav_rover_can slipnav_dbc LABELS "unit")
slipnav_add_gtest(NAME test_rover_dbc_realdata SOURCES test_dbc_realdata.cpp
  LIBS slipnav_rover_can slipnav_dbc slipnav_can LABELS "unit;realdata")
foreach(t test_rover_dbc test_rover_dbc_realdata)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE SLIPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endforeach()
