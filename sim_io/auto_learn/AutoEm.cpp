#include "sim_io/auto_learn/AutoEm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim_io/auto_learn/EmParts.hpp"
#include "sim_io/sim/Prng.hpp"

namespace slipnav::auto_learn {

using detail::fit_slip;
using detail::kLog2Pi;
using detail::kmeans_init;
using detail::log_slip;
using detail::slip_at;

namespace {

constexpr int kB = auto_terrain::kSlipBasis;

struct Gaussian {
  Eigen::MatrixXd chol;  // lower factor of Σ
  double log_det = 0;
  bool ok = false;
};

// Cholesky factor of cov + floor·I; when that fails the floor grows tenfold (bounded tries).
Gaussian factor(const Eigen::MatrixXd& cov, double floor) {
  Gaussian g;
  for (int tries = 0; tries < 8; ++tries) {
    Eigen::MatrixXd c = cov;
    c.diagonal().array() += floor;
    Eigen::LLT<Eigen::MatrixXd> llt(c);
    if (llt.info() == Eigen::Success && llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0) {
      g.chol = llt.matrixL();
      g.log_det = 2.0 * g.chol.diagonal().array().log().sum();
      g.ok = std::isfinite(g.log_det);
      if (g.ok) return g;
    }
    floor = floor > 0 ? floor * 10.0 : 1e-9;
  }
  return g;
}

double log_normal(const Gaussian& g, const Eigen::VectorXd& mean, const Eigen::VectorXd& x) {
  const Eigen::VectorXd u = g.chol.triangularView<Eigen::Lower>().solve(x - mean);
  return -0.5 * (static_cast<double>(x.size()) * kLog2Pi + u.squaredNorm() + g.log_det);
}

// Weighted mean and covariance, the covariance shrunk toward the training set's own (a conjugate
// prior worth `prior` examples): a component of a few examples in d dimensions otherwise gets a
// near-singular Σ whose density vanishes a little off its examples, so vision never picks it.
void fit_vision(const EmData& d, const Eigen::VectorXd& r, const Eigen::MatrixXd& pooled, double prior,
                EmComponent& c) {
  const double w = r.sum();
  c.mean = (d.x.transpose() * r) / w;
  const Eigen::MatrixXd centred = d.x.rowwise() - c.mean.transpose();
  c.cov = (centred.transpose() * r.asDiagonal() * centred + prior * pooled) / (w + prior);
}

Eigen::MatrixXd pooled_covariance(const Eigen::MatrixXd& x) {
  const Eigen::MatrixXd centred = x.rowwise() - x.colwise().mean();
  return centred.transpose() * centred / static_cast<double>(std::max<Eigen::Index>(1, x.rows()));
}

struct Fit {
  std::vector<EmComponent> comps;
  std::vector<Gaussian> gauss;
  Eigen::MatrixXd resp;
  double ll = -std::numeric_limits<double>::infinity();
  double vision_ll = 0;
  double predictive_ll = -std::numeric_limits<double>::infinity();
  double cv_ll = -std::numeric_limits<double>::infinity();  // Select::CrossValidated's score
  int iterations = 0;
  bool converged = false;
  int reseeded = 0;
  bool ok = false;
  const char* why = "not run";
};

// E-step: responsibilities, the objective's and the vision-only log-likelihoods; per example the
// best component's log density goes into worst (for re-seeding).
void e_step(const EmData& d, double slip_weight, Fit& f, Eigen::VectorXd& best_logp) {
  const Eigen::Index n = d.x.rows();
  const int k = static_cast<int>(f.comps.size());
  f.resp.resize(n, k);
  best_logp.resize(n);
  double ll = 0, vll = 0;
  std::vector<double> lv(static_cast<std::size_t>(k)), lj(static_cast<std::size_t>(k));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd xi = d.x.row(i).transpose();
    double top = -std::numeric_limits<double>::infinity(), vtop = top;
    for (int j = 0; j < k; ++j) {
      const EmComponent& c = f.comps[static_cast<std::size_t>(j)];
      lv[static_cast<std::size_t>(j)] = std::log(c.weight) + log_normal(f.gauss[static_cast<std::size_t>(j)], c.mean, xi);
      lj[static_cast<std::size_t>(j)] =
          lv[static_cast<std::size_t>(j)] +
          (slip_weight > 0 ? slip_weight * log_slip(c, d.pitch_deg[static_cast<std::size_t>(i)],
                                                    d.slip_pct[static_cast<std::size_t>(i)])
                           : 0.0);
      top = std::max(top, lj[static_cast<std::size_t>(j)]);
      vtop = std::max(vtop, lv[static_cast<std::size_t>(j)]);
    }
    double s = 0, vs = 0;
    for (int j = 0; j < k; ++j) {
      s += std::exp(lj[static_cast<std::size_t>(j)] - top);
      vs += std::exp(lv[static_cast<std::size_t>(j)] - vtop);
    }
    for (int j = 0; j < k; ++j) f.resp(i, j) = std::exp(lj[static_cast<std::size_t>(j)] - top) / s;
    ll += top + std::log(s);
    vll += vtop + std::log(vs);
    best_logp[i] = top;
  }
  f.ll = ll;
  f.vision_ll = vll;
}

// Σ_i log Σ_j P(j | x_i) N(z_i; f_j(y_i), σ_j²): how well the model predicts the measured slip
// when it knows only what the rover sees, as it must in flight.
double predictive_ll(const EmData& d, const Fit& f) {
  const Eigen::Index n = d.x.rows();
  const std::size_t k = f.comps.size();
  std::vector<double> lv(k);
  double total = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd xi = d.x.row(i).transpose();
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < k; ++j) {
      lv[j] = std::log(f.comps[j].weight) + log_normal(f.gauss[j], f.comps[j].mean, xi);
      top = std::max(top, lv[j]);
    }
    double norm = 0;
    for (std::size_t j = 0; j < k; ++j) norm += std::exp(lv[j] - top);
    double p = 0;
    for (std::size_t j = 0; j < k; ++j) {
      p += std::exp(lv[j] - top) / norm *
           std::exp(log_slip(f.comps[j], d.pitch_deg[static_cast<std::size_t>(i)], d.slip_pct[static_cast<std::size_t>(i)]));
    }
    total += std::log(std::max(p, 1e-300));
  }
  return total;
}

