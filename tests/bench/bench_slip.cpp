// Slip prediction per call: our SlipRegressor (LWPR, fixed storage) vs the MLP baseline (Eigen
// dynamic, ground tool), both trained on the same examples of one sigmoid slip curve; and one
// SlipEstimator step (kinematics + pose motion) per call.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "components/lwpr/CrossFunction.hpp"
#include "components/slip/Kinematics.hpp"
#include "components/slip_regressor/SlipRegressor.hpp"
#include "platform/os/Clock.hpp"
#include "sim_io/slip_tools/Mlp.hpp"

namespace {

using namespace slipnav;

double truth(double pitch_deg) { return 4.0 + 70.0 / (1.0 + std::exp(-(pitch_deg - 11.0) / 2.5)); }

struct Trained {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  InitArena arena;
  SlipRegressor reg{[] {
    SlipRegressorConfig c;
    c.class_count = 1;
    return c;
  }()};
  ground::Mlp mlp{[] {
    ground::MlpConfig c;
    c.iterations = 400;
    return c;
  }()};
  std::vector<double> queries;
  Trained() {
    (void)arena.reserve(1 << 20);
    InitContext ctx{&arena, &events, &telemetry, &clock, 1};
    (void)reg.init(ctx);
    cross::Rng rng(1);
    std::vector<double> x, y;
    for (int i = 0; i < 600; ++i) {
      const double p = rng.uniform(-5, 17), r = rng.uniform(-6, 6), s = truth(p) + 2 * rng.normal();
      (void)reg.learn_one(0, SlipAxis::X, p, r, s);
      x.push_back(p);
      x.push_back(r);
      y.push_back(s);
    }
    mlp.train(x, y, 2);
    for (int i = 0; i < 256; ++i) {
      queries.push_back(rng.uniform(-5, 17));
      queries.push_back(rng.uniform(-6, 6));
    }
  }
};
Trained& trained() {
  static Trained t;
  return t;
}

void BM_SlipPredict_Lwpr(benchmark::State& state) {
  Trained& t = trained();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(t.reg.predict(0, t.queries[i], t.queries[i + 1], SlipAxis::X));
    i = (i + 2) % t.queries.size();
  }
  state.counters["fields"] = static_cast<double>(t.reg.total_fields());
}
void BM_SlipPredict_Mlp(benchmark::State& state) {
  Trained& t = trained();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(t.mlp.predict(&t.queries[i]));
    i = (i + 2) % t.queries.size();
  }
}
void BM_SlipLearn_Lwpr(benchmark::State& state) {
  Trained& t = trained();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(t.reg.learn_one(0, SlipAxis::X, t.queries[i], t.queries[i + 1], truth(t.queries[i])));
    i = (i + 2) % t.queries.size();
  }
}
void BM_SlipKinematics_RockerBogie(benchmark::State& state) {
  RoverModel m;
  WheelState a, b;
  for (int i = 0; i < 6; ++i) {
    a.valid[i] = b.valid[i] = true;
    b.angle_rad[i] = 1.0 + 0.01 * i;
  }
  a.suspension_valid = b.suspension_valid = true;
  b.rocker_rad = 0.1;
  Pose3 p0, p1;
  p1.t = Eigen::Vector3d(0.1, 0.01, 0.0);
  p1.q = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ());
  for (auto _ : state) {
    PlanarMotion pm;
    benchmark::DoNotOptimize(predict_wheel_motion(m, a, b, true, pm));
    benchmark::DoNotOptimize(pm);
    benchmark::DoNotOptimize(pose_motion(p0, p1));
  }
}
BENCHMARK(BM_SlipPredict_Lwpr);
BENCHMARK(BM_SlipPredict_Mlp);
BENCHMARK(BM_SlipLearn_Lwpr);
BENCHMARK(BM_SlipKinematics_RockerBogie);

}  // namespace

BENCHMARK_MAIN();
