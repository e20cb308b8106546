// Chapter-3 EM on synthetic data shaped like the thesis's Fig. 3.7: terrains A and B look alike
// (visual means 0.6 apart, spread 0.35) but slip differently; C and D look very different (4 apart)
// but slip alike. Held-out data from a second seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include "sim_io/auto_learn/AutoEm.hpp"
#include "sim_io/auto_learn/EmParts.hpp"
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

EmData make(std::uint64_t seed, int per_class, double look_alike_gap = 0.6) {
  sim::Rng rng(seed);
  const double cx[4][2] = {{0.0, 0.0}, {look_alike_gap, 0.0}, {-4.0, 3.0}, {4.0, 3.0}};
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

EmResult fit(const EmData& d, Supervision s, int k, std::uint64_t seed = 1, bool mfa = false) {
  EmConfig c;
  c.components = k;
  c.supervision = s;
  c.seed = seed;
  EmResult r;
  EXPECT_TRUE(mfa ? fit_mfa(d, c, r) : fit_em(d, c, r)) << r.error;
  return r;
}

// Terrain agreement (Hungarian) of the fit's hard assignment on its training examples.
double agreement(const EmResult& r, const EmData& train) {
  std::vector<int> assigned;
  for (Eigen::Index i = 0; i < train.x.rows(); ++i) {
    Eigen::Index b = 0;
    r.resp.row(i).maxCoeff(&b);
    assigned.push_back(static_cast<int>(b));
  }
  return matched_accuracy(assigned, 4, train.label, 4);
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
  std::printf("agreement: none %.3f, slip %.3f\n", agreement(none, train), agreement(slip, train));
  EXPECT_GT(agreement(slip, train), agreement(none, train) + 0.1);
}

// The thesis's K = 3 case (as the auto-supervision scenario): three components for four terrains,
// where vision alone groups {0 + 1} {2} {3} and the slip says {0} {1} {2 + 3}. Started from vision's
// clustering and annealed, EM with slip stays in vision's partition (the same model as without
// slip); the starts from the residual of one slip curve for every example find the slip's.
int majority_component(const EmResult& r, const EmData& d, int cls) {
  std::vector<double> mass(r.components.size(), 0.0);
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
    if (d.label[static_cast<std::size_t>(i)] != cls) continue;
    for (Eigen::Index j = 0; j < r.resp.cols(); ++j) mass[static_cast<std::size_t>(j)] += r.resp(i, j);
  }
  return static_cast<int>(std::max_element(mass.begin(), mass.end()) - mass.begin());
}

TEST(AutoEm, ResidualStartsFindTheSlipPartitionVisionStartsMiss) {
  const EmData train = make(11, 60), test = make(12, 200);
  EmConfig c;
  c.components = 3;
  c.supervision = Supervision::None;
  EmResult none, vision_starts, residual_starts;
  ASSERT_TRUE(fit_em(train, c, none)) << none.error;
  c.supervision = Supervision::Slip;
  c.residual_starts = false;
  ASSERT_TRUE(fit_em(train, c, vision_starts)) << vision_starts.error;
  c.residual_starts = true;
  ASSERT_TRUE(fit_em(train, c, residual_starts)) << residual_starts.error;
  const double r_none = heldout_rmse(none, test), r_vision = heldout_rmse(vision_starts, test),
               r_residual = heldout_rmse(residual_starts, test);
  std::printf("K = 3 held-out RMSE: none %.2f, slip from vision starts %.2f, with residual starts %.2f\n", r_none,
              r_vision, r_residual);
  EXPECT_NEAR(r_vision, r_none, 0.05);  // stays in vision's partition
  EXPECT_LT(r_residual, 0.85 * r_none) << r_residual << " vs " << r_none;
  // The look-alikes 0 and 1 apart, the slip-alikes 2 and 3 together.
  EXPECT_NE(majority_component(residual_starts, train, 0), majority_component(residual_starts, train, 1));
  EXPECT_EQ(majority_component(residual_starts, train, 2), majority_component(residual_starts, train, 3));
  EXPECT_EQ(majority_component(vision_starts, train, 0), majority_component(vision_starts, train, 1));
  // The winner is a residual start (restarts 2 and 3 of every four).
  const auto& p = residual_starts.restart_predictive_log_likelihoods;
  const int winner = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
  EXPECT_GE(winner % 4, 2) << winner;
}

