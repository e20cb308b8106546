#pragma once
// Lwpr: Locally Weighted Projection Regression (Vijayakumar, D'Souza, Schaal, Neural Computation
// 2005; docs/science.md §5), one output, written for flight: fixed capacity, no heap after init.
//
// Model: receptive fields k with centre c_k, diagonal distance metric D_k = M_k^2 (Gaussian
// activation w_k = exp(-1/2 sum_j D_kj (x_j - c_kj)^2)) and a local linear model fitted by
// incremental partial least squares with R = min(n_in, 2) projections. Prediction is the
// activation-weighted mean of the trustworthy local models above `predict_cutoff`, with the
// LWPR confidence bound; when no field qualifies the answer is explicitly invalid (no
// extrapolation far from the data).
// Learning (per sample): means, PLS statistics and the regression are updated with the field's
// forgetting factor lambda (schedule lambda <- tau*lambda + final*(1 - tau)); each projection's
// coefficient is shrunk by the ridge prior (LwprConfig::ridge, 0 by default); D is adapted by
// stochastic gradient descent on the field's leave-one-out cost plus the penalty gamma*sum D^2
// (learning rate alpha per dimension, halved when a step would exceed 10% of |M|; no meta
// learning). A field is created at x when no activation exceeds w_gen (its metric copied from the
// most active field when that one is trustworthy and above w_gen/10, else init_D); of two fields
// both above w_prune the one with the larger trace(D) is removed.
//
// Inputs: n_in <= kLwprMaxInputs values, divided by norm_in before use; output divided by
// norm_out (predictions are scaled back). Capacity: max_fields, fixed at init (storage from the
// InitArena or a caller-owned array). When full, new fields are refused (counted, full flag) and
// the existing fields keep learning.
// Defaults are those of the Edinburgh LWPR library 1.2 (init_D = 25 I, init_alpha = 50, penalty
// 1e-6, w_gen 0.1, w_prune 1.0, lambda 0.999 -> 0.99999 with tau 0.9999, diag_only, update_D);
// add_threshold is kept in the config for compatibility but unused: with at most two
// projections and two projections from the start there is no projection to add.
#include <cstddef>
#include <cstdint>

#include "platform/base/InitArena.hpp"
#include "platform/base/LeBytes.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

constexpr int kLwprMaxInputs = 4;
constexpr int kLwprMaxProjections = 2;

struct LwprConfig {
  std::int32_t n_in = 2;
  double norm_in[kLwprMaxInputs] = {1.0, 1.0, 1.0, 1.0};
  double norm_out = 1.0;
  double init_d = 25.0;         // initial distance metric: init_d * I (normalised inputs)
  double init_alpha = 50.0;     // initial learning rate of M
  double penalty = 1e-6;        // smoothness penalty gamma
  double w_gen = 0.1;           // create a field when no activation exceeds this
  double w_prune = 1.0;         // prune one of two fields both above this
  double init_lambda = 0.999;   // forgetting factor schedule
  double final_lambda = 0.99999;
  double tau_lambda = 0.9999;
  double add_threshold = 0.5;   // unused (see header comment), kept for configuration files
  double init_s2 = 1e-10;       // initial SSs2 of each projection
  // Ridge (shrinkage prior) on every projection's regression: beta_k = SSYres_k / (SSs2_k + ridge)
  // in normalised units. It is (noise sd / prior slope sd)^2 of a Gaussian prior beta_k ~ N(0,
  // prior^2) per unit-weight sample: a projection the inputs hardly vary along (SSs2_k << ridge:
  // a second projection nearly collinear with the first) keeps a coefficient near 0 instead of
  // fitting noise with a huge slope that explodes off the data line (docs/slip.md §3). 0 = the
  // Edinburgh library (no prior).
  double ridge = 0.0;
  double update_cutoff = 0.001; // fields with activation above this are updated
  double predict_cutoff = 0.001;  // fields above this (and trustworthy) answer; none -> invalid
  bool update_d = true;
};

struct LwprPrediction {
  double value = 0.0;       // output units
  double confidence = 0.0;  // LWPR confidence bound (output units); meaningless when !valid
  double max_w = 0.0;       // largest activation over all fields
  std::int32_t fields_used = 0;
  bool valid = false;       // false: no field near x (do not read value as a prediction)
};

