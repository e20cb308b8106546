// Framework micro-benchmarks, each beside its standard-library reference in the same run:
// SPSC queue vs a mutex-guarded std::deque, StaticVector vs std::vector, one scheduler tick.
#include <benchmark/benchmark.h>

#include <deque>
#include <mutex>
#include <vector>

#include "components/framework/Scheduler.hpp"
#include "components/framework/SpscQueue.hpp"
#include "components/framework/StaticVector.hpp"
#include "components/framework/Topology.hpp"
#include "components/reference/ReferenceWorkload.hpp"

namespace {

void BM_SpscQueuePushPop(benchmark::State& state) {
  slipnav::SpscQueue<int, 1024> q;
  int v = 0;
  for (auto _ : state) {
    (void)q.try_push(v);
    (void)q.try_pop(v);
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_SpscQueuePushPop);

void BM_Reference_MutexDequePushPop(benchmark::State& state) {
  std::deque<int> q;
  std::mutex m;
  int v = 0;
  for (auto _ : state) {
    {
      std::lock_guard<std::mutex> lock(m);
      q.push_back(v);
    }
    {
      std::lock_guard<std::mutex> lock(m);
      v = q.front();
      q.pop_front();
    }
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_Reference_MutexDequePushPop);

void BM_StaticVectorFill(benchmark::State& state) {
  for (auto _ : state) {
    slipnav::StaticVector<int, 256> v;
    for (int i = 0; i < 256; ++i) (void)v.push_back(i);
    benchmark::DoNotOptimize(v.data());
  }
}
BENCHMARK(BM_StaticVectorFill);

void BM_Reference_StdVectorFill(benchmark::State& state) {
  for (auto _ : state) {
    std::vector<int> v;
    for (int i = 0; i < 256; ++i) v.push_back(i);
    benchmark::DoNotOptimize(v.data());
  }
}
BENCHMARK(BM_Reference_StdVectorFill);

void BM_SchedulerTickReference1000(benchmark::State& state) {
  slipnav::SimClock clock(0);
  slipnav::EventLog events;
  slipnav::TelemetryTable telemetry;
  slipnav::Topology topology(clock, events, telemetry);
  slipnav::ReferenceWorkload workload(8192);
  if (!slipnav::ok(topology.add(workload)) || !slipnav::ok(topology.init_all(1 << 16))) {
    state.SkipWithError("init failed");
    return;
  }
  slipnav::RateGroup group("bench", 1);
  if (!slipnav::ok(group.add(workload, 1000000000, 1000))) return;
  slipnav::Scheduler scheduler(clock, 10000000);
  if (!slipnav::ok(scheduler.add_group(group))) return;
  scheduler.start(0);
  for (auto _ : state) scheduler.run_next_tick();
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 1000);
}
BENCHMARK(BM_SchedulerTickReference1000);

}  // namespace

BENCHMARK_MAIN();