// The examples in a seeded random order: make() lists them class by class, and the
// cross-validation's contiguous blocks (stretches of traverse on real streams) would then each
// hold out most of one class.
EmData shuffled(const EmData& d, std::uint64_t seed) {
  std::vector<Eigen::Index> order(static_cast<std::size_t>(d.x.rows()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  sim::Rng rng(seed);
  for (std::size_t i = order.size(); i > 1; --i) {
    std::swap(order[i - 1], order[static_cast<std::size_t>(rng.uniform() * static_cast<double>(i)) % i]);
  }
  EmData out;
  out.x.resize(d.x.rows(), d.x.cols());
  for (std::size_t r = 0; r < order.size(); ++r) {
    const auto i = static_cast<std::size_t>(order[r]);
    out.x.row(static_cast<Eigen::Index>(r)) = d.x.row(order[r]);
    out.pitch_deg.push_back(d.pitch_deg[i]);
    out.slip_pct.push_back(d.slip_pct[i]);
    out.label.push_back(d.label[i]);
  }
  return out;
}

// Cross-validated selection (--select cv): every restart is scored on held-out blocks of the
// training examples, each predicted by the restart's optimum refitted without it; the winner is
// the best of those scores, and the score is a held-out one (below the training fit's).
TEST(AutoEm, CrossValidatedSelectionPicksTheBestHeldOutScore) {
  const EmData train = shuffled(make(11, 60), 5), test = make(12, 200);
  EmConfig c;
  c.components = 3;
  c.supervision = Supervision::Slip;
  c.residual_starts = true;
  c.select = EmConfig::Select::CrossValidated;
  EmResult cv, again, predictive;
  ASSERT_TRUE(fit_em(train, c, cv)) << cv.error;
  ASSERT_TRUE(fit_em(train, c, again)) << again.error;
  c.select = EmConfig::Select::Predictive;
  ASSERT_TRUE(fit_em(train, c, predictive)) << predictive.error;
  const auto& s = cv.restart_cv_log_likelihoods;
  ASSERT_EQ(s.size(), 8u);
  EXPECT_TRUE(predictive.restart_cv_log_likelihoods.empty());
  const auto winner = static_cast<std::size_t>(std::max_element(s.begin(), s.end()) - s.begin());
  std::printf("cv winner %zu (score %.2f, training %.2f); predictive rule's winner training %.2f\n", winner, s[winner],
              cv.restart_predictive_log_likelihoods[winner], predictive.predictive_log_likelihood);
  EXPECT_EQ(cv.winner, static_cast<int>(winner));
  EXPECT_EQ(cv.predictive_log_likelihood, cv.restart_predictive_log_likelihoods[winner]);
  // (Which restart each rule picks is not asserted: here several restarts end on the same
  // partition with scores equal to rounding, and on aarch64 the two rules picked the same one
  // where on x86-64 they differ. The held-out-below-fit check below is what tells the rule apart
  // from scoring the training fit.)
  for (std::size_t r = 0; r < s.size(); ++r) {
    EXPECT_TRUE(std::isfinite(s[r])) << r;
    EXPECT_LT(s[r], cv.restart_predictive_log_likelihoods[r]) << r;  // held out: worse than the fit's own
  }
  EXPECT_EQ(again.restart_cv_log_likelihoods, s);  // deterministic
  const double r_cv = heldout_rmse(cv, test), r_pred = heldout_rmse(predictive, test);
  std::printf("K = 3 held-out RMSE: cv selection %.2f, predictive selection %.2f\n", r_cv, r_pred);
  EXPECT_LT(r_cv, 1.05 * r_pred);
  // Chapter 4's fit has no cross-validation: refused, not silently the other rule.
  c.select = EmConfig::Select::CrossValidated;
  EmResult mfa;
  EXPECT_FALSE(fit_mfa(train, c, mfa));
  EXPECT_NE(mfa.error.find("gmm"), std::string::npos) << mfa.error;
}

// The diagnostic class start (--start-classes): restart 0 begins at the true classes grouped into
// components. With no iteration the fit is that partition's own model (every class in its
// component); a grouping that leaves a class without a component is refused.
TEST(AutoEm, ClassStartBeginsAtTheGroupedTrueClasses) {
  const EmData d = make(21, 60);
  EmConfig c;
  c.components = 3;
  c.supervision = Supervision::Slip;
  c.restarts = 1;
  c.max_iterations = 0;
  c.start_classes = {0, 1, 2, 2};  // the slip's partition {0} {1} {2 + 3}
  EmResult r;
  ASSERT_TRUE(fit_em(d, c, r)) << r.error;
  EXPECT_EQ(r.iterations, 0);
  EXPECT_NE(majority_component(r, d, 0), majority_component(r, d, 1));
  EXPECT_EQ(majority_component(r, d, 2), majority_component(r, d, 3));
  EXPECT_EQ(majority_component(r, d, 0), 0);
  EXPECT_EQ(majority_component(r, d, 1), 1);
  EXPECT_EQ(majority_component(r, d, 2), 2);
  c.start_classes = {0, 1, 2};  // class 3 starts nowhere
  EXPECT_FALSE(fit_em(d, c, r));
  EXPECT_NE(r.error.find("no start component"), std::string::npos) << r.error;
  c.start_classes = {0, 1, 3, 2};  // component 3 of 3
  EXPECT_FALSE(fit_em(d, c, r));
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
  auto m = std::make_unique<auto_terrain::AutoTerrainModel>();
  m->dims = 2;
  std::string err;
  EXPECT_TRUE(to_flight_components(r, *m, &err)) << err;
}

// The discriminative gate (EmConfig::Gate::Discriminative): a softmax over vision fitted with the
// experts for the conditional likelihood of the slip (AutoGate.cpp).
EmConfig gated(int k, double prior = 1.0) {
  EmConfig c;
  c.components = k;
  c.supervision = Supervision::Slip;
  c.gate = EmConfig::Gate::Discriminative;
  c.gate_prior = prior;
  return c;
}

// softmax_j(w_j·x + b_j) of the fitted gate.
std::vector<double> gate_of(const EmResult& r, const Eigen::VectorXd& x) {
  const Eigen::VectorXd a = r.gate_w * x + r.gate_b;
  double top = -std::numeric_limits<double>::infinity(), s = 0;
  for (Eigen::Index j = 0; j < a.size(); ++j) top = std::max(top, a[j]);
  std::vector<double> g(static_cast<std::size_t>(a.size()));
  for (Eigen::Index j = 0; j < a.size(); ++j) s += (g[static_cast<std::size_t>(j)] = std::exp(a[j] - top));
  for (double& v : g) v /= s;
  return g;
}

// Generalised EM: every iteration's E-step ends at a conditional log-likelihood (minus the gate
// prior) no lower than the one before, and the reported objective is that of the final model.
TEST(AutoGate, ConditionalLikelihoodNeverDecreases) {
  for (const int k : {3, 4}) {
    const EmData d = make(11, 60);
    EmResult r;
    ASSERT_TRUE(fit_em(d, gated(k), r)) << r.error;
    ASSERT_GE(r.objective_trace.size(), 3u);
    for (std::size_t t = 1; t < r.objective_trace.size(); ++t) {
      const double before = r.objective_trace[t - 1], after = r.objective_trace[t];
      EXPECT_GE(after, before - 1e-9 * (1.0 + std::fabs(before))) << "K " << k << " iteration " << t;
    }
    EXPECT_EQ(r.objective_decreases, 0);
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.restarts_run, 9);  // 8 k-means starts + the generative fit's responsibilities
    double prior = 0.5 * r.gate_w.squaredNorm() + 0.5e-6 * r.gate_b.squaredNorm();
    for (const EmComponent& e : r.components) {
      double t2 = 1e-9 * e.theta[0] * e.theta[0];
      for (int b = 1; b < auto_terrain::kSlipBasis; ++b) t2 += e.theta[b] * e.theta[b];
      prior += 0.5 * t2 / (e.sigma_pct * e.sigma_pct);
    }
    EXPECT_NEAR(gate_conditional_ll(d, r.gate_w, r.gate_b, r.components) - prior, r.log_likelihood,
                1e-6 * std::fabs(r.log_likelihood));
    std::printf("K = %d: %zu iterations, objective %.3f -> %.3f, %d expert updates refused, %d Newton steps\n", k,
                r.objective_trace.size(), r.objective_trace.front(), r.objective_trace.back(), r.expert_updates_refused,
                r.gate_newton_steps);
  }
}

// The thesis's K = 3 case of ResidualStartsFindTheSlipPartitionVisionStartsMiss: the generative EM
// from vision starts stays in vision's partition {0 + 1} {2} {3}; the gate fitted for the slip's
// predictive likelihood, from the same starts, separates the look-alikes 0 and 1.
TEST(AutoGate, SeparatesTheLookAlikesTheGenerativeEmMerges) {
  const EmData train = make(11, 60), test = make(12, 200);
  EmConfig c = gated(3);
  EmResult generative, discriminative;
  c.gate = EmConfig::Gate::Generative;
  ASSERT_TRUE(fit_em(train, c, generative)) << generative.error;
  c.gate = EmConfig::Gate::Discriminative;
  ASSERT_TRUE(fit_em(train, c, discriminative)) << discriminative.error;
  const double r_gen = heldout_rmse(generative, test), r_dis = heldout_rmse(discriminative, test);
  std::printf("K = 3 held-out RMSE: generative %.2f, discriminative gate %.2f (winner %d)\n", r_gen, r_dis,
              discriminative.winner);
  EXPECT_EQ(majority_component(generative, train, 0), majority_component(generative, train, 1));
  EXPECT_NE(majority_component(discriminative, train, 0), majority_component(discriminative, train, 1));
  EXPECT_LT(r_dis, 0.85 * r_gen) << r_dis << " vs " << r_gen;
}

// More components than the slip needs, on few examples (docs/slip.md §7: mars-yard 301,302/401, K = 5
// for 69 examples): the conditional likelihood lets a component the experts do not need lose its
// gate mass. It is dropped (K effective < K, counted) and the fit goes on; re-seeding it with the
// worst-explained examples (the generative fit's rule) resurrected it until the limit and refused
// the fit ("components kept emptying").
TEST(AutoGate, AComponentThatEmptiesIsDroppedNotReseeded) {
  const EmData train = make(21, 15), test = make(22, 200);
  EmConfig c = gated(8, 0.01);
  EmResult r;
  ASSERT_TRUE(fit_em(train, c, r)) << r.error;
  const int k_eff = static_cast<int>(r.components.size());
  std::printf("K = 8 on %d examples: %d components kept, %d dropped, %d iterations, held-out RMSE %.2f\n",
              static_cast<int>(train.x.rows()), k_eff, r.components_dropped, r.iterations, heldout_rmse(r, test));
  EXPECT_LT(k_eff, 8);
  EXPECT_GE(k_eff, 1);
  EXPECT_GT(r.components_dropped, 0);
  EXPECT_EQ(r.gate_w.rows(), k_eff);
  EXPECT_EQ(r.gate_b.size(), k_eff);
  EXPECT_EQ(r.resp.cols(), k_eff);
  for (Eigen::Index j = 0; j < r.resp.cols(); ++j) EXPECT_GE(r.resp.col(j).sum(), c.min_examples_per_component);
  EXPECT_EQ(r.objective_decreases, 0);
  EXPECT_TRUE(std::isfinite(r.log_likelihood));
  EXPECT_LT(heldout_rmse(r, test), 12.0);
  auto m = std::make_unique<auto_terrain::AutoTerrainModel>();
  m->dims = 2;
  std::string err;
  EXPECT_TRUE(to_flight_components(r, *m, &err)) << err;
  EXPECT_EQ(m->components, k_eff);
}

// Flight needs no new file: the gate goes into auto_terrain.model version 1 as the Gaussian
// posterior it equals (μ_j = w_j, Σ = I, log π_j = b_j + |w_j|²/2 − logsumexp), and the decoded
// file's vision_posterior answers the gate's g_j(x) to float rounding, also far from the data.
TEST(AutoGate, FlightFileAnswersTheGate) {
  const EmData d = make(11, 60), test = make(13, 50);
  EmResult r;
  ASSERT_TRUE(fit_em(d, gated(3), r)) << r.error;
  auto m = std::make_unique<auto_terrain::AutoTerrainModel>();
  m->dims = 2;  // x given directly: two "histogram" rows of a 2-value feature vector, unit scale
  m->feature_length = 2;
  m->histogram_dims = 2;
  m->projection[0] = m->projection[3] = 1.0;
  m->scale[0] = m->scale[1] = 1.0;
  std::string err;
  ASSERT_TRUE(to_flight_components(r, *m, &err)) << err;
  std::vector<std::uint8_t> bytes(auto_terrain::auto_model_bytes(*m));
  ASSERT_EQ(auto_terrain::encode_auto_model(*m, bytes.data(), bytes.size()), bytes.size());
  auto back = std::make_unique<auto_terrain::AutoTerrainModel>();
  char why[200] = {};
  ASSERT_EQ(auto_terrain::decode_auto_model(bytes.data(), bytes.size(), *back, why, sizeof why), Status::Ok) << why;
  EXPECT_EQ(back->kind, auto_terrain::kAutoGaussian);
  Eigen::MatrixXd xs = test.x;
  xs.conservativeResize(xs.rows() + 2, Eigen::NoChange);
  xs.row(xs.rows() - 2) << 12.0, -9.0;  // far outside the training data
  xs.row(xs.rows() - 1) << -7.0, 15.0;
  for (Eigen::Index i = 0; i < xs.rows(); ++i) {
    const Eigen::VectorXd xi = xs.row(i).transpose();
    const std::vector<double> g = gate_of(r, xi);
    ClassDistribution p;
    ASSERT_TRUE(auto_terrain::vision_posterior(*back, xi.data(), p));
    for (std::size_t j = 0; j < g.size(); ++j) EXPECT_NEAR(p.p[j], g[j], 1e-6) << "example " << i << " component " << j;
  }
}

TEST(AutoGate, BadInputIsAClearErrorOrAFiniteModel) {
  EmData d = make(4, 40);
  EmResult r;
  d.slip_pct[7] = NAN;
  EXPECT_FALSE(fit_em(d, gated(3), r));
  EXPECT_NE(r.error.find("non-finite slip"), std::string::npos) << r.error;
  d = make(4, 3);
  EXPECT_FALSE(fit_em(d, gated(3), r));
  EXPECT_NE(r.error.find("too few"), std::string::npos) << r.error;
  d = make(4, 40);
  EXPECT_FALSE(fit_em(d, gated(3, -1.0), r));
  EXPECT_NE(r.error.find("gate prior"), std::string::npos) << r.error;
  EmConfig none = gated(3);
  none.supervision = Supervision::None;
  EXPECT_FALSE(fit_em(d, none, r));
  EXPECT_NE(r.error.find("slip supervision"), std::string::npos) << r.error;
  // A constant feature (2.0: confounded with the biases, whose prior is 1e-6 of the weights'):
  // its weights stay near the prior's 0, the model finite.
  d = make(5, 30);
  d.x.col(1).setConstant(2.0);
  ASSERT_TRUE(fit_em(d, gated(4), r)) << r.error;
  EXPECT_TRUE(r.gate_w.allFinite());
  EXPECT_NEAR(r.gate_w.col(1).norm(), 0.0, 1e-4);
  for (const EmComponent& e : r.components) {
    EXPECT_TRUE(e.mean.allFinite());
    EXPECT_GE(e.sigma_pct, 0.5);
    for (double t : e.theta) EXPECT_TRUE(std::isfinite(t));
  }
  // No prior on terrains vision separates perfectly: the softmax's weights grow every M-step
  // (the likelihood has no maximum). Bounded iterations end either in a finite model or in the
  // saturation error, never in a NaN or underflowed weight.
  d = make(6, 40, 6.0);
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) d.x.row(i) *= 30.0;
  EmConfig sat = gated(4, 0.0);
  sat.max_iterations = 300;
  const bool ok = fit_em(d, sat, r);
  std::printf("unregularised separable gate: %s, |w| %.1f\n", ok ? "fitted" : r.error.c_str(),
              ok ? r.gate_w.norm() : 0.0);
  if (ok) {
    EXPECT_TRUE(r.gate_w.allFinite());
    for (const EmComponent& e : r.components) EXPECT_GT(e.weight, 0.0);
    auto m = std::make_unique<auto_terrain::AutoTerrainModel>();
    m->dims = 2;
    std::string err;
    EXPECT_TRUE(to_flight_components(r, *m, &err)) << err;
  } else {
    EXPECT_NE(r.error.find("saturated"), std::string::npos) << r.error;
  }
}