// M-step from responsibilities; false when a Gaussian cannot be factored even with the floor.
bool m_step(const EmData& d, const EmConfig& cfg, bool fit_slip_now, Fit& f) {
  const Eigen::Index n = d.x.rows();
  const Eigen::MatrixXd pooled = pooled_covariance(d.x);
  for (std::size_t j = 0; j < f.comps.size(); ++j) {
    EmComponent& c = f.comps[j];
    const Eigen::VectorXd r = f.resp.col(static_cast<Eigen::Index>(j));
    c.weight = std::max(detail::sum_of(r) / static_cast<double>(n), 1e-12);
    fit_vision(d, r, pooled, cfg.cov_prior_examples, c);
    if (fit_slip_now) fit_slip(d, r, cfg, c);
    f.gauss[j] = factor(c.cov, cfg.cov_floor);
    if (!f.gauss[j].ok) return false;
    c.cov = f.gauss[j].chol * f.gauss[j].chol.transpose();  // the regularised covariance is the model's
  }
  return true;
}

// The EM of one restart from its initial hard responsibilities (the data's own k-means or class
// start): iterations, then the final M- and E-step, the predictive log-likelihood.
Fit run_from(const EmData& d, const EmConfig& cfg, const Eigen::MatrixXd& init) {
  const bool slip = cfg.supervision == Supervision::Slip;
  Fit f;
  f.comps.resize(static_cast<std::size_t>(cfg.components));
  f.gauss.resize(f.comps.size());
  f.resp = init;
  Eigen::VectorXd best_logp = Eigen::VectorXd::Zero(d.x.rows());
  const auto step = [&](double slip_weight) {
    if (!m_step(d, cfg, true, f)) return false;
    e_step(d, slip_weight, f, best_logp);
    return true;
  };
  if (!detail::iterate(cfg, "a covariance stayed singular", best_logp, f, step)) return f;
  // Vision-only clustering: the slip curves come from the final vision responsibilities.
  f.why = "a covariance stayed singular";
  if (!m_step(d, cfg, true, f)) return f;
  e_step(d, slip ? 1.0 : 0.0, f, best_logp);
  f.why = "the log-likelihood is not finite";
  f.predictive_ll = predictive_ll(d, f);
  f.ok = std::isfinite(f.ll) && std::isfinite(f.predictive_ll);
  return f;
}

