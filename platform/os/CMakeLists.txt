# OS abstraction: clocks, sleeping, real-time thread setup.
add_library(slipnav_os STATIC Clock.cpp Realtime.cpp)
target_link_libraries(slipnav_os PUBLIC slipnav_warnings Threads::Threads)

slipnav_add_gtest(NAME test_os SOURCES test_clock.cpp LIBS slipnav_os)
