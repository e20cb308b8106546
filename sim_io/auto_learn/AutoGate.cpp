// A mixture of experts whose vision gate is trained for the predictive (conditional) likelihood
// (EmConfig::Gate::Discriminative; docs/slip.md §7). The generative EM maximises p(x, z | y), in
// which the 6-D vision density outweighs the slip; flight uses only P(j | x) f_j(y), so here the
// gate is fitted for exactly that:
//   L = Σ_i log Σ_j g_j(x_i) N(z_i; f_j(y_i), σ_j²) − λ/2 Σ_j |w_j|² − ε/2 |b|² − Σ_j ρ |θ_j'|² / (2σ_j²),
//   g_j(x) = softmax_j(w_j·x + b_j),
// λ = EmConfig::gate_prior (a Gaussian prior on the weights), ε a tiny prior on the biases that
// only removes the softmax's common shift from Newton's system, and the chapter-3 ridge ρ on the
// curves' non-constant θ' written as the conjugate prior it is (θ_j' ~ N(0, σ_j²/ρ): ridge
// regression's MAP; 1e-9 on the constant, as detail::fit_slip). Generalised EM: E-step
// h_ij ∝ g_j(x_i) N(z_i; f_j(y_i), σ_j²); M-step, each block raising the EM bound: the gate by at
// most gate_newton_steps Newton steps, each halved until the gate's part does not fall; each
// expert's θ_j by the chapter-3 weighted ridge least squares (the exact maximiser, whatever σ_j),
// then σ_j² = (weighted residual sum of squares + ρ|θ_j'|²) / Σ_i h_ij, floored (exact given θ_j).
// A new expert that would lower its part of the bound anyway (rounding, the 1e-12 weights the fit
// skips) is refused and counted. While fitting, a curve is evaluated unclamped (the pitch range is
// a flight-side guard, set from the final responsibilities).
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim_io/auto_learn/AutoEm.hpp"
#include "sim_io/auto_learn/EmParts.hpp"
#include "sim_io/sim/Prng.hpp"

namespace slipnav::auto_learn {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kOpen = 1e300;         // an expert's pitch range while fitting: no clamp
constexpr double kBiasPrior = 1e-6;     // ε above
constexpr int kFirstNewtonSteps = 50;   // the gate's first fit, from zero to the start's partition
constexpr double kMinLogWeight = -700;  // exp() of less underflows: the gate saturated

struct Softmax {
  Eigen::MatrixXd w;  // K x d
  Eigen::VectorXd b;  // K
};

// log g_j(x_i), n x K (a stable log-softmax).
Eigen::MatrixXd log_gate(const Eigen::MatrixXd& x, const Softmax& g) {
  Eigen::MatrixXd a = x * g.w.transpose();
  a.rowwise() += g.b.transpose();
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    double top = -kInf;
    for (Eigen::Index j = 0; j < a.cols(); ++j) top = std::max(top, a(i, j));
    double s = 0;
    for (Eigen::Index j = 0; j < a.cols(); ++j) s += std::exp(a(i, j) - top);
    const double lse = top + std::log(s);
    for (Eigen::Index j = 0; j < a.cols(); ++j) a(i, j) -= lse;
  }
  return a;
}

double prior_penalty(const Softmax& g, double lambda) {
  return 0.5 * lambda * g.w.squaredNorm() + 0.5 * kBiasPrior * g.b.squaredNorm();
}

// The gate's part of the EM bound: Σ_ij h_ij log g_j(x_i) − prior.
double gate_bound(const Eigen::MatrixXd& x, const Eigen::MatrixXd& h, const Softmax& g, double lambda) {
  const Eigen::MatrixXd lg = log_gate(x, g);
  double q = 0;
  for (Eigen::Index i = 0; i < h.rows(); ++i) {
    for (Eigen::Index j = 0; j < h.cols(); ++j) {
      if (h(i, j) > 0) q += h(i, j) * lg(i, j);
    }
  }
  return q - prior_penalty(g, lambda);
}

