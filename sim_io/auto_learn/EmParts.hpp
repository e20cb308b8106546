#pragma once
// Pieces shared by the chapter-3 Gaussian EM (AutoEm.cpp) and the chapter-4 mixture of factor
// analysers (AutoMfa.cpp): the slip curve fit, slip densities, k-means++ seeding, re-seeding of
// emptied components, input validation. Ground only.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "sim_io/auto_learn/AutoEm.hpp"
#include "sim_io/sim/Prng.hpp"

namespace slipnav::auto_learn::detail {

constexpr double kLog2Pi = 1.8378770664093453;

// Plain loops rather than Eigen's sum(), mean() and maxCoeff() on dynamic vectors: GCC 12 for armhf
// inlines their read of the first element and, seeing the empty vector's null data, stops the build
// with -Wnull-dereference. An empty vector sums to 0 and has no largest element (index 0, untouched).
inline double sum_of(const Eigen::VectorXd& v) {
  double total = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) total += v[i];
  return total;
}
inline double mean_of(const Eigen::VectorXd& v) {
  return v.size() > 0 ? sum_of(v) / static_cast<double>(v.size()) : 0.0;
}
// Deterministic sign of an eigenvector: its largest-magnitude entry (the first of equals) is positive.
inline void make_largest_entry_positive(Eigen::VectorXd& v) {
  Eigen::Index top = 0;
  for (Eigen::Index i = 1; i < v.size(); ++i) {
    if (std::abs(v[i]) > std::abs(v[top])) top = i;
  }
  if (v.size() > 0 && v[top] < 0.0) v = -v;
}

double slip_at(const EmComponent& c, double pitch_deg);
double log_slip(const EmComponent& c, double pitch_deg, double slip_pct);
// Weighted ridge least squares of the slip curve (cfg.ridge on the non-constant θ), residual σ and
// the learned pitch range. With cfg.monotone the slope term and the three sigmoid weights are
// constrained non-negative (f then never falls as the pitch grows): the exact constrained optimum,
// found by solving the unconstrained problem on each of the 16 sets of free weights and keeping
// the best feasible one.
void fit_slip(const EmData& d, const Eigen::VectorXd& r, const EmConfig& cfg, EmComponent& c);
// Hard k-means assignment (k-means++ seeds from rng, 30 Lloyd iterations) of the rows of pts.
Eigen::MatrixXd kmeans_init(const Eigen::MatrixXd& pts, int k, sim::Rng& rng);
// Components whose responsibility sum fell below cfg.min_examples_per_component get the
// 2·min worst-explained examples (lowest best_logp). Returns how many were re-seeded.
int reseed_empty(const EmConfig& cfg, const Eigen::VectorXd& best_logp, Eigen::MatrixXd& resp);
// Bad input: message in err. max_dims bounds the feature dimension; need_full_rank asks for more
// examples than dimensions (a full covariance), which a factor analyser does not need.
bool validate(const EmData& d, const EmConfig& cfg, int max_dims, bool need_full_rank, std::string& err);
// log N(x; μ, W Wᵀ + diag(ψ)) of a factor-analyser component (AutoMfa.cpp).
double factor_log_density(const EmComponent& c, const Eigen::VectorXd& x);
// Labels supervision: hard responsibilities (n x classes) from d.label and the sorted classes
// present; false (err) with no class, too many, or a class of fewer than 2 examples.
bool label_responsibilities(const EmData& d, Eigen::MatrixXd& resp, std::vector<int>& classes, std::string& err);

// A restart's outcome, as both fits keep it (F: their fit struct with these members).
template <class F>
void take_fit(const F& f, EmResult& out) {
  out.components = f.comps;
  out.resp = f.resp;
  out.log_likelihood = f.ll;
  out.vision_log_likelihood = f.vision_ll;
  out.predictive_log_likelihood = f.predictive_ll;
  out.iterations = f.iterations;
  out.converged = f.converged;
  out.reseeded = f.reseeded;
}

// The end of a labelled fit, both kinds: the responsibilities go back to the true labels' (hard:
// the E-step that preceded only filled in the likelihoods), one restart, converged by definition.
template <class F>
bool finish_labels(F& f, const Eigen::MatrixXd& hard, int iterations, const std::vector<int>& classes, EmResult& out) {
  f.resp = hard;
  f.iterations = iterations;
  f.converged = true;
  take_fit(f, out);
  out.restarts_run = 1;
  out.winner = 0;
  out.label_classes = classes;
  return true;
}

