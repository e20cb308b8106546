#pragma once
// AutoTerrainModel: terrain learned from the rover's own slip (thesis chapter 3, ALGORITHMS.md §6)
// as it flies. Ground tools (`slipnav learn-auto`, sim_io/auto_learn) fit it; the rover loads it.
//
// Visual part: a feature vector h of the texton classifier (TerrainFeatures, feature_length L) and
// the patch's mean colour become a low-dimensional x (dims d ≤ kMaxAutoDims):
//   x_r = scale_r · (Σ_i P_ri (h_i − m_i) − offset_r)        for the histogram_dims projection rows
//   x_r = scale_r · (mean channel c / 255 − offset_r)         for the colour_dims rows (B, G, R)
// and P(j | x) ∝ π_j N(x; μ_j, Σ_j) over K components (Σ_j kept as its Cholesky factor C_j).
// Slip part: per component j, slip X (percent) against the pitch along the heading y (degrees)
//   f(y; θ_j) = Σ_k θ_jk b_k(clamp(y, lo_j, hi_j)),  b = (1, y/10, s((y−4)/3), s((y−10)/3), s((y−16)/3))
// with s the logistic function (saturating steps: the terramechanics slip curves are sigmoids in
// slope, and a sigmoid basis does not run away outside the data the way a polynomial does), residual
// standard deviation σ_j. lo/hi are the pitch range component j learned from: outside it the
// prediction is held at the edge (no extrapolation).
//
// File (version 1), every field little-endian byte by byte (identical on any host):
//   u32 magic "SNAT" (bytes 'S','N','A','T'), u32 version, u32 payload bytes, u32 CRC-32 of payload
//   payload: u32 K, d, L, histogram_dims, colour_dims;
//            f64 m[L]; f64 P[histogram_dims][L]; f64 offset[d], scale[d];
//            per component: f64 log_weight, mean[d], chol[d][d] (lower, row-major), theta[5],
//            sigma, lo, hi
// Decoding refuses (Status + message): short or size-inconsistent files, a wrong magic or version,
// a CRC mismatch, out-of-range sizes, non-finite values, a non-positive Cholesky diagonal or σ;
// a refused file (or one load_auto_model cannot read) leaves the model empty (components = 0).
// Version 2 (kind kAutoFactor, thesis chapter 4): a mixture of factor analysers over the full
// feature vector. x (dims D = L + colour_dims) is x_r = input_scale_r · (v_r − input_offset_r) with
// v = (h_1..h_L, mean B, G, R); component j is N(x; μ_j, W_j W_jᵀ + Ψ_j), W_j the D x q loadings,
// Ψ_j diagonal. Its density is evaluated through the q x q matrix M_j = I + W_jᵀ Ψ_j⁻¹ W_j
// (Woodbury): O(D q) per component, no D x D matrix. Payload (same header, version 2):
//   u32 K, D, L, colour_dims, q; f64 input_offset[D], input_scale[D];
//   per component: f64 log_weight, mean[D], W[D][q] (row-major), psi[D], theta[5], sigma, lo, hi
// Decoding also refuses a non-positive ψ and computes M_j's Cholesky factor (not in the file).
// Gaussian models are still written as version 1 (existing files stay byte-identical).
// No allocation anywhere here: the caller owns the model object and the byte buffers.
#include <cstddef>
#include <cstdint>

#include "platform/base/Status.hpp"
#include "components/interfaces/Image.hpp"
#include "components/interfaces/Terrain.hpp"