// Gradient and negative Hessian of gate_bound in the parameters (w_j, b_j) stacked per component.
void gate_derivatives(const Eigen::MatrixXd& xt, const Eigen::MatrixXd& h, const Eigen::MatrixXd& gm,
                      const Softmax& g, double lambda, Eigen::VectorXd& grad, Eigen::MatrixXd& neg_hess) {
  const Eigen::Index n = xt.rows(), p = xt.cols(), k = gm.cols(), d = p - 1;
  const Eigen::MatrixXd gr = (h - gm).transpose() * xt;  // K x p
  grad.resize(k * p);
  neg_hess = Eigen::MatrixXd::Zero(k * p, k * p);
  for (Eigen::Index j = 0; j < k; ++j) {
    for (Eigen::Index c = 0; c < p; ++c) {
      grad[j * p + c] = gr(j, c) - (c < d ? lambda * g.w(j, c) : kBiasPrior * g.b[j]);
      neg_hess(j * p + c, j * p + c) += c < d ? lambda : kBiasPrior;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::MatrixXd outer = xt.row(i).transpose() * xt.row(i);
    for (Eigen::Index j = 0; j < k; ++j) {
      for (Eigen::Index l = 0; l < k; ++l) {
        const double coef = gm(i, j) * ((j == l ? 1.0 : 0.0) - gm(i, l));
        neg_hess.block(j * p, l * p, p, p) += coef * outer;
      }
    }
  }
}

// The gate's M-step: at most `steps` Newton steps on gate_bound, each halved (at most 30 times)
// until the bound does not fall; stops early when a step no longer raises it. Returns the steps
// taken. The bound is concave (log-softmax of a linear map, Gaussian prior), so Newton converges
// from anywhere with the halving.
int newton_gate(const Eigen::MatrixXd& x, const Eigen::MatrixXd& h, double lambda, int steps, Softmax& g) {
  const Eigen::Index n = x.rows(), d = x.cols(), k = g.w.rows(), p = d + 1;
  Eigen::MatrixXd xt(n, p);
  xt << x, Eigen::VectorXd::Ones(n);
  double q = gate_bound(x, h, g, lambda);
  int taken = 0;
  for (int s = 0; s < steps; ++s) {
    const Eigen::MatrixXd gm = log_gate(x, g).array().exp().matrix();
    Eigen::VectorXd grad;
    Eigen::MatrixXd a;
    gate_derivatives(xt, h, gm, g, lambda, grad, a);
    const Eigen::VectorXd delta = a.ldlt().solve(grad);
    if (!delta.allFinite()) break;
    bool raised = false;
    double t = 1.0;
    for (int half = 0; half < 30; ++half, t *= 0.5) {
      Softmax trial = g;
      for (Eigen::Index j = 0; j < k; ++j) {
        for (Eigen::Index c = 0; c < d; ++c) trial.w(j, c) += t * delta[j * p + c];
        trial.b[j] += t * delta[j * p + d];
      }
      const double qt = gate_bound(x, h, trial, lambda);
      if (qt >= q) {
        raised = qt > q;
        g = std::move(trial);
        q = qt;
        break;
      }
    }
    ++taken;
    if (!raised || grad.norm() <= 1e-10 * (1.0 + std::fabs(q))) break;
  }
  return taken;
}

// ρ|θ'|² + 1e-9 θ_0²: the ridge detail::fit_slip adds.
double theta_ridge(const EmConfig& cfg, const EmComponent& c) {
  double t2 = 0;
  for (int k = 1; k < auto_terrain::kSlipBasis; ++k) t2 += c.theta[k] * c.theta[k];
  return cfg.ridge * t2 + 1e-9 * c.theta[0] * c.theta[0];
}

// Expert j's part of the EM bound: Σ_i h_ij log N(z_i; f_j(y_i), σ_j²) − theta_ridge / (2σ_j²).
double expert_bound(const EmData& d, const EmConfig& cfg, const Eigen::VectorXd& h, const EmComponent& c) {
  double q = 0;
  for (Eigen::Index i = 0; i < h.size(); ++i) {
    if (h[i] > 0) q += h[i] * detail::log_slip(c, d.pitch_deg[static_cast<std::size_t>(i)], d.slip_pct[static_cast<std::size_t>(i)]);
  }
  return q - 0.5 * theta_ridge(cfg, c) / (c.sigma_pct * c.sigma_pct);
}

// θ_j by the chapter-3 weighted ridge least squares, then σ_j from the unclamped curve's weighted
// residuals and the prior's term; kept when `check` is off or it raises expert_bound. True when kept.
bool m_expert(const EmData& d, const EmConfig& cfg, const Eigen::VectorXd& h, bool check, EmComponent& c) {
  EmComponent next = c;
  detail::fit_slip(d, h, cfg, next);
  next.pitch_lo_deg = -kOpen;
  next.pitch_hi_deg = kOpen;
  double sse = 0, wsum = 0;
  for (Eigen::Index i = 0; i < h.size(); ++i) {
    if (!(h[i] > 1e-12)) continue;
    const double e = d.slip_pct[static_cast<std::size_t>(i)] - detail::slip_at(next, d.pitch_deg[static_cast<std::size_t>(i)]);
    sse += h[i] * e * e;
    wsum += h[i];
  }
  const double var = wsum > 0 ? (sse + theta_ridge(cfg, next)) / wsum : 0.0;
  next.sigma_pct = std::max(cfg.min_sigma_pct, std::sqrt(var));
  if (check && !(expert_bound(d, cfg, h, next) >= expert_bound(d, cfg, h, c))) return false;
  c = next;
  return true;
}

struct GateRun {
  Softmax gate;
  std::vector<EmComponent> comps;
  Eigen::MatrixXd resp;
  double objective = -kInf;
  double predictive_ll = -kInf;
  std::vector<double> trace;
  int iterations = 0, dropped = 0, decreases = 0, refused = 0, newton = 0;
  bool converged = false, ok = false;
  const char* why = "not run";
};

double theta_penalty(const EmConfig& cfg, const std::vector<EmComponent>& comps) {
  double p = 0;
  for (const EmComponent& c : comps) p += 0.5 * theta_ridge(cfg, c) / (c.sigma_pct * c.sigma_pct);
  return p;
}

// One M-step (gate, then experts) and the E-step after it; the objective L.
double gem_step(const EmData& d, const EmConfig& cfg, int newton_steps, bool check, GateRun& f) {
  f.newton += newton_gate(d.x, f.resp, cfg.gate_prior, newton_steps, f.gate);
  for (std::size_t j = 0; j < f.comps.size(); ++j) {
    if (!m_expert(d, cfg, f.resp.col(static_cast<Eigen::Index>(j)), check, f.comps[j])) ++f.refused;
  }
  return gate_conditional_ll(d, f.gate.w, f.gate.b, f.comps, &f.resp) - prior_penalty(f.gate, cfg.gate_prior) -
         theta_penalty(cfg, f.comps);
}

// The pitch range each expert learned from (responsibility > 0.5; none: every example's), as
// detail::fit_slip sets it.
void set_pitch_ranges(const EmData& d, GateRun& f) {
  const auto [lo_all, hi_all] = std::minmax_element(d.pitch_deg.begin(), d.pitch_deg.end());
  for (std::size_t j = 0; j < f.comps.size(); ++j) {
    double lo = kInf, hi = -kInf;
    for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
      if (!(f.resp(i, static_cast<Eigen::Index>(j)) > 0.5)) continue;
      lo = std::min(lo, d.pitch_deg[static_cast<std::size_t>(i)]);
      hi = std::max(hi, d.pitch_deg[static_cast<std::size_t>(i)]);
    }
    f.comps[j].pitch_lo_deg = lo <= hi ? lo : *lo_all;
    f.comps[j].pitch_hi_deg = lo <= hi ? hi : *hi_all;
  }
}

