# Google Benchmark programs (make bench): each compares our code with its reference in one run.
if(NOT SLIPNAV_BUILD_BENCH OR SLIPNAV_UNIT_TESTS_ONLY)
  return()
endif()
slipnav_add_bench(bench_framework bench_framework.cpp)
target_link_libraries(bench_framework PRIVATE slipnav_framework slipnav_reference)
# Smoke: slipnav_add_bench registers each program as a test (bench.<name>_smoke).
# Map slopes (ours vs cv::solve) and patch-centred vs whole-image classification (engineer "map").
slipnav_add_bench(bench_map_slopes bench_map_slopes.cpp)
target_link_libraries(bench_map_slopes PRIVATE slipnav_map opencv_core)
slipnav_add_bench(bench_patch_index bench_patch_index.cpp)
target_link_libraries(bench_patch_index PRIVATE slipnav_patch_index slipnav_terrain slipnav_terrain_tools)
# Stereo: our SGM matcher vs StereoSGBM/StereoBM, our remap vs cv::remap (engineer "stereo").
slipnav_add_bench(bench_stereo bench_stereo.cpp)
target_link_libraries(bench_stereo PRIVATE slipnav_stereo opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_compile_definitions(bench_stereo PRIVATE SLIPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The smoke registration's own check: a SkipWithError must fail a smoke test.
slipnav_add_bench(selftest_bench_error selftest_skip_with_error.cpp)
set_tests_properties(bench.selftest_bench_error_smoke PROPERTIES WILL_FAIL TRUE)