// Chapter 4 data: the same four terrains, their 2-D visual position z seen through a D = 40
// feature vector x = A z + b + noise (a factor structure: loadings A, per-value noise of its own
// level), as a texton histogram is a redundant high-dimensional view of a few terrain properties.
EmData make_high(std::uint64_t seed, int per_class, int dims = 40) {
  const EmData low = make(seed, per_class);
  sim::Rng rng(99);  // the same map A, b, noise levels for every seed
  Eigen::MatrixXd a(dims, 2);
  Eigen::VectorXd b(dims), noise(dims);
  for (int r = 0; r < dims; ++r) {
    a(r, 0) = rng.normal();
    a(r, 1) = rng.normal();
    b[r] = rng.uniform(-1.0, 1.0);
    noise[r] = rng.uniform(0.2, 0.6);
  }
  sim::Rng nrng(seed + 1000);
  EmData d = low;
  d.x.resize(low.x.rows(), dims);
  for (Eigen::Index i = 0; i < low.x.rows(); ++i) {
    for (int r = 0; r < dims; ++r) d.x(i, r) = a.row(r).dot(low.x.row(i)) + b[r] + noise[r] * nrng.normal();
  }
  return d;
}

EmResult fit_m(const EmData& d, Supervision s, int k, std::uint64_t seed = 1) { return fit(d, s, k, seed, true); }