// The examples of rows [lo, hi) (inside) or all the others (outside).
EmData rows_of(const EmData& d, Eigen::Index lo, Eigen::Index hi, bool inside) {
  EmData out;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
    if ((i >= lo && i < hi) == inside) keep.push_back(i);
  }
  out.x.resize(static_cast<Eigen::Index>(keep.size()), d.x.cols());
  for (std::size_t r = 0; r < keep.size(); ++r) {
    const auto i = static_cast<std::size_t>(keep[r]);
    out.x.row(static_cast<Eigen::Index>(r)) = d.x.row(keep[r]);
    out.pitch_deg.push_back(d.pitch_deg[i]);
    out.slip_pct.push_back(d.slip_pct[i]);
    out.label.push_back(i < d.label.size() ? d.label[i] : -1);
  }
  return out;
}

Eigen::MatrixXd init_rows(const Eigen::MatrixXd& init, Eigen::Index lo, Eigen::Index hi) {
  Eigen::MatrixXd out(init.rows() - (hi - lo), init.cols());
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < init.rows(); ++i) {
    if (i < lo || i >= hi) out.row(r++) = init.row(i);
  }
  return out;
}

// Σ over cv_folds contiguous blocks of the examples (stretches of traverse: neighbouring cells
// slip alike, so an interleaved split would score a block with its neighbours' help) of the block's
// predictive log-likelihood under the restart's start refitted on the other blocks. −inf when a
// refit fails: the start is not trusted.
double cross_validated_ll(const EmData& d, const EmConfig& cfg, const Eigen::MatrixXd& init) {
  const Eigen::Index n = d.x.rows();
  const int folds = std::clamp(cfg.cv_folds, 2, static_cast<int>(std::max<Eigen::Index>(2, n)));
  double total = 0;
  for (int k = 0; k < folds; ++k) {
    const Eigen::Index lo = n * k / folds, hi = n * (k + 1) / folds;
    if (hi <= lo) continue;
    const Fit f = run_from(rows_of(d, lo, hi, false), cfg, init_rows(init, lo, hi));
    if (!f.ok) return -std::numeric_limits<double>::infinity();
    total += predictive_ll(rows_of(d, lo, hi, true), f);
  }
  return total;
}

Fit run_restart(const EmData& d, const EmConfig& all, int restart, sim::Rng& rng) {
  const EmConfig cfg = detail::restart_config(all, restart);
  Eigen::MatrixXd init;
  std::string err;
  if (!detail::start_responsibilities(d, cfg, d.x, restart, rng, init, err)) {
    Fit f;
    f.why = "the class start names a missing component";
    return f;
  }
  Fit f = run_from(d, cfg, init);
  if (f.ok && cfg.supervision == Supervision::Slip && cfg.select == EmConfig::Select::CrossValidated) {
    // The optimum is what is chosen, so each fold refits from where the restart ended (its final
    // responsibilities, full slip weight), not from its start: a start may reach another optimum
    // on fewer examples.
    EmConfig warm = cfg;
    warm.anneal_iterations = 1;
    f.cv_ll = cross_validated_ll(d, warm, f.resp);
  }
  return f;
}

bool fit_labels(const EmData& d, const EmConfig& cfg, EmResult& out) {
  std::vector<int> classes;
  Fit f;
  if (!detail::label_responsibilities(d, f.resp, classes, out.error)) return false;
  f.comps.resize(classes.size());
  f.gauss.resize(classes.size());
  if (!m_step(d, cfg, true, f)) {
    out.error = "a labelled class has a singular covariance";
    return false;
  }
  Eigen::VectorXd best;
  const Eigen::MatrixXd hard = f.resp;
  e_step(d, 1.0, f, best);
  f.predictive_ll = predictive_ll(d, f);
  return detail::finish_labels(f, hard, 1, classes, out);
}

}  // namespace

const char* supervision_name(Supervision s) {
  switch (s) {
    case Supervision::None: return "none";
    case Supervision::Slip: return "slip";
    case Supervision::Labels: return "labels";
  }
  return "?";
}

bool parse_supervision(const std::string& name, Supervision& out) {
  if (name == "none") out = Supervision::None;
  else if (name == "slip") out = Supervision::Slip;
  else if (name == "labels") out = Supervision::Labels;
  else return false;
  return true;
}