// Which start a restart takes. Vision: k-means on pts (the visual features); VisionSlip: pts with
// the standardised slip appended; VisionResidual: pts with the standardised residual of one slip
// curve for every example appended (weight cfg.residual_seed_weight); Residual: that residual
// alone. The residual starts (cfg.residual_starts, Slip only: restarts 2 and 3 of every four) run
// at full slip weight from the first iteration.
// Classes: the true classes grouped by cfg.start_classes (restart 0 only, a diagnostic), at full
// slip weight.
enum class Start { Vision, VisionSlip, VisionResidual, Residual, Classes };
Start start_of(const EmConfig& cfg, int restart);
// The restart's own configuration: no anneal for the residual starts.
EmConfig restart_config(const EmConfig& cfg, int restart);
// Seed points of a restart (start_of).
Eigen::MatrixXd seed_points(const EmData& d, const EmConfig& cfg, const Eigen::MatrixXd& pts, int restart);
// A restart's initial hard responsibilities: k-means on its seed points, or (Start::Classes) the
// grouped true classes; false (err) when a class start names a component out of range or leaves
// an example without one.
bool start_responsibilities(const EmData& d, const EmConfig& cfg, const Eigen::MatrixXd& pts, int restart,
                            sim::Rng& rng, Eigen::MatrixXd& resp, std::string& err);

// The EM iterations of one restart, both fits: re-seed emptied components, step(slip weight)
// (M-step then E-step; false on failure, f.why = step_failure), until the log-likelihood changes
// by less than cfg.tolerance of itself at full slip weight. Slip supervision is brought in
// gradually (weight it / anneal_iterations up to 1, then the thesis's model exactly): the
// partition starts from what vision sees and the slip moves its boundaries, rather than the slip
// alone carving components by slope range. False: the restart is abandoned (f.why says why).
template <class F, class Step>
bool iterate(const EmConfig& cfg, const char* step_failure, Eigen::VectorXd& best_logp, F& f, Step step) {
  const bool slip = cfg.supervision == Supervision::Slip;
  const auto weight_at = [&](int it) {
    return slip ? std::min(1.0, static_cast<double>(it + 1) / std::max(1, cfg.anneal_iterations)) : 0.0;
  };
  double prev = -std::numeric_limits<double>::infinity();
  for (int it = 0; it < cfg.max_iterations; ++it) {
    const int r = reseed_empty(cfg, best_logp, f.resp);
    f.reseeded += r;
    f.why = "components kept emptying";
    if (f.reseeded > cfg.max_reseeds) return false;
    f.why = step_failure;
    if (!step(weight_at(it))) return false;
    f.iterations = it + 1;
    f.why = "the log-likelihood is not finite";
    if (!std::isfinite(f.ll)) return false;
    if (r == 0 && weight_at(it) == (slip ? 1.0 : 0.0) && std::fabs(f.ll - prev) <= cfg.tolerance * std::fabs(f.ll)) {
      f.converged = true;
      break;
    }
    prev = f.ll;
  }
  return true;
}

// Runs cfg.restarts restarts (run(r) -> F) and keeps the winner: the highest log-likelihood of the
// fitted model (None: vision), or with Slip the highest predictive log-likelihood (ties in the
// joint likelihood are common: a split by slope range explains the slip as well as a split by
// terrain, but vision cannot tell it). Every restart's figures go into out.
template <class F, class Run>
bool best_restart(const EmConfig& cfg, Run run, EmResult& out) {
  F best;
  std::string why;
  const bool slip = cfg.supervision == Supervision::Slip;
  const bool predictive = slip && cfg.select == EmConfig::Select::Predictive;
  const bool cv = slip && cfg.select == EmConfig::Select::CrossValidated;
  const auto score = [&](const F& f) { return cv ? f.cv_ll : predictive ? f.predictive_ll : f.ll; };
  for (int r = 0; r < (cfg.restarts > 1 ? cfg.restarts : 1); ++r) {
    F f = run(r);
    ++out.restarts_run;
    out.restart_log_likelihoods.push_back(f.ok ? f.ll : -std::numeric_limits<double>::infinity());
    out.restart_predictive_log_likelihoods.push_back(f.ok ? f.predictive_ll : -std::numeric_limits<double>::infinity());
    if (cv) out.restart_cv_log_likelihoods.push_back(f.ok ? f.cv_ll : -std::numeric_limits<double>::infinity());
    if (!f.ok && why.find(f.why) == std::string::npos) why += std::string(why.empty() ? "" : "; ") + f.why;
    if (f.ok && (!best.ok || score(f) > score(best))) {
      best = std::move(f);
      out.winner = r;
    }
  }
  if (!best.ok) {
    out.error = "no restart converged to a usable model: " + why;
    return false;
  }
  take_fit(best, out);
  return true;
}

}  // namespace slipnav::auto_learn::detail
