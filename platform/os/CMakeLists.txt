# OS abstraction: clocks, sleeping, real-time thread setup, SIGINT/SIGTERM clean stop.
add_library(slipnav_os STATIC Clock.cpp Realtime.cpp StopSignal.cpp)
target_link_libraries(slipnav_os PUBLIC slipnav_warnings Threads::Threads)

slipnav_add_gtest(NAME test_os SOURCES test_clock.cpp test_stop_signal.cpp LIBS slipnav_os)