// One receptive field: plain data (trivially copyable), serialised field by field.
struct LwprField {
  double c[kLwprMaxInputs];  // centre (normalised input space)
  double d[kLwprMaxInputs];  // diagonal of D
  double m[kLwprMaxInputs];  // D = M^2 (diagonal Cholesky factor)
  double alpha[kLwprMaxInputs];
  double mean_x[kLwprMaxInputs];
  double var_x[kLwprMaxInputs];
  double beta0;
  double beta[kLwprMaxProjections];
  double u[kLwprMaxProjections][kLwprMaxInputs];  // projection directions
  double p[kLwprMaxProjections][kLwprMaxInputs];  // input reduction (regression of residuals)
  double sxres_yres[kLwprMaxProjections][kLwprMaxInputs];
  double ssxres[kLwprMaxProjections][kLwprMaxInputs];
  double sss2[kLwprMaxProjections];
  double ssyres[kLwprMaxProjections];
  double h[kLwprMaxProjections];  // leave-one-out gradient memory terms (H, r of the paper)
  double r[kLwprMaxProjections];
  double sum_w[kLwprMaxProjections];
  double sum_e_cv2[kLwprMaxProjections];
  double n_data[kLwprMaxProjections];
  double lambda[kLwprMaxProjections];
  double s[kLwprMaxProjections];  // last projections of the input
  double sum_e2;
  double ssp;
  std::int32_t trustworthy;
};

class Lwpr {
 public:
  Lwpr() = default;
  Lwpr(const Lwpr&) = delete;
  Lwpr& operator=(const Lwpr&) = delete;

  static std::size_t storage_bytes(std::size_t max_fields) { return sizeof(LwprField) * max_fields + 64; }
  // Init only. InvalidArgument for a bad config, CapacityExceeded when the arena is exhausted.
  Status init(const LwprConfig& config, InitArena& arena, std::size_t max_fields);
  Status init(const LwprConfig& config, LwprField* storage, std::size_t max_fields);
  static Status validate(const LwprConfig& config);

  // One training sample (x has n_in values). sample_weight in (0, 1] scales every activation
  // (weighted learning, e.g. by P(class)). BadData (counted) for non-finite values.
  Status update(const double* x, double y, double sample_weight = 1.0);
  // Prediction with confidence; invalid far from every field (or before init).
  LwprPrediction predict(const double* x) const;
  // Prediction only (no confidence bound): cheaper.
  LwprPrediction predict_value(const double* x) const;

  void clear();  // forget every field (counters kept)

  // Data-support guard (a runtime setting, not part of the model file): with sigmas > 0 a field
  // answers only where every input lies within sigmas standard deviations plus margin_in[j] (input
  // units) of the mean of the inputs it learned from (its mean_x / var_x); beyond, it is silent —
  // LWPR's linear local models extrapolate without bound along a direction the data never varied
  // in, and the receptive field there stays as wide as init_D. sigmas <= 0 turns it off.
  void set_support_guard(double sigmas, const double* margin_in);

  std::size_t field_count() const { return count_; }
  std::size_t capacity() const { return capacity_; }
  bool full() const { return capacity_ > 0 && count_ >= capacity_; }
  bool initialized() const { return fields_ != nullptr; }
  const LwprField& field(std::size_t i) const { return fields_[i]; }
  const LwprConfig& config() const { return config_; }
  std::uint64_t updates() const { return updates_; }
  std::uint64_t fields_created() const { return created_; }
  std::uint64_t fields_pruned() const { return pruned_; }
  std::uint64_t fields_refused() const { return refused_; }  // creations refused: capacity full
  std::uint64_t bad_samples() const { return bad_samples_; }

  // Model state (config + fields) as explicit little-endian bytes; see docs/slip.md.
  static std::size_t serialized_bytes(std::size_t fields);
  void serialize(ByteWriter& out) const;
  // Replaces config and fields; BadData on a malformed record, CapacityExceeded when the stored
  // model has more fields than this instance's capacity. On failure the model is left empty.
  Status deserialize(ByteReader& in);

 private:
  void init_field(LwprField& f, const double* xn, double yn, const LwprField* tmpl) const;
  void update_field(LwprField& f, const double* xn, double yn, double w);
  void update_regression(LwprField& f, const double (*xres)[kLwprMaxInputs], const double* s, const double* ytarget,
                         double w);
  void update_metric(LwprField& f, const double* xn, double w, double e, double e_cv_last);
  template <bool kWithConfidence>
  LwprPrediction predict_impl(const double* x) const;

  LwprConfig config_{};
  LwprField* fields_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t count_ = 0;
  std::int32_t n_reg_ = 2;
  double update_q_max_ = 0.0;   // 2 * -ln(update_cutoff): activation test without exp
  double predict_q_max_ = 0.0;
  double support_sigmas_ = 0.0;
  double support_margin_n_[kLwprMaxInputs] = {0, 0, 0, 0};  // normalised
  std::uint64_t updates_ = 0;
  std::uint64_t created_ = 0;
  std::uint64_t pruned_ = 0;
  std::uint64_t refused_ = 0;
  std::uint64_t bad_samples_ = 0;
};

}  // namespace slipnav