namespace slipnav::auto_terrain {

constexpr int kMaxAutoComponents = kMaxTerrainClasses;
constexpr int kMaxAutoDims = 8;
constexpr int kMaxAutoFeatureLength = 1280;
constexpr int kMaxHistogramDims = 6;
constexpr int kSlipBasis = 5;
constexpr std::uint32_t kAutoModelVersion = 1;        // Gaussian mixture over a projection
constexpr std::uint32_t kAutoModelVersionFactor = 2;  // mixture of factor analysers (chapter 4)
constexpr int kMaxMfaDims = 512;     // D = L + colour dims of a factor-analyser model
constexpr int kMaxLatentDims = 4;    // q
constexpr int kMaxAutoInputDims = kMaxMfaDims;  // size of the x buffers passed to vision_posterior
constexpr std::int32_t kAutoGaussian = 0, kAutoFactor = 1;
constexpr std::size_t kAutoHeaderBytes = 16;

struct AutoComponent {
  double log_weight = 0.0;
  double mean[kMaxAutoDims] = {};
  double chol[kMaxAutoDims * kMaxAutoDims] = {};  // Σ = C Cᵀ, C lower triangular
  double theta[kSlipBasis] = {};
  double sigma_pct = 1.0;
  double pitch_lo_deg = -10.0, pitch_hi_deg = 10.0;
};

// One factor analyser: Σ = W Wᵀ + diag(ψ). m_chol / log_det are derived (factor_prepare).
struct FactorComponent {
  double mean[kMaxMfaDims] = {};
  double loadings[kMaxMfaDims * kMaxLatentDims] = {};  // row-major D x q
  double psi[kMaxMfaDims] = {};
  double m_chol[kMaxLatentDims * kMaxLatentDims] = {};  // lower factor of I + Wᵀ Ψ⁻¹ W
  double log_det = 0.0;                                  // log det Σ
};

struct AutoTerrainModel {
  std::int32_t kind = kAutoGaussian;
  std::int32_t latent_dims = 0;  // q (factor kind)
  std::int32_t components = 0;
  std::int32_t dims = 0;
  std::int32_t feature_length = 0;
  std::int32_t histogram_dims = 0;
  std::int32_t colour_dims = 0;  // 0 or 3
  double feature_mean[kMaxAutoFeatureLength] = {};
  double projection[kMaxHistogramDims * kMaxAutoFeatureLength] = {};
  double offset[kMaxAutoDims] = {};
  double scale[kMaxAutoDims] = {};
  AutoComponent c[kMaxAutoComponents];  // the slip part (both kinds); mean/chol: Gaussian kind only
  double input_offset[kMaxMfaDims] = {};  // factor kind
  double input_scale[kMaxMfaDims] = {};
  FactorComponent f[kMaxAutoComponents];
};

// The slip basis at pitch y (degrees, not clamped).
void slip_basis(double pitch_deg, double out[kSlipBasis]);
// f(y; θ_j) with y clamped to the component's range.
double component_slip(const AutoComponent& c, double pitch_deg);

// Mean B, G, R (or grey, repeated) of a patch in [0, 1].
void patch_mean_colour(const ConstImageU8& patch, double out[3]);
// x from the feature vector h (model.feature_length floats) and the mean colour (model.dims values:
// at most kMaxAutoDims for the Gaussian kind, kMaxAutoInputDims for the factor kind).
void project_features(const AutoTerrainModel& m, const float* features, const double colour[3], double* x);
// P(j | x) into out (class_count = K, best/confidence filled). False when x is not finite.
bool vision_posterior(const AutoTerrainModel& m, const double* x, ClassDistribution& out);
// Factor kind: M_j's Cholesky factor and log det Σ_j from W_j and ψ_j. False when not finite or
// not positive definite (a non-positive ψ).
bool factor_prepare(AutoTerrainModel& m);
// log N(x; μ_j, Σ_j) (without the weight), either kind.
double component_log_density(const AutoTerrainModel& m, std::int32_t j, const double* x);

std::size_t auto_model_bytes(const AutoTerrainModel& m);
// 0 when it does not fit or the model is inconsistent.
std::size_t encode_auto_model(const AutoTerrainModel& m, std::uint8_t* out, std::size_t capacity);
Status decode_auto_model(const std::uint8_t* bytes, std::size_t n, AutoTerrainModel& m, char* why, std::size_t why_len);
// Init-time file read (stdio) into buf, then decode.
Status load_auto_model(const char* path, std::uint8_t* buf, std::size_t capacity, AutoTerrainModel& m, char* why,
                       std::size_t why_len);
constexpr std::size_t kMaxAutoGaussianBytes =
    kAutoHeaderBytes + 5 * 4 + 8 * (kMaxAutoFeatureLength * (1 + kMaxHistogramDims) + 2 * kMaxAutoDims) +
    kMaxAutoComponents * 8 * (1 + kMaxAutoDims + kMaxAutoDims * kMaxAutoDims + kSlipBasis + 3);
constexpr std::size_t kMaxAutoFactorBytes =
    kAutoHeaderBytes + 5 * 4 + 8 * 2 * kMaxMfaDims +
    kMaxAutoComponents * 8 * (1 + kMaxMfaDims * (2 + kMaxLatentDims) + kSlipBasis + 3);
constexpr std::size_t kMaxAutoModelBytes =
    kMaxAutoGaussianBytes > kMaxAutoFactorBytes ? kMaxAutoGaussianBytes : kMaxAutoFactorBytes;

}  // namespace slipnav::auto_terrain
