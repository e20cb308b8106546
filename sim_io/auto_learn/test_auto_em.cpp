// Chapter-3 EM on synthetic data shaped like the thesis's Fig. 3.7: terrains A and B look alike
// (visual means 0.6 apart, spread 0.35) but slip differently; C and D look very different (4 apart)
// but slip alike. Held-out data from a second seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "sim_io/auto_learn/AutoEm.hpp"
#include "sim_io/auto_learn/LearnAuto.hpp"
#include "sim_io/sim/Prng.hpp"

namespace slipnav::auto_learn {
namespace {

double truth_slip(int cls, double pitch) {
  auto sig = [](double z) { return 1.0 / (1.0 + std::exp(-z)); };
  switch (cls) {
    case 0: return 8.0 + 80.0 * sig((pitch - 10.0) / 2.5);  // loose
    case 1: return 1.5 + 0.4 * std::max(0.0, pitch);        // crusted (looks like 0)
    default: return 3.0 + 1.2 * std::max(0.0, pitch);       // 2 and 3 slip alike
  }
}

EmData make(std::uint64_t seed, int per_class) {
  sim::Rng rng(seed);
  const double cx[4][2] = {{0.0, 0.0}, {0.6, 0.0}, {-4.0, 3.0}, {4.0, 3.0}};
  EmData d;
  d.x.resize(4 * per_class, 2);
  for (int c = 0; c < 4; ++c) {
    for (int i = 0; i < per_class; ++i) {
      const int r = c * per_class + i;
      d.x(r, 0) = cx[c][0] + 0.35 * rng.normal();
      d.x(r, 1) = cx[c][1] + 0.35 * rng.normal();
      const double pitch = rng.uniform(-8.0, 16.0);
      d.pitch_deg.push_back(pitch);
      d.slip_pct.push_back(truth_slip(c, pitch) + 1.5 * rng.normal());
      d.label.push_back(c);
    }
  }
  return d;
}

double heldout_rmse(const EmResult& fit, const EmData& test) {
  double s = 0;
  for (Eigen::Index i = 0; i < test.x.rows(); ++i) {
    double m = 0, sd = 0;
    predict(fit, test.x.row(i).transpose(), test.pitch_deg[static_cast<std::size_t>(i)], m, sd);
    s += (m - test.slip_pct[static_cast<std::size_t>(i)]) * (m - test.slip_pct[static_cast<std::size_t>(i)]);
  }
  return std::sqrt(s / static_cast<double>(test.x.rows()));
}

EmResult fit(const EmData& d, Supervision s, int k, std::uint64_t seed = 1) {
  EmConfig c;
  c.components = k;
  c.supervision = s;
  c.seed = seed;
  EmResult r;
  EXPECT_TRUE(fit_em(d, c, r)) << r.error;
  return r;
}

TEST(AutoEm, SlipSupervisionSeparatesLookAlikesAndMergesSlipAlikes) {
  const EmData train = make(1, 120), test = make(2, 120);
  // K = 4 terrains assumed. Vision alone cannot split the look-alikes 0 and 1; their slip can.
  const EmResult none = fit(train, Supervision::None, 4), slip = fit(train, Supervision::Slip, 4),
                 labels = fit(train, Supervision::Labels, 4);
  const double r_none = heldout_rmse(none, test), r_slip = heldout_rmse(slip, test), r_labels = heldout_rmse(labels, test);
  std::printf("held-out RMSE: none %.2f, slip %.2f, labels %.2f\n", r_none, r_slip, r_labels);
  EXPECT_EQ(labels.components.size(), 4u);
  EXPECT_LT(r_slip, 0.85 * r_none) << r_slip << " vs " << r_none;
  EXPECT_LT(r_slip, 1.05 * r_labels) << r_slip << " vs " << r_labels;
  EXPECT_TRUE(slip.converged);
  EXPECT_GT(slip.iterations, 1);
  // Terrain agreement (Hungarian) on the training examples: slip supervision recovers the classes.
  auto agreement = [&](const EmResult& r) {
    std::vector<int> assigned;
    for (Eigen::Index i = 0; i < train.x.rows(); ++i) {
      Eigen::Index b = 0;
      r.resp.row(i).maxCoeff(&b);
      assigned.push_back(static_cast<int>(b));
    }
    return matched_accuracy(assigned, 4, train.label, 4);
  };
  std::printf("agreement: none %.3f, slip %.3f\n", agreement(none), agreement(slip));
  EXPECT_GT(agreement(slip), agreement(none) + 0.1);
}

TEST(AutoEm, SameSeedSameModelAndRestartsAreReported) {
  const EmData d = make(3, 60);
  const EmResult a = fit(d, Supervision::Slip, 3, 5), b = fit(d, Supervision::Slip, 3, 5);
  ASSERT_EQ(a.components.size(), b.components.size());
  EXPECT_EQ(a.log_likelihood, b.log_likelihood);
  for (std::size_t j = 0; j < a.components.size(); ++j) EXPECT_EQ(a.components[j].theta[1], b.components[j].theta[1]);
  EXPECT_EQ(a.restarts_run, 8);
  EXPECT_EQ(a.restart_log_likelihoods.size(), 8u);
  EXPECT_EQ(a.predictive_log_likelihood, *std::max_element(a.restart_predictive_log_likelihoods.begin(),
                                                           a.restart_predictive_log_likelihoods.end()));
  EXPECT_TRUE(std::find(a.restart_log_likelihoods.begin(), a.restart_log_likelihoods.end(), a.log_likelihood) !=
              a.restart_log_likelihoods.end());
}

TEST(AutoEm, BadInputIsAClearErrorNeverANaNModel) {
  EmData d = make(4, 40);
  EmConfig c;
  c.components = 3;
  EmResult r;
  d.slip_pct[7] = NAN;
  EXPECT_FALSE(fit_em(d, c, r));
  EXPECT_NE(r.error.find("non-finite slip"), std::string::npos) << r.error;
  d = make(4, 3);  // 12 examples for 3 components x 5
  EXPECT_FALSE(fit_em(d, c, r));
  EXPECT_NE(r.error.find("too few"), std::string::npos) << r.error;
  c.components = 9;
  d = make(4, 40);
  EXPECT_FALSE(fit_em(d, c, r));
  // Far more components than the data hold: components keep emptying; after max_reseeds per
  // restart the restart is abandoned, and with every restart abandoned the fit is refused.
  d = make(5, 10);
  c.components = 8;
  EXPECT_FALSE(fit_em(d, c, r));
  EXPECT_NE(r.error.find("emptying"), std::string::npos) << r.error;
  // One feature constant (every covariance singular): the floor keeps every parameter finite.
  d = make(5, 30);
  d.x.col(1).setConstant(2.0);
  c.components = 4;
  ASSERT_TRUE(fit_em(d, c, r)) << r.error;
  std::printf("a constant feature: %d re-seeded, LL %.1f\n", r.reseeded, r.log_likelihood);
  for (const EmComponent& e : r.components) {
    EXPECT_TRUE(e.cov.allFinite());
    EXPECT_TRUE(e.mean.allFinite());
    EXPECT_GT(e.cov(1, 1), 0.0);
    EXPECT_GE(e.sigma_pct, c.min_sigma_pct);
    for (double t : e.theta) EXPECT_TRUE(std::isfinite(t));
  }
  EXPECT_TRUE(std::isfinite(r.log_likelihood));
  auto_terrain::AutoTerrainModel m;
  m.dims = 2;
  std::string err;
  EXPECT_TRUE(to_flight_components(r, m, &err)) << err;
}

TEST(AutoEm, HungarianMatchesBruteForce) {
  sim::Rng rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    const int rows = 1 + trial % 5, cols = 1 + (trial / 5) % 5;
    std::vector<std::vector<double>> w(static_cast<std::size_t>(rows), std::vector<double>(static_cast<std::size_t>(cols)));
    for (auto& r : w) {
      for (double& v : r) v = std::floor(rng.uniform(0, 50));
    }
    const std::vector<int> m = hungarian_max(w);
    double got = 0;
    std::vector<int> used(static_cast<std::size_t>(cols), 0);
    for (int r = 0; r < rows; ++r) {
      if (m[static_cast<std::size_t>(r)] < 0) continue;
      ASSERT_LT(m[static_cast<std::size_t>(r)], cols);
      ASSERT_EQ(used[static_cast<std::size_t>(m[static_cast<std::size_t>(r)])]++, 0);
      got += w[static_cast<std::size_t>(r)][static_cast<std::size_t>(m[static_cast<std::size_t>(r)])];
    }
    // Brute force over column permutations (rows matched to distinct columns or left out).
    std::vector<int> perm(static_cast<std::size_t>(std::max(rows, cols)));
    std::iota(perm.begin(), perm.end(), 0);
    double best = 0;
    do {
      double s = 0;
      for (int r = 0; r < rows; ++r) {
        if (perm[static_cast<std::size_t>(r)] < cols) s += w[static_cast<std::size_t>(r)][static_cast<std::size_t>(perm[static_cast<std::size_t>(r)])];
      }
      best = std::max(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
    EXPECT_EQ(got, best) << rows << "x" << cols;
  }
  const std::vector<int> assigned = {2, 2, 0, 0, 1}, truth = {0, 0, 1, 1, 1};
  EXPECT_NEAR(matched_accuracy(assigned, 3, truth, 2), 0.8, 1e-12);
}

}  // namespace
}  // namespace slipnav::auto_learn

// metrics.json stays JSON when a restart or a stream has no finite figure (it printed nan/-inf).
TEST(LearnAutoMetrics, NonFiniteNumbersAreNullNotNan) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(slipnav::auto_learn::json_number_array({1.5, std::nan(""), -inf, inf}), "[1.5, null, null, null]");
  EXPECT_EQ(slipnav::auto_learn::json_number_array({}), "[]");
}
