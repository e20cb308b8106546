# Slip ground tools: `slipnav lwpr-eval`, the dense LWPR reference, the MLP baseline (Eigen),
# slip-curve evaluation and plotting (OpenCV). Ground side: may allocate.
add_library(slipnav_slip_tools STATIC LwprEval.cpp Mlp.cpp SlipCurves.cpp)
target_link_libraries(slipnav_slip_tools PUBLIC slipnav_lwpr slipnav_slip_regressor slipnav_sim slipnav_ground
  slipnav_cli Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs)

slipnav_add_gtest(NAME test_slip_tools SOURCES test_slip_tools.cpp
  LIBS slipnav_slip_tools LABELS "unit")
# Slip curves + MLP: an evaluation of the ground tool (seconds in release, minutes unoptimised).
if(NOT SLIPNAV_UNIT_TESTS_ONLY)
  slipnav_add_gtest(NAME test_slip_curves SOURCES test_slip_curves.cpp
    LIBS slipnav_slip_tools LABELS "integration")
endif()

# Benchmark (tests/bench/bench_lwpr.cpp): ours vs the dense reference in one run.
slipnav_add_bench(bench_lwpr ${PROJECT_SOURCE_DIR}/tests/bench/bench_lwpr.cpp)
if(TARGET bench_lwpr)
  target_link_libraries(bench_lwpr PRIVATE slipnav_lwpr Eigen3::Eigen)
endif()

slipnav_add_bench(bench_slip ${PROJECT_SOURCE_DIR}/tests/bench/bench_slip.cpp)
if(TARGET bench_slip)
  target_link_libraries(bench_slip PRIVATE slipnav_slip_tools)
endif()

# Instruction budgets counted by callgrind (tests/timing/lwpr_probe.cpp, label timing), for 200 calls:
# at most 10,500 instructions per update and 5,500 per prediction (half the Edinburgh LWPR's
# 21,000 and 11,000); measured 7,700 and 2,800.
if(SLIPNAV_BUILD_TESTS AND NOT SLIPNAV_UNIT_TESTS_ONLY)
  add_executable(lwpr_probe ${PROJECT_SOURCE_DIR}/tests/timing/lwpr_probe.cpp)
  target_link_libraries(lwpr_probe PRIVATE slipnav_lwpr slipnav_warnings)
  add_test(NAME timing.lwpr_update_instructions
    COMMAND ${PROJECT_SOURCE_DIR}/tests/timing/callgrind-budget.sh $<TARGET_FILE:lwpr_probe> update 600000 2100000)
  add_test(NAME timing.lwpr_predict_instructions
    COMMAND ${PROJECT_SOURCE_DIR}/tests/timing/callgrind-budget.sh $<TARGET_FILE:lwpr_probe> predict 200000 1100000)
  set_tests_properties(timing.lwpr_update_instructions timing.lwpr_predict_instructions
    PROPERTIES LABELS "timing" TIMEOUT 300)
endif()
