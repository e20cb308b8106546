// Chapter 4: a mixture of factor analysers over the full feature vector whose EM also uses the
// slip supervision (AutoEm.hpp fit_mfa; docs/slip.md §7).
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim_io/auto_learn/AutoEm.hpp"
#include "sim_io/auto_learn/EmParts.hpp"

namespace slipnav::auto_learn {

namespace {

using detail::kLog2Pi;

// The q x q quantities of one analyser: M = I + Wᵀ Ψ⁻¹ W (Cholesky), β = M⁻¹ Wᵀ Ψ⁻¹ (the
// posterior mean map of the latent factors), log det Σ.
struct FaCache {
  Eigen::MatrixXd m_chol, beta;
  double log_det = 0;
  bool ok = false;
};

FaCache prepare(const EmComponent& c) {
  FaCache fc;
  const Eigen::Index q = c.loadings.cols();
  const Eigen::MatrixXd wp = c.psi.cwiseInverse().asDiagonal() * c.loadings;  // Ψ⁻¹ W
  const Eigen::MatrixXd m = Eigen::MatrixXd::Identity(q, q) + c.loadings.transpose() * wp;
  Eigen::LLT<Eigen::MatrixXd> llt(m);
  if (llt.info() != Eigen::Success || !m.allFinite()) return fc;
  fc.m_chol = llt.matrixL();
  fc.beta = llt.solve(wp.transpose());
  fc.log_det = c.psi.array().log().sum() + 2.0 * fc.m_chol.diagonal().array().log().sum();
  fc.ok = std::isfinite(fc.log_det) && fc.beta.allFinite();
  return fc;
}

// log N(x_i; μ, W Wᵀ + Ψ) for every row (Woodbury: eᵀΨ⁻¹e − |L⁻¹ Wᵀ Ψ⁻¹ e|²).
Eigen::VectorXd log_densities(const Eigen::MatrixXd& x, const EmComponent& c, const FaCache& fc) {
  const Eigen::MatrixXd e = x.rowwise() - c.mean.transpose();
  const Eigen::MatrixXd p = e * c.psi.cwiseInverse().asDiagonal();
  const Eigen::VectorXd a = (e.array() * p.array()).rowwise().sum();
  const Eigen::MatrixXd v = fc.m_chol.triangularView<Eigen::Lower>().solve((p * c.loadings).transpose());
  const Eigen::VectorXd b = v.colwise().squaredNorm().transpose();
  return (-0.5 * ((a - b).array() + static_cast<double>(x.cols()) * kLog2Pi + fc.log_det)).matrix();
}

struct MFit {
  std::vector<EmComponent> comps;
  Eigen::MatrixXd resp;
  double ll = -std::numeric_limits<double>::infinity(), vision_ll = 0;
  double predictive_ll = -std::numeric_limits<double>::infinity();
  double cv_ll = -std::numeric_limits<double>::infinity();  // unused: fit_mfa refuses Select::CrossValidated
  int iterations = 0, reseeded = 0;
  bool converged = false, ok = false;
  const char* why = "not run";
};

double log_sum_exp(const Eigen::VectorXd& v) {
  const double top = v.maxCoeff();
  return top + std::log((v.array() - top).exp().sum());
}

// Responsibilities, the objective's, vision's and the predictive log-likelihoods; false when an
// analyser's covariance cannot be factored.
bool e_step(const EmData& d, double slip_weight, MFit& f, Eigen::VectorXd& best_logp) {
  const Eigen::Index n = d.x.rows(), k = static_cast<Eigen::Index>(f.comps.size());
  Eigen::MatrixXd lv(n, k), ls(n, k);
  for (Eigen::Index j = 0; j < k; ++j) {
    const EmComponent& c = f.comps[static_cast<std::size_t>(j)];
    const FaCache fc = prepare(c);
    if (!fc.ok) return false;
    lv.col(j) = (log_densities(d.x, c, fc).array() + std::log(c.weight)).matrix();
    for (Eigen::Index i = 0; i < n; ++i) {
      ls(i, j) = detail::log_slip(c, d.pitch_deg[static_cast<std::size_t>(i)], d.slip_pct[static_cast<std::size_t>(i)]);
    }
  }
  f.resp.resize(n, k);
  best_logp.resize(n);
  double ll = 0, vll = 0, pll = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd lj = lv.row(i).transpose() + slip_weight * ls.row(i).transpose();
    const double norm = log_sum_exp(lj), vnorm = log_sum_exp(lv.row(i).transpose());
    f.resp.row(i) = (lj.array() - norm).exp().transpose();
    best_logp[i] = lj.maxCoeff();
    ll += norm;
    vll += vnorm;
    // Σ_j P(j | x) N(z; f_j(y), σ_j²): the slip predicted from vision alone, as in flight.
    pll += log_sum_exp((lv.row(i).array() - vnorm + ls.row(i).array()).matrix().transpose());
  }
  f.ll = ll;
  f.vision_ll = vll;
  f.predictive_ll = pll;
  return std::isfinite(ll);
}

// Weighted mean, then one factor-analysis EM step on the weighted scatter S (never formed):
// W' = S βᵀ (I − βW + β S βᵀ)⁻¹, ψ' = diag(S − W' β S), ψ' ≥ floor.
bool fa_update(const EmData& d, const Eigen::VectorXd& r, const EmConfig& cfg, EmComponent& c) {
  const double w = r.sum();
  c.mean = (d.x.transpose() * r) / w;
  const Eigen::MatrixXd xc = d.x.rowwise() - c.mean.transpose();
  const FaCache fc = prepare(c);
  if (!fc.ok) return false;
  const Eigen::Index q = c.loadings.cols();
  const Eigen::MatrixXd y = xc * fc.beta.transpose();                            // n x q: E[z | x]
  const Eigen::MatrixXd sbt = xc.transpose() * (r.asDiagonal() * y) / w;         // S βᵀ
  const Eigen::MatrixXd g = Eigen::MatrixXd::Identity(q, q) - fc.beta * c.loadings + y.transpose() * r.asDiagonal() * y / w;
  const Eigen::MatrixXd wn = g.ldlt().solve(sbt.transpose()).transpose();      // g symmetric
  const Eigen::VectorXd diag_s = xc.array().square().matrix().transpose() * r / w;
  const Eigen::VectorXd psi = diag_s - (wn.array() * sbt.array()).rowwise().sum().matrix();
  if (!wn.allFinite() || !psi.allFinite()) return false;
  c.loadings = wn;
  c.psi = psi.cwiseMax(cfg.psi_floor);
  return true;
}

bool m_step(const EmData& d, const EmConfig& cfg, MFit& f) {
  const double n = static_cast<double>(d.x.rows());
  for (std::size_t j = 0; j < f.comps.size(); ++j) {
    EmComponent& c = f.comps[j];
    const Eigen::VectorXd r = f.resp.col(static_cast<Eigen::Index>(j));
    c.weight = std::max(r.sum() / n, 1e-12);
    if (!fa_update(d, r, cfg, c)) return false;
    detail::fit_slip(d, r, cfg, c);
  }
  return true;
}

// Starting analysers from hard responsibilities: the component's mean and per-dimension spread,
// loadings along the training set's first q principal directions (scaled down: the component
// sees less spread than the whole set).
void init_components(const EmData& d, const EmConfig& cfg, const Eigen::MatrixXd& pcs, const Eigen::VectorXd& pc_var,
                     MFit& f) {
  const Eigen::Index q = pcs.cols();
  for (std::size_t j = 0; j < f.comps.size(); ++j) {
    EmComponent& c = f.comps[j];
    const Eigen::VectorXd r = f.resp.col(static_cast<Eigen::Index>(j));
    const double w = std::max(r.sum(), 1e-9);
    c.weight = std::max(w / static_cast<double>(d.x.rows()), 1e-12);
    c.mean = (d.x.transpose() * r) / w;
    const Eigen::MatrixXd xc = d.x.rowwise() - c.mean.transpose();
    c.psi = (xc.array().square().matrix().transpose() * r / w).cwiseMax(cfg.psi_floor);
    c.loadings = pcs * (0.3 * pc_var.head(q).cwiseMax(0.0).cwiseSqrt()).asDiagonal();
    detail::fit_slip(d, r, cfg, c);
  }
}

struct Pca {
  Eigen::MatrixXd dirs;  // D x q, first principal directions
  Eigen::VectorXd var;   // their variances
  Eigen::MatrixXd scores3;  // n x 3 standardised scores (k-means seeding space)
};

Pca pca(const Eigen::MatrixXd& x, int q) {
  Pca p;
  const Eigen::MatrixXd c = x.rowwise() - x.colwise().mean();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c.transpose() * c / static_cast<double>(std::max<Eigen::Index>(1, x.rows())));
  const Eigen::Index dd = x.cols();
  const Eigen::Index keep = std::min<Eigen::Index>(std::max(q, 3), dd);
  Eigen::MatrixXd dirs(dd, keep);
  Eigen::VectorXd var(keep);
  for (Eigen::Index k = 0; k < keep; ++k) {
    Eigen::VectorXd v = eig.eigenvectors().col(dd - 1 - k);
    detail::make_largest_entry_positive(v);
    dirs.col(k) = v;
    var[k] = eig.eigenvalues()[dd - 1 - k];
  }
  p.dirs = dirs.leftCols(std::min<Eigen::Index>(q, keep));
  p.var = var;
  const Eigen::Index s = std::min<Eigen::Index>(3, keep);
  p.scores3 = c * dirs.leftCols(s);
  for (Eigen::Index k = 0; k < s; ++k) p.scores3.col(k) /= std::sqrt(std::max(var[k], 1e-12));
  return p;
}