TEST(AutoMfa, FactorDensityEqualsTheFullCovarianceGaussian) {
  sim::Rng rng(3);
  EmComponent c;
  const int dd = 7, q = 2;
  c.mean = Eigen::VectorXd(dd);
  c.loadings = Eigen::MatrixXd(dd, q);
  c.psi = Eigen::VectorXd(dd);
  Eigen::VectorXd x(dd);
  for (int r = 0; r < dd; ++r) {
    c.mean[r] = rng.normal();
    c.psi[r] = rng.uniform(0.1, 2.0);
    x[r] = rng.normal();
    for (int k = 0; k < q; ++k) c.loadings(r, k) = rng.normal();
  }
  const Eigen::MatrixXd cov = c.loadings * c.loadings.transpose() + Eigen::MatrixXd(c.psi.asDiagonal());
  const Eigen::LLT<Eigen::MatrixXd> llt(cov);
  const Eigen::VectorXd u = llt.matrixL().solve(x - c.mean);
  const double want = -0.5 * (dd * std::log(2 * M_PI) + u.squaredNorm()) -
                      Eigen::MatrixXd(llt.matrixL()).diagonal().array().log().sum();
  EXPECT_NEAR(detail::factor_log_density(c, x), want, 1e-9);
}

// 300 examples per terrain in D = 24. With 120 per terrain in D = 40 (160 parameters per analyser)
// the analysers overfit and slip supervision, though it raised the training agreement (0.75 ->
// 0.91), predicted the held-out slip no better than vision alone (13.0 vs 12.0 %; labels 11.5 %):
// docs/slip.md §7.
TEST(AutoMfa, SlipSupervisionSeparatesLookAlikesInHighDimensions) {
  const EmData train = make_high(1, 300, 24), test = make_high(2, 120, 24);
  const EmResult none = fit_m(train, Supervision::None, 4), slip = fit_m(train, Supervision::Slip, 4),
                 labels = fit_m(train, Supervision::Labels, 4);
  const double r_none = heldout_rmse(none, test), r_slip = heldout_rmse(slip, test), r_labels = heldout_rmse(labels, test);
  std::printf("mfa held-out RMSE: none %.2f, slip %.2f, labels %.2f (iterations %d, %s)\n", r_none, r_slip, r_labels,
              slip.iterations, slip.converged ? "converged" : "not converged");
  EXPECT_EQ(labels.components.size(), 4u);
  std::printf("mfa agreement: none %.3f, slip %.3f\n", agreement(none, train), agreement(slip, train));
  EXPECT_GT(agreement(slip, train), agreement(none, train) + 0.1);
  EXPECT_LT(r_slip, 0.9 * r_none) << r_slip << " vs " << r_none;
  EXPECT_LT(r_slip, 1.05 * r_labels) << r_slip << " vs " << r_labels;
  for (const EmComponent& c : slip.components) {
    EXPECT_EQ(c.loadings.rows(), 24);
    EXPECT_EQ(c.loadings.cols(), 2);
  }
}