bool fit_em(const EmData& d, const EmConfig& cfg, EmResult& out) {
  out = EmResult{};
  EmConfig c = cfg;
  if (cfg.supervision == Supervision::Labels) c.components = 1;  // validated per class below
  if (!detail::validate(d, c, auto_terrain::kMaxAutoDims, true, out.error)) return false;
  if (cfg.supervision == Supervision::Labels) return fit_labels(d, cfg, out);
  if (cfg.gate == EmConfig::Gate::Discriminative) {
    if (cfg.supervision != Supervision::Slip || cfg.select != EmConfig::Select::Predictive) {
      out.error = "the discriminative gate is fitted with slip supervision and chooses its restart by its own objective";
      return false;
    }
    return fit_gated(d, cfg, out);
  }
  if (!cfg.start_classes.empty()) {  // the diagnostic class start: refused up front, not as a failed restart
    sim::Rng probe(0);
    Eigen::MatrixXd init;
    if (!detail::start_responsibilities(d, cfg, d.x, 0, probe, init, out.error)) return false;
  }
  sim::Rng rng(cfg.seed * 0x9E3779B97F4A7C15ull + 7);
  return detail::best_restart<Fit>(cfg, [&](int r) { return run_restart(d, cfg, r, rng); }, out);
}

void predict(const EmResult& fit, const Eigen::VectorXd& x, double pitch_deg, double& slip_pct, double& sigma_pct,
             std::vector<double>* posterior) {
  const std::size_t k = fit.components.size();
  std::vector<double> lp(k);
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < k; ++j) {
    const EmComponent& c = fit.components[j];
    if (c.loadings.size() > 0) {
      lp[j] = std::log(c.weight) + detail::factor_log_density(c, x);
    } else {
      const Gaussian g = factor(c.cov, 0.0);
      lp[j] = std::log(c.weight) + (g.ok ? log_normal(g, c.mean, x) : -1e300);
    }
    top = std::max(top, lp[j]);
  }
  double s = 0;
  for (double& v : lp) s += (v = std::exp(v - top));
  double mean = 0, second = 0;
  for (std::size_t j = 0; j < k; ++j) {
    lp[j] /= s;
    const double f = slip_at(fit.components[j], pitch_deg);
    mean += lp[j] * f;
    second += lp[j] * (fit.components[j].sigma_pct * fit.components[j].sigma_pct + f * f);
  }
  slip_pct = mean;
  sigma_pct = std::sqrt(std::max(0.0, second - mean * mean));
  if (posterior != nullptr) *posterior = lp;
}

std::vector<int> hungarian_max(const std::vector<std::vector<double>>& weight) {
  const int rows = static_cast<int>(weight.size());
  const int cols = rows > 0 ? static_cast<int>(weight[0].size()) : 0;
  const int n = std::max(rows, cols);
  double top = 0;
  for (const auto& r : weight) {
    for (double v : r) top = std::max(top, v);
  }
  // Square cost matrix (1-based, e-maxx formulation): cost = top - weight, padding costs top.
  std::vector<std::vector<double>> a(static_cast<std::size_t>(n + 1), std::vector<double>(static_cast<std::size_t>(n + 1), 0.0));
  for (int i = 1; i <= n; ++i) {
    for (int j = 1; j <= n; ++j) {
      a[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
          (i <= rows && j <= cols) ? top - weight[static_cast<std::size_t>(i - 1)][static_cast<std::size_t>(j - 1)] : top;
    }
  }
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(n + 1)), v(static_cast<std::size_t>(n + 1));
  std::vector<int> p(static_cast<std::size_t>(n + 1)), way(static_cast<std::size_t>(n + 1));
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<std::size_t>(n + 1), inf);
    std::vector<char> used(static_cast<std::size_t>(n + 1), 0);
    for (int guard = 0; guard <= n + 1; ++guard) {  // each pass marks one more column: ≤ n + 1
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = p[static_cast<std::size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[static_cast<std::size_t>(j)]) continue;
        const double cur = a[static_cast<std::size_t>(i0)][static_cast<std::size_t>(j)] - u[static_cast<std::size_t>(i0)] - v[static_cast<std::size_t>(j)];
        if (cur < minv[static_cast<std::size_t>(j)]) {
          minv[static_cast<std::size_t>(j)] = cur;
          way[static_cast<std::size_t>(j)] = j0;
        }
        if (minv[static_cast<std::size_t>(j)] < delta) {
          delta = minv[static_cast<std::size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[static_cast<std::size_t>(j)]) {
          u[static_cast<std::size_t>(p[static_cast<std::size_t>(j)])] += delta;
          v[static_cast<std::size_t>(j)] -= delta;
        } else {
          minv[static_cast<std::size_t>(j)] -= delta;
        }
      }
      j0 = j1;
      if (p[static_cast<std::size_t>(j0)] == 0) break;
    }
    for (int guard = 0; guard <= n + 1 && j0 != 0; ++guard) {
      const int j1 = way[static_cast<std::size_t>(j0)];
      p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
      j0 = j1;
    }
  }
  std::vector<int> col_of_row(static_cast<std::size_t>(rows), -1);
  for (int j = 1; j <= n; ++j) {
    const int i = p[static_cast<std::size_t>(j)];
    if (i >= 1 && i <= rows && j <= cols) col_of_row[static_cast<std::size_t>(i - 1)] = j - 1;
  }
  return col_of_row;
}