MFit run_restart(const EmData& d, const EmConfig& all, const Pca& p, int restart, sim::Rng& rng) {
  const EmConfig cfg = detail::restart_config(all, restart);
  const bool slip = cfg.supervision == Supervision::Slip;
  const Eigen::Index n = d.x.rows();
  MFit f;
  f.comps.resize(static_cast<std::size_t>(cfg.components));
  std::string err;
  if (!detail::start_responsibilities(d, cfg, p.scores3, restart, rng, f.resp, err)) {
    f.why = "the class start names a missing component";
    return f;
  }
  init_components(d, cfg, p.dirs, p.var, f);
  Eigen::VectorXd best_logp = Eigen::VectorXd::Zero(n);
  const auto step = [&](double slip_weight) { return m_step(d, cfg, f) && e_step(d, slip_weight, f, best_logp); };
  if (!detail::iterate(cfg, "a factor analyser's covariance is not finite", best_logp, f, step)) return f;
  // Without slip supervision the slip curves come from the final vision responsibilities.
  f.why = "a factor analyser's covariance is not finite";
  if (!m_step(d, cfg, f) || !e_step(d, slip ? 1.0 : 0.0, f, best_logp)) return f;
  f.ok = std::isfinite(f.ll) && std::isfinite(f.predictive_ll);
  return f;
}

