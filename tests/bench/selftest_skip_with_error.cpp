// Self-test of the benchmark smoke registration (slipnav_add_bench): a benchmark that gives up with
// SkipWithError exits 0, so only the smoke test's FAIL_REGULAR_EXPRESSION can catch it. This
// program does exactly that; its smoke test is marked WILL_FAIL, so it passes only while a
// SkipWithError really fails a smoke test.
#include <benchmark/benchmark.h>

namespace {
void BM_GivesUp(benchmark::State& state) {
  state.SkipWithError("self-test: input data missing");
  for (auto _ : state) {
  }
}
BENCHMARK(BM_GivesUp);
}  // namespace

BENCHMARK_MAIN();
