#include "components/lwpr/Lwpr.hpp"

#include <cmath>
#include <cstring>

#include "platform/base/Assert.hpp"

namespace slipnav {

namespace {

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

Status Lwpr::validate(const LwprConfig& c) {
  if (c.n_in < 1 || c.n_in > kLwprMaxInputs) return Status::InvalidArgument;
  for (int j = 0; j < c.n_in; ++j) {
    if (!finite_positive(c.norm_in[j])) return Status::InvalidArgument;
  }
  if (!finite_positive(c.norm_out) || !finite_positive(c.init_d) || !finite_positive(c.init_alpha)) {
    return Status::InvalidArgument;
  }
  if (!(c.penalty >= 0.0) || !std::isfinite(c.penalty)) return Status::InvalidArgument;
  if (!(c.w_gen > 0.0 && c.w_gen < 1.0) || !(c.w_prune > 0.0)) return Status::InvalidArgument;
  const auto in01 = [](double v) { return v > 0.0 && v <= 1.0; };
  if (!in01(c.init_lambda) || !in01(c.final_lambda) || !in01(c.tau_lambda)) return Status::InvalidArgument;
  if (!finite_positive(c.init_s2)) return Status::InvalidArgument;
  if (!(c.ridge >= 0.0) || !std::isfinite(c.ridge)) return Status::InvalidArgument;
  if (!(c.update_cutoff > 0.0 && c.update_cutoff < 1.0)) return Status::InvalidArgument;
  if (!(c.predict_cutoff > 0.0 && c.predict_cutoff < 1.0)) return Status::InvalidArgument;
  return Status::Ok;
}

Status Lwpr::init(const LwprConfig& config, InitArena& arena, std::size_t max_fields) {
  if (max_fields == 0) return Status::InvalidArgument;
  if (!ok(validate(config))) return Status::InvalidArgument;
  LwprField* storage = arena.take<LwprField>(max_fields);
  if (storage == nullptr) return Status::CapacityExceeded;
  return init(config, storage, max_fields);
}

Status Lwpr::init(const LwprConfig& config, LwprField* storage, std::size_t max_fields) {
  if (storage == nullptr || max_fields == 0) return Status::InvalidArgument;
  if (fields_ != nullptr) return Status::AlreadyInitialized;
  const Status s = validate(config);
  if (!ok(s)) return s;
  config_ = config;
  fields_ = storage;
  capacity_ = max_fields;
  count_ = 0;
  n_reg_ = config.n_in > 1 ? 2 : 1;
  update_q_max_ = -2.0 * std::log(config.update_cutoff);
  predict_q_max_ = -2.0 * std::log(config.predict_cutoff);
  return Status::Ok;
}

void Lwpr::clear() { count_ = 0; }

void Lwpr::init_field(LwprField& f, const double* xn, double yn, const LwprField* tmpl) const {
  std::memset(&f, 0, sizeof(f));
  const int n = config_.n_in;
  for (int j = 0; j < n; ++j) {
    f.c[j] = xn[j];
    if (tmpl != nullptr) {
      f.d[j] = tmpl->d[j];
      f.m[j] = tmpl->m[j];
      f.alpha[j] = tmpl->alpha[j];
    } else {
      f.d[j] = config_.init_d;
      f.m[j] = std::sqrt(config_.init_d);
      f.alpha[j] = config_.init_alpha;
    }
  }
  f.beta0 = yn;
  for (int k = 0; k < n_reg_; ++k) {
    f.u[k][k] = 1.0;
    f.p[k][k] = 1.0;
    f.sss2[k] = config_.init_s2;
    f.sum_w[k] = 1e-10;
    f.n_data[k] = 1e-10;
    f.lambda[k] = config_.init_lambda;
  }
}

// One field, one sample with activation w (> update_cutoff): means, PLS regression, distance metric
// (leave-one-out gradient step), forgetting statistics. Bounded: O(n_in * n_reg).
// The PLS statistics of every projection and the regression they give (update_field's middle
// stage): projection directions u, loadings p, coefficients beta.
void Lwpr::update_regression(LwprField& f, const double (*xres)[kLwprMaxInputs], const double* s, const double* ytarget,
                             double w) {
  const int n = config_.n_in;
  const int R = n_reg_;
  const int last = R - 1;
  bool unorm_ok = true;
  double unorm[kLwprMaxProjections];
  for (int k = 0; k < R; ++k) {
    const double lambda_slow = 0.9 + 0.1 * f.lambda[k];
    double nn = 0.0;
    for (int j = 0; j < n; ++j) {
      f.sxres_yres[k][j] = lambda_slow * f.sxres_yres[k][j] + w * ytarget[k] * xres[k][j];
      nn += f.sxres_yres[k][j] * f.sxres_yres[k][j];
    }
    unorm[k] = std::sqrt(nn);
    if (!(unorm[k] > 1e-12)) unorm_ok = false;
  }
  if (unorm_ok) {
    for (int k = 0; k < R; ++k) {
      const double inv = 1.0 / unorm[k];
      for (int j = 0; j < n; ++j) f.u[k][j] = f.sxres_yres[k][j] * inv;
    }
  }
  double ssp_add = 0.0;
  for (int k = 0; k < R; ++k) {
    const double lk = f.lambda[k];
    f.sss2[k] = lk * f.sss2[k] + w * s[k] * s[k];
    f.ssyres[k] = lk * f.ssyres[k] + w * ytarget[k] * s[k];
    const double inv_s2 = 1.0 / f.sss2[k];
    for (int j = 0; j < n; ++j) {
      f.ssxres[k][j] = lk * f.ssxres[k][j] + w * s[k] * xres[k][j];
      f.p[k][j] = f.ssxres[k][j] * inv_s2;
    }
    f.beta[k] = f.ssyres[k] / (f.sss2[k] + config_.ridge);
    ssp_add += s[k] * s[k] * inv_s2;
  }
  f.ssp = f.lambda[last] * f.ssp + w * w * ssp_add;
}

// One gradient step of the distance metric on the leave-one-out cost with the smoothness penalty
// (diagonal D = M^2), and the h / r statistics of that cost (update_field's last stage).
void Lwpr::update_metric(LwprField& f, const double* xn, double w, double e, double e_cv_last) {
  const int n = config_.n_in;
  const int R = n_reg_;
  const int last = R - 1;
  bool deriv_ok[kLwprMaxProjections];
  double ps[kLwprMaxProjections];
  double h = 0.0;
  for (int k = 0; k < R; ++k) {
    deriv_ok[k] = f.n_data[k] > 0.1 / (1.0 - f.lambda[k]);
    ps[k] = deriv_ok[k] ? f.s[k] / f.sss2[k] : 0.0;
    h += ps[k] * f.s[k];
  }
  h *= w;
  const double e_cv2 = e_cv_last * e_cv_last;
  const double W = f.sum_w[0] * f.lambda[0] + w;
  const double E = f.sum_e_cv2[last];
  double ratio = f.sum_e2 / (E + 1e-10);
  ratio = ratio * ratio;
  ratio = ratio * ratio;
  const double tm = ratio < 1.0 ? ratio : 1.0;  // transient multiplier (numerical safety)
  double acc = 0.0;
  for (int k = 0; k < R; ++k) acc += 2.0 * ps[k] * e * f.h[k] + 2.0 * ps[k] * ps[k] * f.r[k];
  const double invW = 1.0 / W;
  const double dj1dw = -E * invW * invW + invW * (e_cv2 - acc);
  const double penalty = config_.penalty / n;
  const double dwdq = -0.5 * w;
  double max_m = 0.0;
  for (int j = 0; j < n; ++j) {
    const double a = std::fabs(f.m[j]);
    if (a > max_m) max_m = a;
  }
  for (int j = 0; j < n; ++j) {
    const double dx = xn[j] - f.c[j];
    const double two_m = 2.0 * f.m[j];
    const double dwdm = dx * dx * two_m * dwdq;
    const double dj2dm = 2.0 * penalty * f.d[j] * two_m;
    const double djdm = dwdm * dj1dw + w * invW * dj2dm;
    const double delta = f.alpha[j] * djdm * tm;
    if (delta > 0.1 * max_m) {
      f.alpha[j] *= 0.5;  // too large a step: slow down, skip it
    } else {
      f.m[j] -= delta;
      f.d[j] = f.m[j] * f.m[j];
    }
  }
  const double one_minus_h = 1.0 - h;
  if (one_minus_h != 0.0) {
    const double a_h = w / one_minus_h * e_cv_last * tm;
    const double a_r = w * w * e_cv2 / one_minus_h * tm;
    for (int k = 0; k < R; ++k) {
      if (!deriv_ok[k]) continue;
      f.h[k] = f.lambda[k] * f.h[k] + a_h * f.s[k];
      f.r[k] = f.lambda[k] * f.r[k] + a_r * f.s[k] * f.s[k];
    }
  }
}

void Lwpr::update_field(LwprField& f, const double* xn, double yn, double w) {
  const int n = config_.n_in;
  const int R = n_reg_;
  const int last = R - 1;

  // Weighted means of input and output with forgetting; mean-zero variables.
  const double swl = f.sum_w[0] * f.lambda[0];
  const double inv_sw = 1.0 / (swl + w);
  double xmz[kLwprMaxInputs];
  for (int j = 0; j < n; ++j) {
    f.mean_x[j] = (swl * f.mean_x[j] + w * xn[j]) * inv_sw;
    const double dm = xn[j] - f.mean_x[j];
    f.var_x[j] = (swl * f.var_x[j] + w * dm * dm) * inv_sw;
    xmz[j] = dm;
  }
  f.beta0 = (swl * f.beta0 + w * yn) * inv_sw;
  const double ymz = yn - f.beta0;

  // Projections with the current U, P: residual inputs xres_k and scores s_k.
  double xres[kLwprMaxProjections][kLwprMaxInputs] = {};
  double s[kLwprMaxProjections] = {};
  {
    double xr[kLwprMaxInputs];
    for (int j = 0; j < n; ++j) xr[j] = xmz[j];
    for (int k = 0; k < R; ++k) {
      double sk = 0.0;
      for (int j = 0; j < n; ++j) {
        xres[k][j] = xr[j];
        sk += f.u[k][j] * xr[j];
      }
      s[k] = sk;
      for (int j = 0; j < n; ++j) xr[j] -= f.p[k][j] * sk;
    }
  }
  // Residual errors at every projection stage before the update (leave-one-out errors).
  double e_cv[kLwprMaxProjections] = {};
  double ytarget[kLwprMaxProjections] = {};
  {
    double acc = 0.0;
    for (int k = 0; k < R; ++k) {
      ytarget[k] = ymz - acc;
      acc += f.beta[k] * s[k];
      e_cv[k] = ymz - acc;
    }
  }
  update_regression(f, xres, s, ytarget, w);

  // Projections with the updated model, prediction error after the update.
  {
    double xr[kLwprMaxInputs];
    for (int j = 0; j < n; ++j) xr[j] = xmz[j];
    for (int k = 0; k < R; ++k) {
      double sk = 0.0;
      for (int j = 0; j < n; ++j) sk += f.u[k][j] * xr[j];
      f.s[k] = sk;
      for (int j = 0; j < n; ++j) xr[j] -= f.p[k][j] * sk;
    }
  }
  if (f.n_data[last] <= 2.0 * n) f.s[last] = 0.0;  // a projection without enough data adds nothing
  double yp = 0.0;
  for (int k = 0; k < R; ++k) yp += f.beta[k] * f.s[k];
  const double e = ymz - yp;
  if (f.n_data[0] * (1.0 - f.lambda[0]) > 0.1) {
    for (int k = 0; k < R; ++k) f.sum_e_cv2[k] = f.lambda[k] * f.sum_e_cv2[k] + w * e_cv[k] * e_cv[k];
    f.sum_e2 = f.sum_e2 * f.lambda[last] + w * e * e;
  }
  const double e_cv_last = e_cv[last];
  bool trust = true;
  for (int k = 0; k < R; ++k) trust = trust && f.n_data[k] > 2.0 * n;
  if (trust) f.trustworthy = 1;

  // Distance metric: gradient step on the leave-one-out cost with penalty (diagonal D = M^2).
  if (config_.update_d && f.n_data[0] > 0.1 / (1.0 - f.lambda[0])) update_metric(f, xn, w, e, e_cv_last);

  // Forgetting statistics and the lambda schedule.
  for (int k = 0; k < R; ++k) {
    f.sum_w[k] = f.sum_w[k] * f.lambda[k] + w;
    f.n_data[k] = f.n_data[k] * f.lambda[k] + 1.0;
    f.lambda[k] = config_.tau_lambda * f.lambda[k] + config_.final_lambda * (1.0 - config_.tau_lambda);
  }
}

Status Lwpr::update(const double* x, double y, double sample_weight) {
  if (fields_ == nullptr) return Status::NotInitialized;
  const int n = config_.n_in;
  double xn[kLwprMaxInputs] = {0, 0, 0, 0};
  bool finite = std::isfinite(y) && sample_weight > 0.0 && sample_weight <= 1.0;
  for (int j = 0; j < n; ++j) {
    xn[j] = x[j] / config_.norm_in[j];
    finite = finite && std::isfinite(xn[j]);
  }
  if (!finite) {
    ++bad_samples_;
    return Status::BadData;
  }
  const double yn = y / config_.norm_out;
  ++updates_;
  if (count_ == 0) {
    init_field(fields_[0], xn, yn, nullptr);
    count_ = 1;
    ++created_;
    return Status::Ok;
  }
  // Activations; the two largest (with their fields) drive creation and pruning.
  double w1 = 0.0, w2 = 0.0;
  std::size_t i1 = 0, i2 = 0;
  const std::size_t count = count_;
  for (std::size_t i = 0; i < count; ++i) {
    LwprField& f = fields_[i];
    double q = 0.0;
    for (int j = 0; j < n; ++j) {
      const double dx = xn[j] - f.c[j];
      q += f.d[j] * dx * dx;
    }
    if (q >= update_q_max_) continue;  // activation below update_cutoff: no update, not a candidate
    const double w = std::exp(-0.5 * q);
    if (w > w1) {
      w2 = w1;
      i2 = i1;
      w1 = w;
      i1 = i;
    } else if (w > w2) {
      w2 = w;
      i2 = i;
    }
    const double ws = w * sample_weight;
    if (ws > config_.update_cutoff) update_field(f, xn, yn, ws);
  }
  if (w1 <= config_.w_gen) {
    if (count_ < capacity_) {
      const LwprField* tmpl = (w1 > 0.1 * config_.w_gen && fields_[i1].trustworthy) ? &fields_[i1] : nullptr;
      // The template may be copied into the new slot (distinct: count_ > i1).
      init_field(fields_[count_], xn, yn, tmpl);
      ++count_;
      ++created_;
    } else {
      ++refused_;
    }
  }
  if (w2 > config_.w_prune) {
    double tr1 = 0.0, tr2 = 0.0;
    for (int j = 0; j < n; ++j) {
      tr1 += fields_[i1].d[j];
      tr2 += fields_[i2].d[j];
    }
    const std::size_t victim = tr2 > tr1 ? i2 : i1;
    SLIPNAV_ASSERT(victim < count_, victim, count_);
    if (victim != count_ - 1) fields_[victim] = fields_[count_ - 1];
    --count_;
    ++pruned_;
  }
  return Status::Ok;
}

template <bool kWithConfidence>
LwprPrediction Lwpr::predict_impl(const double* x) const {
  LwprPrediction out;
  if (fields_ == nullptr) return out;
  const int n = config_.n_in;
  const int R = n_reg_;
  const int last = R - 1;
  double xn[kLwprMaxInputs] = {0, 0, 0, 0};
  for (int j = 0; j < n; ++j) {
    xn[j] = x[j] / config_.norm_in[j];
    if (!std::isfinite(xn[j])) return out;
  }
  double yp = 0.0, sum_w = 0.0, conf = 0.0, sum_wyy = 0.0, max_w = 0.0;
  std::int32_t used = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const LwprField& f = fields_[i];
    double q = 0.0;
    for (int j = 0; j < n; ++j) {
      const double dx = xn[j] - f.c[j];
      q += f.d[j] * dx * dx;
    }
    if (q >= predict_q_max_) continue;
    const double w = std::exp(-0.5 * q);
    if (w > max_w) max_w = w;
    if (f.trustworthy == 0) continue;
    if (support_sigmas_ > 0.0) {
      bool inside = true;
      for (int j = 0; j < n && inside; ++j) {
        const double limit = support_sigmas_ * std::sqrt(f.var_x[j] > 0.0 ? f.var_x[j] : 0.0) + support_margin_n_[j];
        inside = std::fabs(xn[j] - f.mean_x[j]) <= limit;
      }
      if (!inside) continue;
    }
    double xr[kLwprMaxInputs];
    for (int j = 0; j < n; ++j) xr[j] = xn[j] - f.mean_x[j];
    double s[kLwprMaxProjections];
    for (int k = 0; k < R; ++k) {
      double sk = 0.0;
      for (int j = 0; j < n; ++j) sk += f.u[k][j] * xr[j];
      s[k] = sk;
      if (k + 1 < R) {
        for (int j = 0; j < n; ++j) xr[j] -= f.p[k][j] * sk;
      }
    }
    if (f.n_data[last] <= 2.0 * n) s[last] = 0.0;
    double yi = f.beta0;
    for (int k = 0; k < R; ++k) yi += f.beta[k] * s[k];
    if (kWithConfidence) {
      double ss = 0.0;
      for (int k = 0; k < R; ++k) ss += s[k] * s[k] / f.sss2[k];
      const double denom = f.sum_w[last] - f.ssp;
      const double sigma2 = (denom > 0.0 ? f.sum_e_cv2[last] / denom : 0.0) * (1.0 + w * ss);
      conf += w * sigma2;
      sum_wyy += w * yi * yi;
    }
    yp += w * yi;
    sum_w += w;
    ++used;
  }
  out.max_w = max_w;
  out.fields_used = used;
  if (sum_w > 0.0) {
    yp /= sum_w;
    out.value = yp * config_.norm_out;
    if (kWithConfidence) out.confidence = std::sqrt(std::fabs(conf + sum_wyy - sum_w * yp * yp)) / sum_w * config_.norm_out;
    // A model whose numbers overflow (a damaged or hostile file that passed its checks: found by
    // fuzz_slip_model) gives no answer rather than an infinite or NaN one.
    out.valid = std::isfinite(out.value) && std::isfinite(out.confidence);
  }
  return out;
}

void Lwpr::set_support_guard(double sigmas, const double* margin_in) {
  support_sigmas_ = std::isfinite(sigmas) && sigmas > 0.0 ? sigmas : 0.0;
  for (int j = 0; j < kLwprMaxInputs; ++j) {
    const double m = margin_in != nullptr && j < config_.n_in ? margin_in[j] / config_.norm_in[j] : 0.0;
    support_margin_n_[j] = std::isfinite(m) && m > 0.0 ? m : 0.0;
  }
}

LwprPrediction Lwpr::predict(const double* x) const { return predict_impl<true>(x); }
LwprPrediction Lwpr::predict_value(const double* x) const { return predict_impl<false>(x); }

// ---- serialisation --------------------------------------------------------------------------
// Record: u32 n_in, u32 n_reg, 15 f64 config values, u32 update_d, u32 field count, 4 u64 counters
// (updates, created, pruned, refused), 2 f64 cutoffs (update, predict), f64 ridge (slip model file
// version 2 on), then per field the f64 values in declaration order
// (only the n_in / n_reg used entries), then i32 trustworthy.
namespace {
constexpr std::uint32_t kMaxFieldsInRecord = 1u << 20;

template <typename Fn>
void for_each_field_value(int n, int R, Fn&& fn, LwprField& f) {
  for (int j = 0; j < n; ++j) fn(f.c[j]);
  for (int j = 0; j < n; ++j) fn(f.d[j]);
  for (int j = 0; j < n; ++j) fn(f.m[j]);
  for (int j = 0; j < n; ++j) fn(f.alpha[j]);
  for (int j = 0; j < n; ++j) fn(f.mean_x[j]);
  for (int j = 0; j < n; ++j) fn(f.var_x[j]);
  fn(f.beta0);
  for (int k = 0; k < R; ++k) {
    fn(f.beta[k]);
    for (int j = 0; j < n; ++j) fn(f.u[k][j]);
    for (int j = 0; j < n; ++j) fn(f.p[k][j]);
    for (int j = 0; j < n; ++j) fn(f.sxres_yres[k][j]);
    for (int j = 0; j < n; ++j) fn(f.ssxres[k][j]);
    fn(f.sss2[k]);
    fn(f.ssyres[k]);
    fn(f.h[k]);
    fn(f.r[k]);
    fn(f.sum_w[k]);
    fn(f.sum_e_cv2[k]);
    fn(f.n_data[k]);
    fn(f.lambda[k]);
    fn(f.s[k]);
  }
  fn(f.sum_e2);
  fn(f.ssp);
}
}  // namespace

std::size_t Lwpr::serialized_bytes(std::size_t fields) {
  const std::size_t n = kLwprMaxInputs, R = kLwprMaxProjections;
  const std::size_t per_field = 8 * (6 * n + 1 + R * (1 + 4 * n + 9) + 2) + 4;
  return 4 * 4 + 8 * 18 + 8 * 4 + fields * per_field;
}

void Lwpr::serialize(ByteWriter& out) const {
  const LwprConfig& c = config_;
  out.u32(static_cast<std::uint32_t>(c.n_in));
  out.u32(static_cast<std::uint32_t>(n_reg_));
  for (int j = 0; j < kLwprMaxInputs; ++j) out.f64(c.norm_in[j]);
  out.f64(c.norm_out);
  out.f64(c.init_d);
  out.f64(c.init_alpha);
  out.f64(c.penalty);
  out.f64(c.w_gen);
  out.f64(c.w_prune);
  out.f64(c.init_lambda);
  out.f64(c.final_lambda);
  out.f64(c.tau_lambda);
  out.f64(c.add_threshold);
  out.f64(c.init_s2);
  out.u32(c.update_d ? 1u : 0u);
  out.u32(static_cast<std::uint32_t>(count_));
  out.u64(updates_);
  out.u64(created_);
  out.u64(pruned_);
  out.u64(refused_);
  out.f64(c.update_cutoff);
  out.f64(c.predict_cutoff);
  out.f64(c.ridge);
  for (std::size_t i = 0; i < count_; ++i) {
    LwprField f = fields_[i];
    for_each_field_value(c.n_in, n_reg_, [&out](double& v) { out.f64(v); }, f);
    out.i32(f.trustworthy);
  }
}

Status Lwpr::deserialize(ByteReader& in) {
  if (fields_ == nullptr) return Status::NotInitialized;
  count_ = 0;
  LwprConfig c;
  c.n_in = static_cast<std::int32_t>(in.u32());
  const std::uint32_t n_reg = in.u32();
  for (int j = 0; j < kLwprMaxInputs; ++j) c.norm_in[j] = in.f64();
  c.norm_out = in.f64();
  c.init_d = in.f64();
  c.init_alpha = in.f64();
  c.penalty = in.f64();
  c.w_gen = in.f64();
  c.w_prune = in.f64();
  c.init_lambda = in.f64();
  c.final_lambda = in.f64();
  c.tau_lambda = in.f64();
  c.add_threshold = in.f64();
  c.init_s2 = in.f64();
  c.update_d = in.u32() != 0;
  const std::uint32_t count = in.u32();
  const std::uint64_t updates = in.u64();
  const std::uint64_t created = in.u64();
  const std::uint64_t pruned = in.u64();
  const std::uint64_t refused = in.u64();
  c.update_cutoff = in.f64();
  c.predict_cutoff = in.f64();
  c.ridge = in.f64();
  if (in.underflow()) return Status::BadData;
  if (c.n_in < 1 || c.n_in > kLwprMaxInputs) return Status::BadData;
  for (int j = c.n_in; j < kLwprMaxInputs; ++j) c.norm_in[j] = 1.0;
  if (!ok(validate(c))) return Status::BadData;
  const int expect_reg = c.n_in > 1 ? 2 : 1;
  if (static_cast<int>(n_reg) != expect_reg || count > kMaxFieldsInRecord) return Status::BadData;
  if (count > capacity_) return Status::CapacityExceeded;
  config_ = c;
  n_reg_ = expect_reg;
  update_q_max_ = -2.0 * std::log(c.update_cutoff);
  predict_q_max_ = -2.0 * std::log(c.predict_cutoff);
  bool finite = true;
  for (std::uint32_t i = 0; i < count; ++i) {
    LwprField& f = fields_[i];
    std::memset(&f, 0, sizeof(f));
    for_each_field_value(c.n_in, n_reg_, [&in, &finite](double& v) {
      v = in.f64();
      finite = finite && std::isfinite(v);
    }, f);
    f.trustworthy = in.i32() != 0 ? 1 : 0;
    for (int j = 0; j < c.n_in; ++j) finite = finite && f.d[j] > 0.0;
    for (int k = 0; k < n_reg_; ++k) finite = finite && f.sss2[k] > 0.0;
  }
  if (in.underflow() || !finite) return Status::BadData;
  count_ = count;
  updates_ = updates;
  created_ = created;
  pruned_ = pruned;
  refused_ = refused;
  return Status::Ok;
}

}  // namespace slipnav
