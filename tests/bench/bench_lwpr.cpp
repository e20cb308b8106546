// LWPR update and predict time per call: our fixed-capacity flight implementation
// (components/lwpr) side by side with the straightforward dense implementation (Eigen dynamic
// vectors/matrices per field, std::vector of fields: sim_io/slip_tools/DenseLwpr.hpp), same
// algorithm, same data (the paper's cross function after 20 training epochs, ~65 fields).
#include <benchmark/benchmark.h>

#include <vector>

#include "components/lwpr/CrossFunction.hpp"
#include "components/lwpr/Lwpr.hpp"
#include "sim_io/slip_tools/DenseLwpr.hpp"

namespace {

using namespace slipnav;
constexpr int kTrain = 2000;
constexpr int kTest = cross::kGrid * cross::kGrid;

struct Data {
  std::vector<double> x = std::vector<double>(2 * kTrain), y = std::vector<double>(kTrain);
  std::vector<double> xt = std::vector<double>(2 * kTest), yt = std::vector<double>(kTest);
  Data() {
    cross::Rng rng(1);
    cross::training(rng, kTrain, 0.1, x.data(), y.data());
    cross::test_grid(xt.data(), yt.data());
  }
};
const Data& data() {
  static const Data d;
  return d;
}
LwprConfig config() {
  LwprConfig c;
  c.init_d = 50.0;
  c.init_alpha = 250.0;
  c.w_gen = 0.2;
  c.penalty = 1e-7;
  return c;
}
template <typename M>
void pretrain(M& m) {
  const Data& d = data();
  for (int e = 0; e < 20; ++e) {
    for (int i = 0; i < kTrain; ++i) {
      const int k = static_cast<int>((static_cast<long long>(i) * 7919 + e * 131) % kTrain);
      if constexpr (std::is_same_v<M, Lwpr>) {
        (void)m.update(&d.x[2 * k], d.y[k]);
      } else {
        m.update(&d.x[2 * k], d.y[k]);
      }
    }
  }
}

struct Ours {
  std::vector<LwprField> storage = std::vector<LwprField>(400);
  Lwpr model;
  Ours() {
    (void)model.init(config(), storage.data(), storage.size());
    pretrain(model);
  }
};

// Trained once (Google Benchmark calls each function several times while sizing the run).
Ours& ours() {
  static Ours o;
  return o;
}
ground::DenseLwpr& dense() {
  static ground::DenseLwpr m = [] {
    ground::DenseLwpr d(config());
    pretrain(d);
    return d;
  }();
  return m;
}

void BM_LwprUpdate_Ours(benchmark::State& state) {
  Ours& o = ours();
  const Data& d = data();
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(o.model.update(&d.x[2 * i], d.y[i]));
    i = (i + 1) % kTrain;
  }
  state.counters["fields"] = static_cast<double>(o.model.field_count());
}
void BM_LwprUpdate_Dense(benchmark::State& state) {
  ground::DenseLwpr& m = dense();
  const Data& d = data();
  int i = 0;
  for (auto _ : state) {
    m.update(&d.x[2 * i], d.y[i]);
    i = (i + 1) % kTrain;
  }
  state.counters["fields"] = static_cast<double>(m.field_count());
}
void BM_LwprPredict_Ours(benchmark::State& state) {
  Ours& o = ours();
  const Data& d = data();
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(o.model.predict(&d.xt[2 * k]));
    k = (k + 7) % kTest;
  }
}
void BM_LwprPredict_Dense(benchmark::State& state) {
  const ground::DenseLwpr& m = dense();
  const Data& d = data();
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.predict(&d.xt[2 * k]));
    k = (k + 7) % kTest;
  }
}
BENCHMARK(BM_LwprUpdate_Ours);
BENCHMARK(BM_LwprUpdate_Dense);
BENCHMARK(BM_LwprPredict_Ours);
BENCHMARK(BM_LwprPredict_Dense);

}  // namespace

BENCHMARK_MAIN();