TEST(AutoMfa, SlipCurvesNeverFallAsThePitchGrows) {
  // Slip that falls with pitch on one terrain (noise the unconstrained fit would follow).
  EmData d = make_high(6, 60);
  for (std::size_t i = 0; i < d.slip_pct.size(); ++i) {
    if (d.label[i] == 2) d.slip_pct[i] = 30.0 - 1.5 * d.pitch_deg[i];
  }
  for (Supervision s : {Supervision::None, Supervision::Slip, Supervision::Labels}) {
    const EmResult r = fit_m(d, s, 4);
    for (const EmComponent& c : r.components) {
      for (int k = 1; k < auto_terrain::kSlipBasis; ++k) EXPECT_GE(c.theta[k], 0.0);
      double prev = -1e300;
      for (double y = -20.0; y <= 25.0; y += 0.5) {
        const double f = detail::slip_at(c, y);
        EXPECT_GE(f, prev - 1e-12) << "at " << y;
        prev = f;
      }
    }
  }
  // The chapter-3 fit (unconstrained) does follow the falling slip: the constraint is what holds it.
  EmConfig c;
  c.components = 4;
  c.supervision = Supervision::Labels;
  const EmData low = [&] {
    EmData l = make(6, 60);
    for (std::size_t i = 0; i < l.slip_pct.size(); ++i) {
      if (l.label[i] == 2) l.slip_pct[i] = 30.0 - 1.5 * l.pitch_deg[i];
    }
    return l;
  }();
  EmResult g;
  ASSERT_TRUE(fit_em(low, c, g)) << g.error;
  EXPECT_LT(detail::slip_at(g.components[2], 10.0), detail::slip_at(g.components[2], 0.0));
}

