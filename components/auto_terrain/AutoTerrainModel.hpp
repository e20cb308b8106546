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
// a CRC mismatch, out-of-range sizes, non-finite values, a non-positive Cholesky diagonal or σ.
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
constexpr std::uint32_t kAutoModelVersion = 1;
constexpr std::size_t kAutoHeaderBytes = 16;

struct AutoComponent {
  double log_weight = 0.0;
  double mean[kMaxAutoDims] = {};
  double chol[kMaxAutoDims * kMaxAutoDims] = {};  // Σ = C Cᵀ, C lower triangular
  double theta[kSlipBasis] = {};
  double sigma_pct = 1.0;
  double pitch_lo_deg = -10.0, pitch_hi_deg = 10.0;
};

struct AutoTerrainModel {
  std::int32_t components = 0;
  std::int32_t dims = 0;
  std::int32_t feature_length = 0;
  std::int32_t histogram_dims = 0;
  std::int32_t colour_dims = 0;  // 0 or 3
  double feature_mean[kMaxAutoFeatureLength] = {};
  double projection[kMaxHistogramDims * kMaxAutoFeatureLength] = {};
  double offset[kMaxAutoDims] = {};
  double scale[kMaxAutoDims] = {};
  AutoComponent c[kMaxAutoComponents];
};

// The slip basis at pitch y (degrees, not clamped).
void slip_basis(double pitch_deg, double out[kSlipBasis]);
// f(y; θ_j) with y clamped to the component's range.
double component_slip(const AutoComponent& c, double pitch_deg);

// Mean B, G, R (or grey, repeated) of a patch in [0, 1].
void patch_mean_colour(const ConstImageU8& patch, double out[3]);
// x from the feature vector h (model.feature_length floats) and the mean colour.
void project_features(const AutoTerrainModel& m, const float* features, const double colour[3], double* x);
// P(j | x) into out (class_count = K, best/confidence filled). False when x is not finite.
bool vision_posterior(const AutoTerrainModel& m, const double* x, ClassDistribution& out);
// log N(x; μ_j, Σ_j) (without the weight).
double component_log_density(const AutoTerrainModel& m, std::int32_t j, const double* x);

std::size_t auto_model_bytes(const AutoTerrainModel& m);
// 0 when it does not fit or the model is inconsistent.
std::size_t encode_auto_model(const AutoTerrainModel& m, std::uint8_t* out, std::size_t capacity);
Status decode_auto_model(const std::uint8_t* bytes, std::size_t n, AutoTerrainModel& m, char* why, std::size_t why_len);
// Init-time file read (stdio) into buf, then decode.
Status load_auto_model(const char* path, std::uint8_t* buf, std::size_t capacity, AutoTerrainModel& m, char* why,
                       std::size_t why_len);
constexpr std::size_t kMaxAutoModelBytes =
    kAutoHeaderBytes + 5 * 4 + 8 * (kMaxAutoFeatureLength * (1 + kMaxHistogramDims) + 2 * kMaxAutoDims) +
    kMaxAutoComponents * 8 * (1 + kMaxAutoDims + kMaxAutoDims * kMaxAutoDims + kSlipBasis + 3);

}  // namespace slipnav::auto_terrain