// Σ_i log Σ_j g_j(x_i) N(z_i; f_j(y_i), σ_j²) with the curves clamped to their ranges, as flight
// predicts: the generative fit's predictive_log_likelihood, comparable with it.
double clamped_predictive_ll(const EmData& d, const GateRun& f) {
  const Eigen::MatrixXd lg = log_gate(d.x, f.gate);
  double total = 0;
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
    double p = 0;
    for (std::size_t j = 0; j < f.comps.size(); ++j) {
      p += std::exp(lg(i, static_cast<Eigen::Index>(j)) +
                    detail::log_slip(f.comps[j], d.pitch_deg[static_cast<std::size_t>(i)], d.slip_pct[static_cast<std::size_t>(i)]));
    }
    total += std::log(std::max(p, 1e-300));
  }
  return total;
}

// Drops every component whose responsibilities sum to less than cfg.min_examples_per_component:
// its column of the responsibilities (each example's rest renormalised), its gate row and its
// expert. The conditional likelihood lets a component the experts do not need lose its gate mass;
// re-seeding it with the worst-explained examples (the generative fit's rule) only resurrected it
// until the limit and refused the fit (docs/slip.md §7: mars-yard 301,302/401 at K = 5). Keeps at
// least one component. Returns how many were dropped.
int drop_empty(const EmConfig& cfg, GateRun& f) {
  int dropped = 0;
  for (Eigen::Index j = f.resp.cols() - 1; j >= 0 && f.resp.cols() > 1; --j) {
    if (detail::sum_of(f.resp.col(j)) >= cfg.min_examples_per_component) continue;
    const Eigen::Index k = f.resp.cols(), tail = k - 1 - j;
    f.resp.block(0, j, f.resp.rows(), tail) = f.resp.rightCols(tail).eval();
    f.resp.conservativeResize(Eigen::NoChange, k - 1);
    f.gate.w.block(j, 0, tail, f.gate.w.cols()) = f.gate.w.bottomRows(tail).eval();
    f.gate.w.conservativeResize(k - 1, Eigen::NoChange);
    f.gate.b.segment(j, tail) = f.gate.b.tail(tail).eval();
    f.gate.b.conservativeResize(k - 1);
    f.comps.erase(f.comps.begin() + j);
    ++dropped;
  }
  for (Eigen::Index i = 0; dropped > 0 && i < f.resp.rows(); ++i) {
    const double s = detail::sum_of(f.resp.row(i).transpose());
    if (s > 0) {
      f.resp.row(i) /= s;
    } else {
      f.resp.row(i).setConstant(1.0 / static_cast<double>(f.resp.cols()));
    }
  }
  return dropped;
}