TEST(AutoMfa, SameSeedSameModelAndFliesAsFitted) {
  const EmData d = make_high(3, 60), test = make_high(4, 30);
  const EmResult a = fit_m(d, Supervision::Slip, 3, 5), b = fit_m(d, Supervision::Slip, 3, 5);
  ASSERT_EQ(a.components.size(), b.components.size());
  EXPECT_EQ(a.log_likelihood, b.log_likelihood);
  for (std::size_t j = 0; j < a.components.size(); ++j) {
    EXPECT_EQ(a.components[j].theta[2], b.components[j].theta[2]);
    EXPECT_EQ(a.components[j].loadings, b.components[j].loadings);
  }
  EXPECT_EQ(a.restarts_run, 8);
  // The flight model (file version 2) answers the posterior the ground fit computes.
  auto m = std::make_unique<auto_terrain::AutoTerrainModel>();
  m->kind = auto_terrain::kAutoFactor;
  m->dims = 40;
  m->feature_length = 40;
  m->latent_dims = 2;
  std::string err;
  ASSERT_TRUE(to_flight_factors(a, *m, &err)) << err;
  std::vector<std::uint8_t> bytes(auto_terrain::auto_model_bytes(*m));
  ASSERT_EQ(auto_terrain::encode_auto_model(*m, bytes.data(), bytes.size()), bytes.size());
  auto back = std::make_unique<auto_terrain::AutoTerrainModel>();
  char why[200] = {};
  ASSERT_EQ(auto_terrain::decode_auto_model(bytes.data(), bytes.size(), *back, why, sizeof why), Status::Ok) << why;
  for (Eigen::Index i = 0; i < test.x.rows(); ++i) {
    std::vector<double> post;
    double s = 0, sd = 0;
    predict(a, test.x.row(i).transpose(), 0.0, s, sd, &post);
    const Eigen::VectorXd xi = test.x.row(i).transpose();
    ClassDistribution p;
    ASSERT_TRUE(auto_terrain::vision_posterior(*back, xi.data(), p));
    for (std::size_t j = 0; j < post.size(); ++j) EXPECT_NEAR(p.p[j], post[j], 1e-5);
  }
}