// The human-label baseline: responsibilities from the true classes, label_iterations analyser
// updates at those responsibilities (a factor analyser has no closed-form fit).
bool fit_labels(const EmData& d, const EmConfig& cfg, const Pca& p, EmResult& out) {
  std::vector<int> classes;
  MFit f;
  if (!detail::label_responsibilities(d, f.resp, classes, out.error)) return false;
  f.comps.resize(classes.size());
  init_components(d, cfg, p.dirs, p.var, f);
  for (int it = 0; it < std::max(1, cfg.label_iterations); ++it) {
    if (!m_step(d, cfg, f)) {
      out.error = "a labelled class's factor analyser is not finite";
      return false;
    }
  }
  const Eigen::MatrixXd hard = f.resp;
  Eigen::VectorXd best;
  if (!e_step(d, 1.0, f, best)) {
    out.error = "a labelled class's factor analyser is not finite";
    return false;
  }
  return detail::finish_labels(f, hard, std::max(1, cfg.label_iterations), classes, out);
}

}  // namespace

namespace detail {

double factor_log_density(const EmComponent& c, const Eigen::VectorXd& x) {
  const FaCache fc = prepare(c);
  if (!fc.ok) return -1e300;
  return log_densities(x.transpose(), c, fc)[0];
}

}  // namespace detail

