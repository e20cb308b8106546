# `slipnav replay`: the flight topology over a recorded stream, scoring and reports (ground side).
add_library(slipnav_evaluation STATIC Evaluation.cpp)
target_link_libraries(slipnav_evaluation PUBLIC slipnav_interfaces)

slipnav_add_gtest(NAME test_evaluation SOURCES test_evaluation.cpp LIBS slipnav_evaluation)