double matched_accuracy(const std::vector<int>& assigned, int components, const std::vector<int>& truth, int classes,
                        std::vector<int>* match) {
  if (assigned.size() != truth.size() || assigned.empty() || components < 1 || classes < 1) return 0.0;
  std::vector<std::vector<double>> w(static_cast<std::size_t>(components), std::vector<double>(static_cast<std::size_t>(classes), 0.0));
  std::size_t counted = 0;
  for (std::size_t i = 0; i < assigned.size(); ++i) {
    if (assigned[i] < 0 || assigned[i] >= components || truth[i] < 0 || truth[i] >= classes) continue;
    w[static_cast<std::size_t>(assigned[i])][static_cast<std::size_t>(truth[i])] += 1.0;
    ++counted;
  }
  const std::vector<int> m = hungarian_max(w);
  double right = 0;
  for (int j = 0; j < components; ++j) {
    if (m[static_cast<std::size_t>(j)] >= 0) right += w[static_cast<std::size_t>(j)][static_cast<std::size_t>(m[static_cast<std::size_t>(j)])];
  }
  if (match != nullptr) *match = m;
  return counted > 0 ? right / static_cast<double>(counted) : 0.0;
}

bool to_flight_components(const EmResult& fit, auto_terrain::AutoTerrainModel& model, std::string* err) {
  const int k = static_cast<int>(fit.components.size());
  if (k < 1 || k > auto_terrain::kMaxAutoComponents) {
    if (err) *err = "component count out of range";
    return false;
  }
  model.components = k;
  for (int j = 0; j < k; ++j) {
    const EmComponent& c = fit.components[static_cast<std::size_t>(j)];
    if (c.mean.size() != model.dims) {
      if (err) *err = "component dimension differs from the model's";
      return false;
    }
    const Gaussian g = factor(c.cov, 0.0);
    if (!g.ok) {
      if (err) *err = "singular covariance in component " + std::to_string(j);
      return false;
    }
    auto_terrain::AutoComponent& o = model.c[j];
    o = auto_terrain::AutoComponent{};
    o.log_weight = std::log(c.weight);
    for (int r = 0; r < model.dims; ++r) {
      o.mean[r] = c.mean[r];
      for (int q = 0; q < model.dims; ++q) o.chol[r * model.dims + q] = q <= r ? g.chol(r, q) : 0.0;
    }
    for (int b = 0; b < kB; ++b) o.theta[b] = c.theta[b];
    o.sigma_pct = c.sigma_pct;
    o.pitch_lo_deg = c.pitch_lo_deg;
    o.pitch_hi_deg = c.pitch_hi_deg;
  }
  return true;
}