TEST(AutoMfa, BadInputIsAClearErrorNeverANaNModel) {
  EmData d = make_high(4, 40);
  EmConfig c;
  c.components = 3;
  EmResult r;
  d.slip_pct[7] = NAN;
  EXPECT_FALSE(fit_mfa(d, c, r));
  EXPECT_NE(r.error.find("non-finite slip"), std::string::npos) << r.error;
  d = make_high(4, 3);
  EXPECT_FALSE(fit_mfa(d, c, r));
  EXPECT_NE(r.error.find("too few"), std::string::npos) << r.error;
  d = make_high(4, 40);
  c.latent_dims = 40;
  EXPECT_FALSE(fit_mfa(d, c, r));
  EXPECT_NE(r.error.find("latent"), std::string::npos) << r.error;
  c.latent_dims = 2;
  d.x(3, 5) = NAN;
  EXPECT_FALSE(fit_mfa(d, c, r));
  EXPECT_NE(r.error.find("non-finite visual"), std::string::npos) << r.error;
  d = make_high(5, 10);
  c.components = 8;
  EXPECT_FALSE(fit_mfa(d, c, r));
  EXPECT_NE(r.error.find("emptying"), std::string::npos) << r.error;
  // Fewer examples than dimensions (a full covariance would be singular) and constant features:
  // the noise floor keeps every parameter finite.
  d = make_high(5, 8, 60);
  d.x.col(1).setConstant(2.0);
  d.x.col(7).setZero();
  c.components = 2;
  ASSERT_TRUE(fit_mfa(d, c, r)) << r.error;
  for (const EmComponent& e : r.components) {
    EXPECT_TRUE(e.loadings.allFinite());
    EXPECT_TRUE(e.mean.allFinite());
    EXPECT_GE(e.psi.minCoeff(), c.psi_floor);
    for (double t : e.theta) EXPECT_TRUE(std::isfinite(t));
  }
  EXPECT_TRUE(std::isfinite(r.log_likelihood));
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