// Generalised EM from a start's responsibilities, until L changes by less than cfg.tolerance of
// itself (at most cfg.max_iterations). A component that empties is dropped (drop_empty); a
// decrease of L outside a drop is counted.
GateRun run_gate(const EmData& d, const EmConfig& cfg, const Eigen::MatrixXd& init) {
  GateRun f;
  const Eigen::Index k = init.cols();
  f.gate.w = Eigen::MatrixXd::Zero(k, d.x.cols());
  f.gate.b = Eigen::VectorXd::Zero(k);
  f.comps.resize(static_cast<std::size_t>(k));
  f.resp = init;
  double prev = gem_step(d, cfg, kFirstNewtonSteps, false, f);
  f.trace.push_back(prev);
  for (int it = 0; it < cfg.max_iterations; ++it) {
    const int r = drop_empty(cfg, f);
    f.dropped += r;
    const double obj = gem_step(d, cfg, cfg.gate_newton_steps, r == 0, f);
    f.iterations = it + 1;
    f.why = "the conditional log-likelihood is not finite";
    if (!std::isfinite(obj)) return f;
    f.trace.push_back(obj);
    if (r == 0 && obj < prev - 1e-9 * (1.0 + std::fabs(prev))) ++f.decreases;
    const bool done = r == 0 && std::fabs(obj - prev) <= cfg.tolerance * std::fabs(obj);
    prev = obj;
    if (done) {
      f.converged = true;
      break;
    }
  }
  f.objective = prev;
  set_pitch_ranges(d, f);
  f.predictive_ll = clamped_predictive_ll(d, f);
  f.ok = std::isfinite(f.objective) && std::isfinite(f.predictive_ll);
  return f;
}

// The identity that lets flight answer the gate unchanged: softmax_j(w_j·x + b_j) is the posterior
// of Gaussians N(x; w_j, I) with log π_j = b_j + |w_j|²/2 (− logsumexp, so that Σ π = 1).
bool gate_to_components(const Softmax& g, std::vector<EmComponent>& comps, std::string& err) {
  const Eigen::Index k = g.w.rows(), d = g.w.cols();
  std::vector<double> lw(static_cast<std::size_t>(k));
  double top = -kInf;
  for (Eigen::Index j = 0; j < k; ++j) {
    lw[static_cast<std::size_t>(j)] = g.b[j] + 0.5 * g.w.row(j).squaredNorm();
    top = std::max(top, lw[static_cast<std::size_t>(j)]);
  }
  double s = 0;
  for (double v : lw) s += std::exp(v - top);
  const double lse = top + std::log(s);
  for (Eigen::Index j = 0; j < k; ++j) {
    const double log_pi = lw[static_cast<std::size_t>(j)] - lse;
    if (!(log_pi > kMinLogWeight)) {
      err = "the gate saturated (|w_" + std::to_string(j) + "| = " + std::to_string(g.w.row(j).norm()) +
            "): its Gaussian form underflows; a stronger gate prior";
      return false;
    }
    EmComponent& c = comps[static_cast<std::size_t>(j)];
    c.weight = std::exp(log_pi);
    c.mean = g.w.row(j).transpose();
    c.cov = Eigen::MatrixXd::Identity(d, d);
  }
  return true;
}

}  // namespace