namespace {

// min θᵀAθ − 2 bᵀθ subject to θ_k ≥ 0 for k ≥ 1 (θ_0, the offset, free). The optimum solves the
// unconstrained problem on its own free set, and every feasible such solution is an upper bound:
// the best feasible one over the 2^(kB−1) free sets is the constrained optimum.
Eigen::Matrix<double, kB, 1> monotone_solve(const Eigen::Matrix<double, kB, kB>& a, const Eigen::Matrix<double, kB, 1>& b) {
  Eigen::Matrix<double, kB, 1> best = Eigen::Matrix<double, kB, 1>::Zero();
  double best_obj = std::numeric_limits<double>::infinity();
  for (int mask = 0; mask < (1 << (kB - 1)); ++mask) {
    int idx[kB] = {0};
    int m = 1;
    for (int k = 1; k < kB; ++k) {
      if (mask & (1 << (k - 1))) idx[m++] = k;
    }
    Eigen::MatrixXd as(m, m);
    Eigen::VectorXd bs(m);
    for (int i = 0; i < m; ++i) {
      bs[i] = b[idx[i]];
      for (int j = 0; j < m; ++j) as(i, j) = a(idx[i], idx[j]);
    }
    const Eigen::VectorXd t = as.ldlt().solve(bs);
    bool feasible = t.allFinite();
    for (int i = 1; i < m && feasible; ++i) feasible = t[i] >= 0.0;
    if (!feasible) continue;
    const double obj = -bs.dot(t);  // θᵀAθ − 2bᵀθ at the free-set optimum
    if (obj < best_obj) {
      best_obj = obj;
      best.setZero();
      for (int i = 0; i < m; ++i) best[idx[i]] = t[i];
    }
  }
  return best;
}

}  // namespace


namespace detail {

double slip_at(const EmComponent& c, double y) {
  double b[kB];
  auto_terrain::slip_basis(std::clamp(y, c.pitch_lo_deg, c.pitch_hi_deg), b);
  double f = 0;
  for (int k = 0; k < kB; ++k) f += c.theta[k] * b[k];
  return f;
}

double log_slip(const EmComponent& c, double y, double z) {
  const double e = (z - slip_at(c, y)) / c.sigma_pct;
  return -0.5 * (kLog2Pi + e * e) - std::log(c.sigma_pct);
}

// Weighted ridge least squares of the slip curve, residual variance and the learned pitch range.
void fit_slip(const EmData& d, const Eigen::VectorXd& r, const EmConfig& cfg, EmComponent& c) {
  const Eigen::Index n = d.x.rows();
  Eigen::Matrix<double, kB, kB> a = Eigen::Matrix<double, kB, kB>::Zero();
  Eigen::Matrix<double, kB, 1> rhs = Eigen::Matrix<double, kB, 1>::Zero();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, wsum = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(r[i] > 1e-12)) continue;
    double b[kB];
    auto_terrain::slip_basis(d.pitch_deg[static_cast<std::size_t>(i)], b);
    const Eigen::Map<const Eigen::Matrix<double, kB, 1>> bv(b);
    a.noalias() += r[i] * bv * bv.transpose();
    rhs.noalias() += r[i] * d.slip_pct[static_cast<std::size_t>(i)] * bv;
    wsum += r[i];
    if (r[i] > 0.5) {
      lo = std::min(lo, d.pitch_deg[static_cast<std::size_t>(i)]);
      hi = std::max(hi, d.pitch_deg[static_cast<std::size_t>(i)]);
    }
  }
  for (int k = 1; k < kB; ++k) a(k, k) += cfg.ridge;
  a(0, 0) += 1e-9;
  const Eigen::Matrix<double, kB, 1> theta = cfg.monotone ? monotone_solve(a, rhs) : Eigen::Matrix<double, kB, 1>(a.ldlt().solve(rhs));
  for (int k = 0; k < kB; ++k) c.theta[k] = std::isfinite(theta[k]) ? theta[k] : 0.0;
  if (!(lo <= hi)) {  // no example belongs to it for sure: the range of every example
    lo = *std::min_element(d.pitch_deg.begin(), d.pitch_deg.end());
    hi = *std::max_element(d.pitch_deg.begin(), d.pitch_deg.end());
  }
  c.pitch_lo_deg = lo;
  c.pitch_hi_deg = hi;
  double sse = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(r[i] > 1e-12)) continue;
    const double e = d.slip_pct[static_cast<std::size_t>(i)] - slip_at(c, d.pitch_deg[static_cast<std::size_t>(i)]);
    sse += r[i] * e * e;
  }
  c.sigma_pct = std::max(cfg.min_sigma_pct, wsum > 0 ? std::sqrt(sse / wsum) : cfg.min_sigma_pct);
}

