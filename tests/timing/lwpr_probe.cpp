// Instruction-count probe for our LWPR (label timing, via tests/timing/callgrind-budget.sh).
// Trains on the paper's cross data (2000 samples, 20 epochs, init_D 50, alpha 250, w_gen 0.2,
// penalty 1e-7: about 65 receptive fields), then brackets with callgrind client requests exactly
//   lwpr_probe update    200 further updates (samples of the training set)
//   lwpr_probe predict   200 predictions with confidence (points of the 41x41 test grid)
// so the count per call is the bracket total / 200. The Edinburgh LWPR 1.2.6 needs about 21,000
// instructions per update and 11,000 per prediction on this problem.
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "components/lwpr/CrossFunction.hpp"
#include "components/lwpr/Lwpr.hpp"

int main(int argc, char** argv) {
  using namespace slipnav;
  const bool predict = argc > 1 && std::strcmp(argv[1], "predict") == 0;
  constexpr int kTrain = 2000, kCalls = 200, kTest = cross::kGrid * cross::kGrid;
  std::vector<double> x(2 * kTrain), y(kTrain), xt(2 * kTest), yt(kTest);
  cross::Rng rng(1);
  cross::training(rng, kTrain, 0.1, x.data(), y.data());
  cross::test_grid(xt.data(), yt.data());
  LwprConfig c;
  c.init_d = 50.0;
  c.init_alpha = 250.0;
  c.w_gen = 0.2;
  c.penalty = 1e-7;
  std::vector<LwprField> storage(200);
  Lwpr model;
  if (!ok(model.init(c, storage.data(), storage.size()))) return 1;
  for (int e = 0; e < 20; ++e) {
    for (int i = 0; i < kTrain; ++i) {
      const int k = static_cast<int>((static_cast<long long>(i) * 7919 + e * 131) % kTrain);  // fixed permutation
      if (!ok(model.update(&x[2 * k], y[k]))) return 1;
    }
  }
  double sink = 0.0;
  CALLGRIND_ZERO_STATS;
  CALLGRIND_START_INSTRUMENTATION;
  if (predict) {
    for (int i = 0; i < kCalls; ++i) sink += model.predict(&xt[2 * ((i * 8) % kTest)]).value;
  } else {
    for (int i = 0; i < kCalls; ++i) sink += ok(model.update(&x[2 * i], y[i])) ? 0.0 : 1.0;
  }
  CALLGRIND_STOP_INSTRUMENTATION;
  CALLGRIND_DUMP_STATS_AT("one-cycle");
  std::printf("mode=%s fields=%zu calls=%d sink=%.6f\n", predict ? "predict" : "update", model.field_count(), kCalls, sink);
  return 0;
}