double gate_conditional_ll(const EmData& d, const Eigen::MatrixXd& w, const Eigen::VectorXd& b,
                           const std::vector<EmComponent>& experts, Eigen::MatrixXd* resp) {
  const Softmax g{w, b};
  const Eigen::MatrixXd lg = log_gate(d.x, g);
  const Eigen::Index n = d.x.rows(), k = lg.cols();
  if (resp != nullptr) resp->resize(n, k);
  std::vector<double> lj(static_cast<std::size_t>(k));
  double total = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    double top = -kInf;
    for (Eigen::Index j = 0; j < k; ++j) {
      EmComponent open = experts[static_cast<std::size_t>(j)];
      open.pitch_lo_deg = -kOpen;
      open.pitch_hi_deg = kOpen;
      lj[static_cast<std::size_t>(j)] =
          lg(i, j) + detail::log_slip(open, d.pitch_deg[static_cast<std::size_t>(i)], d.slip_pct[static_cast<std::size_t>(i)]);
      top = std::max(top, lj[static_cast<std::size_t>(j)]);
    }
    double s = 0;
    for (double v : lj) s += std::exp(v - top);
    total += top + std::log(s);
    if (resp != nullptr) {
      for (Eigen::Index j = 0; j < k; ++j) (*resp)(i, j) = std::exp(lj[static_cast<std::size_t>(j)] - top) / s;
    }
  }
  return total;
}

bool fit_gated(const EmData& d, const EmConfig& cfg, EmResult& out) {
  out = EmResult{};
  if (!(cfg.gate_prior >= 0.0) || !std::isfinite(cfg.gate_prior) || cfg.gate_newton_steps < 1) {
    out.error = "the gate prior must be finite and >= 0, the Newton steps >= 1";
    return false;
  }
  // The generative fit's k-means starts, drawn in the same order from the same seed.
  sim::Rng rng(cfg.seed * 0x9E3779B97F4A7C15ull + 7);
  std::vector<Eigen::MatrixXd> starts;
  for (int r = 0; r < std::max(1, cfg.restarts); ++r) {
    Eigen::MatrixXd init;
    if (!detail::start_responsibilities(d, cfg, d.x, r, rng, init, out.error)) return false;
    starts.push_back(init);
  }
  if (cfg.gate_generative_start) {
    EmConfig g = cfg;
    g.gate = EmConfig::Gate::Generative;
    EmResult gen;
    if (fit_em(d, g, gen)) starts.push_back(gen.resp);  // a failed generative fit only loses this start
  }
  GateRun best;
  std::string why;
  for (std::size_t r = 0; r < starts.size(); ++r) {
    GateRun f = run_gate(d, cfg, starts[r]);
    ++out.restarts_run;
    out.restart_log_likelihoods.push_back(f.ok ? f.objective : -kInf);
    out.restart_predictive_log_likelihoods.push_back(f.ok ? f.predictive_ll : -kInf);
    if (!f.ok && why.find(f.why) == std::string::npos) why += std::string(why.empty() ? "" : "; ") + f.why;
    if (f.ok && (!best.ok || f.objective > best.objective)) {
      best = std::move(f);
      out.winner = static_cast<int>(r);
    }
  }
  if (!best.ok) {
    out.error = "no restart converged to a usable model: " + why;
    return false;
  }
  if (!gate_to_components(best.gate, best.comps, out.error)) return false;
  out.components = best.comps;
  out.resp = best.resp;
  out.log_likelihood = best.objective;
  out.vision_log_likelihood = std::numeric_limits<double>::quiet_NaN();  // no vision density
  out.predictive_log_likelihood = best.predictive_ll;
  out.iterations = best.iterations;
  out.converged = best.converged;
  out.components_dropped = best.dropped;
  out.gate_w = best.gate.w;
  out.gate_b = best.gate.b;
  out.objective_trace = best.trace;
  out.objective_decreases = best.decreases;
  out.expert_updates_refused = best.refused;
  out.gate_newton_steps = best.newton;
  return true;
}

}  // namespace slipnav::auto_learn