// k-means++ seeds (on x, or on x with the standardised slip appended) and Lloyd iterations: a hard
// initial assignment.
Eigen::MatrixXd kmeans_init(const Eigen::MatrixXd& pts, int k, sim::Rng& rng) {
  const Eigen::Index n = pts.rows();
  std::vector<Eigen::Index> centres;
  centres.push_back(static_cast<Eigen::Index>(rng.uniform() * static_cast<double>(n)) % n);
  Eigen::VectorXd dist(n);
  for (int c = 1; c < k; ++c) {
    double total = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (Eigen::Index ci : centres) best = std::min(best, (pts.row(i) - pts.row(ci)).squaredNorm());
      dist[i] = best;
      total += best;
    }
    double u = rng.uniform() * total;
    Eigen::Index pick = n - 1;
    for (Eigen::Index i = 0; i < n; ++i) {
      u -= dist[i];
      if (u <= 0) {
        pick = i;
        break;
      }
    }
    centres.push_back(pick);
  }
  Eigen::MatrixXd mu(k, pts.cols());
  for (int c = 0; c < k; ++c) mu.row(c) = pts.row(centres[static_cast<std::size_t>(c)]);
  std::vector<int> assign(static_cast<std::size_t>(n), 0);
  for (int it = 0; it < 30; ++it) {
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index best = 0;
      (mu.rowwise() - pts.row(i)).rowwise().squaredNorm().minCoeff(&best);
      assign[static_cast<std::size_t>(i)] = static_cast<int>(best);
    }
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(k, pts.cols());
    Eigen::VectorXd cnt = Eigen::VectorXd::Zero(k);
    for (Eigen::Index i = 0; i < n; ++i) {
      sum.row(assign[static_cast<std::size_t>(i)]) += pts.row(i);
      cnt[assign[static_cast<std::size_t>(i)]] += 1;
    }
    for (int c = 0; c < k; ++c) {
      if (cnt[c] > 0) mu.row(c) = sum.row(c) / cnt[c];
    }
  }
  Eigen::MatrixXd resp = Eigen::MatrixXd::Zero(n, k);
  for (Eigen::Index i = 0; i < n; ++i) resp(i, assign[static_cast<std::size_t>(i)]) = 1.0;
  return resp;
}

// Components whose weight fell below the minimum get the worst-explained examples (hard).
int reseed_empty(const EmConfig& cfg, const Eigen::VectorXd& best_logp, Eigen::MatrixXd& resp) {
  const Eigen::Index n = resp.rows();
  int count = 0;
  for (Eigen::Index j = 0; j < resp.cols(); ++j) {
    if (resp.col(j).sum() >= cfg.min_examples_per_component) continue;
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
    std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return best_logp[a] < best_logp[b]; });
    const int take = std::min<int>(static_cast<int>(n), 2 * cfg.min_examples_per_component);
    for (int t = 0; t < take; ++t) {
      const Eigen::Index i = order[static_cast<std::size_t>(t)];
      resp.row(i).setZero();
      resp(i, j) = 1.0;
    }
    ++count;
  }
  return count;
}

bool validate(const EmData& d, const EmConfig& cfg, int max_dims, bool need_full_rank, std::string& err) {
  const Eigen::Index n = d.x.rows();
  if (cfg.components < 1 || cfg.components > auto_terrain::kMaxAutoComponents) {
    err = "components must be 1.." + std::to_string(auto_terrain::kMaxAutoComponents);
    return false;
  }
  if (d.x.cols() < 1 || d.x.cols() > max_dims) {
    err = "feature dimension must be 1.." + std::to_string(max_dims);
    return false;
  }
  if (static_cast<std::size_t>(n) != d.pitch_deg.size() || static_cast<std::size_t>(n) != d.slip_pct.size()) {
    err = "features, slopes and slips differ in count";
    return false;
  }
  if (!d.x.allFinite()) {
    err = "non-finite visual features";
    return false;
  }
  for (std::size_t i = 0; i < d.slip_pct.size(); ++i) {
    if (!std::isfinite(d.slip_pct[i]) || !std::isfinite(d.pitch_deg[i])) {
      err = "example " + std::to_string(i) + " has a non-finite slip or slope (drop it before learning)";
      return false;
    }
  }
  const Eigen::Index need = static_cast<Eigen::Index>(cfg.min_examples_per_component) * cfg.components;
  const Eigen::Index rank_need = need_full_rank ? d.x.cols() + 2 : 0;
  if (n < need || n < rank_need) {
    err = std::to_string(n) + " examples are too few for " + std::to_string(cfg.components) + " components (need " +
          std::to_string(std::max<Eigen::Index>(need, rank_need)) + ")";
    return false;
  }
  return true;
}