bool fit_mfa(const EmData& d, const EmConfig& config, EmResult& out) {
  out = EmResult{};
  EmConfig cfg = config;
  cfg.monotone = true;  // chapter 4: slip does not fall as the up-slope grows
  if (cfg.select == EmConfig::Select::CrossValidated) {
    out.error = "cross-validated restart selection is for the Gaussian mixture (gmm) only";
    return false;
  }
  EmConfig v = cfg;
  if (cfg.supervision == Supervision::Labels) v.components = 1;  // validated per class
  if (!detail::validate(d, v, auto_terrain::kMaxMfaDims, false, out.error)) return false;
  if (cfg.latent_dims < 1 || cfg.latent_dims > auto_terrain::kMaxLatentDims || cfg.latent_dims >= d.x.cols()) {
    out.error = "latent dimensions must be 1.." + std::to_string(auto_terrain::kMaxLatentDims) + " and fewer than the features";
    return false;
  }
  if (!(cfg.psi_floor > 0) || !std::isfinite(cfg.psi_floor)) {
    out.error = "the noise variance floor must be positive";
    return false;
  }
  const Pca p = pca(d.x, cfg.latent_dims);
  if (cfg.supervision == Supervision::Labels) return fit_labels(d, cfg, p, out);
  sim::Rng rng(cfg.seed * 0x9E3779B97F4A7C15ull + 11);
  return detail::best_restart<MFit>(cfg, [&](int r) { return run_restart(d, cfg, p, r, rng); }, out);
}

bool to_flight_factors(const EmResult& fit, auto_terrain::AutoTerrainModel& model, std::string* err) {
  const int k = static_cast<int>(fit.components.size());
  if (k < 1 || k > auto_terrain::kMaxAutoComponents || model.kind != auto_terrain::kAutoFactor) {
    if (err) *err = "component count out of range or not a factor-analyser model";
    return false;
  }
  model.components = k;
  for (int j = 0; j < k; ++j) {
    const EmComponent& c = fit.components[static_cast<std::size_t>(j)];
    if (c.mean.size() != model.dims || c.loadings.rows() != model.dims || c.loadings.cols() != model.latent_dims ||
        c.psi.size() != model.dims) {
      if (err) *err = "component " + std::to_string(j) + " differs in size from the model";
      return false;
    }
    auto_terrain::AutoComponent& o = model.c[j];
    auto_terrain::FactorComponent& f = model.f[j];
    o = auto_terrain::AutoComponent{};
    o.log_weight = std::log(c.weight);
    for (int r = 0; r < model.dims; ++r) {
      f.mean[r] = c.mean[r];
      f.psi[r] = c.psi[r];
      for (int q = 0; q < model.latent_dims; ++q) f.loadings[r * model.latent_dims + q] = c.loadings(r, q);
    }
    for (int b = 0; b < auto_terrain::kSlipBasis; ++b) o.theta[b] = c.theta[b];
    o.sigma_pct = c.sigma_pct;
    o.pitch_lo_deg = c.pitch_lo_deg;
    o.pitch_hi_deg = c.pitch_hi_deg;
  }
  if (!auto_terrain::factor_prepare(model)) {
    if (err) *err = "a factor analyser is not positive definite";
    return false;
  }
  return true;
}

}  // namespace slipnav::auto_learn
