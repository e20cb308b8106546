# Slip regressors: one LWPR per terrain class and slip axis, learned online, persisted to a
# versioned, checksummed little-endian model file.
add_library(slipnav_slip_regressor STATIC SlipRegressor.cpp)
target_link_libraries(slipnav_slip_regressor PUBLIC slipnav_lwpr slipnav_slip slipnav_framework)

slipnav_add_gtest(NAME test_slip_regressor SOURCES test_slip_regressor.cpp
  LIBS slipnav_slip_regressor slipnav_counting_alloc LABELS "unit;noheap")