Start start_of(const EmConfig& cfg, int restart) {
  if (restart == 0 && !cfg.start_classes.empty() && cfg.supervision != Supervision::Labels) return Start::Classes;
  if (cfg.supervision != Supervision::Slip) return Start::Vision;
  if (cfg.residual_starts && restart % 4 == 2) return Start::VisionResidual;
  if (cfg.residual_starts && restart % 4 == 3) return Start::Residual;
  return restart % 2 == 1 ? Start::VisionSlip : Start::Vision;
}

EmConfig restart_config(const EmConfig& cfg, int restart) {
  EmConfig c = cfg;
  const Start s = start_of(cfg, restart);
  if (s == Start::VisionResidual || s == Start::Residual || s == Start::Classes) c.anneal_iterations = 1;
  return c;
}

bool start_responsibilities(const EmData& d, const EmConfig& cfg, const Eigen::MatrixXd& pts, int restart,
                            sim::Rng& rng, Eigen::MatrixXd& resp, std::string& err) {
  if (start_of(cfg, restart) != Start::Classes) {
    resp = kmeans_init(seed_points(d, cfg, pts, restart), cfg.components, rng);
    return true;
  }
  resp = Eigen::MatrixXd::Zero(d.x.rows(), cfg.components);
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
    const int cls = static_cast<std::size_t>(i) < d.label.size() ? d.label[static_cast<std::size_t>(i)] : -1;
    const int j = cls >= 0 && static_cast<std::size_t>(cls) < cfg.start_classes.size()
                      ? cfg.start_classes[static_cast<std::size_t>(cls)]
                      : -1;
    if (j < 0 || j >= cfg.components) {
      err = "example " + std::to_string(i) + " (class " + std::to_string(cls) + ") has no start component";
      return false;
    }
    resp(i, j) = 1.0;
  }
  return true;
}

Eigen::MatrixXd seed_points(const EmData& d, const EmConfig& cfg, const Eigen::MatrixXd& pts, int restart) {
  const Start start = start_of(cfg, restart);
  if (start == Start::Vision) return pts;
  const Eigen::Index n = d.x.rows();
  Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(d.slip_pct.data(), n);
  double scale = 1.0;
  if (start != Start::VisionSlip) {
    // What the slope does not explain: the residual of one curve fitted to every example.
    EmComponent all;
    fit_slip(d, Eigen::VectorXd::Ones(n), cfg, all);
    for (Eigen::Index i = 0; i < n; ++i) z[i] -= slip_at(all, d.pitch_deg[static_cast<std::size_t>(i)]);
    scale = cfg.residual_seed_weight > 0 ? cfg.residual_seed_weight : std::sqrt(static_cast<double>(pts.cols()));
  }
  const Eigen::VectorXd centred = (z.array() - detail::mean_of(z)).matrix();
  const double sd = std::sqrt(detail::mean_of(centred.cwiseAbs2())) + 1e-9;
  const Eigen::VectorXd col = scale * centred / sd;
  if (start == Start::Residual) return col;
  Eigen::MatrixXd out = pts;
  out.conservativeResize(n, pts.cols() + 1);
  out.col(pts.cols()) = col;
  return out;
}

bool label_responsibilities(const EmData& d, Eigen::MatrixXd& resp, std::vector<int>& classes, std::string& err) {
  classes.clear();
  for (int l : d.label) {
    if (l >= 0 && std::find(classes.begin(), classes.end(), l) == classes.end()) classes.push_back(l);
  }
  std::sort(classes.begin(), classes.end());
  if (classes.empty() || static_cast<int>(classes.size()) > auto_terrain::kMaxAutoComponents ||
      d.label.size() != d.slip_pct.size()) {
    err = "labels supervision needs 1.." + std::to_string(auto_terrain::kMaxAutoComponents) + " labelled classes";
    return false;
  }
  resp = Eigen::MatrixXd::Zero(d.x.rows(), static_cast<Eigen::Index>(classes.size()));
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
    const auto it = std::find(classes.begin(), classes.end(), d.label[static_cast<std::size_t>(i)]);
    if (it != classes.end()) resp(i, it - classes.begin()) = 1.0;
  }
  for (Eigen::Index j = 0; j < resp.cols(); ++j) {
    if (resp.col(j).sum() < 2) {
      err = "true class " + std::to_string(classes[static_cast<std::size_t>(j)]) + " has fewer than 2 examples";
      return false;
    }
  }
  return true;
}

}  // namespace detail

}  // namespace slipnav::auto_learn
