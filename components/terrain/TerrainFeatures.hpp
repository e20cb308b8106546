#pragma once
// Terrain appearance features (thesis 2.8, docs/science.md §4), shared by the onboard classifier and the
// ground training tool so both compute bit-identical histograms.
//
// A patch (8-bit, 1 or 3 channels) becomes one feature vector made of weighted blocks, each block a
// histogram normalised to sum 1 and then multiplied by its weight:
//   - textons: every pixel's 5x5 neighbourhood (25 values gray, 75 BGR), optionally normalised per
//     patch to zero mean and unit spread, quantised to int16 (exact integer distances), assigned
//     to its nearest texton of the joint dictionary; histogram of texton indices;
//   - lbp (optional): rotation-invariant uniform local binary patterns (riu2) on the gray patch
//     (exposure invariant), 10 bins per radius: radii 1, 2 (lbp = 1) or 1, 2, 4 (lbp = 2);
//   - grad (optional): histogram of gradient magnitude relative to the patch's mean intensity
//     (exposure invariant contrast), 8 bins per scale: step 1 (grad = 1) or steps 1 and 2 (grad = 2);
//   - colour (optional, 3-channel patches): joint BGR histogram 4x4x4 = 64 bins.
// Classification: k-NN (k = 7 by default) with the chi-square distance over the feature vectors.
//
// Nearest-texton search: the naive search computes all K distances of D values per pixel. The fast
// search gives identical results (integer distances, exact tie-breaking by lowest texton index):
// it starts from the previous pixel's winner, skips every texton whose projection lower bound
// |P(x - t)|^2 (8 orthonormal low-frequency directions) exceeds the best distance, and abandons a
// distance as soon as its partial sum exceeds the best (partial-distance search). No allocation
// anywhere in this file: the caller owns every buffer.
#include <cstddef>
#include <cstdint>

#include "components/interfaces/Image.hpp"
#include "platform/base/Status.hpp"

namespace slipnav::terrain {

constexpr int kNbhd = 5;                       // texton neighbourhood side
constexpr int kNbhdHalf = kNbhd / 2;
constexpr int kMaxTextonDim = kNbhd * kNbhd * 3;
constexpr int kLbpBinsPerRadius = 10;          // riu2 codes 0..9
constexpr int kGradBinsPerScale = 8;
// lbp = 1: radii 1 and 2 (20 bins); lbp = 2: radii 1, 2 and 4 (30 bins).
inline int lbp_bins(std::uint32_t lbp) { return lbp == 0 ? 0 : (lbp == 1 ? 2 : 3) * kLbpBinsPerRadius; }
// grad = 1: central differences at step 1; grad = 2: steps 1 and 2 (16 bins).
inline int grad_bins(std::uint32_t grad) { return static_cast<int>(grad) * kGradBinsPerScale; }
constexpr int kColourBins = 64;
constexpr int kQuantScale = 32;                // normalised units -> int16 steps
constexpr int kQuantClamp = 1023;
constexpr int kMinPatchSide = kNbhd;

enum class Normalise : std::uint32_t { None = 0, PatchMeanStd = 1 };

struct FeatureConfig {
  std::uint32_t channels = 1;  // texton channels: 1 gray, 3 BGR
  Normalise normalise = Normalise::PatchMeanStd;
  std::uint32_t texton_count = 0;
  std::uint32_t lbp = 0;     // 1: append LBP riu2 block
  std::uint32_t grad = 0;    // 1: append gradient-magnitude block
  std::uint32_t colour = 0;  // 1: append colour block (needs 3-channel patches)
  float w_texton = 1.0f;
  float w_lbp = 1.0f;
  float w_grad = 1.0f;
  float w_colour = 1.0f;

  int dim() const { return kNbhd * kNbhd * static_cast<int>(channels); }
  int feature_length() const {
    return static_cast<int>(texton_count) + lbp_bins(lbp) + grad_bins(grad) +
           (colour != 0 ? kColourBins : 0);
  }
  bool valid() const {
    return (channels == 1 || channels == 3) &&
           (normalise == Normalise::None || normalise == Normalise::PatchMeanStd) && texton_count > 0 &&
           lbp <= 2 && grad <= 2 && colour <= 1 && w_texton >= 0.0f && w_lbp >= 0.0f && w_grad >= 0.0f &&
           w_colour >= 0.0f;
  }
};

// The joint texton dictionary, prepared for the fast search (all arrays owned by the caller).
// basis: kProjDims orthonormal directions of the dim-space (low-frequency 5x5 DCT basis on the
// luminance, plus colour-opponent means for BGR); proj: each texton projected on them. For an
// orthonormal projection P, |P(x - t)|^2 <= |x - t|^2: a lower bound costing kProjDims operations.
constexpr int kProjDims = 8;
constexpr int kMaxTextons = 1024;  // dictionary size limit of the fast search (and the model file)
struct TextonIndex {
  const std::int16_t* textons = nullptr;  // count x dim, row-major
  const double* basis = nullptr;          // kProjDims x dim
  const double* proj = nullptr;           // kProjDims x count (direction-major)
  std::int32_t count = 0;
  std::int32_t dim = 0;
};
inline std::size_t index_basis_doubles(std::int32_t dim) { return static_cast<std::size_t>(kProjDims) * dim; }
inline std::size_t index_proj_doubles(std::int32_t count) { return static_cast<std::size_t>(kProjDims) * count; }

// Fills basis (index_basis_doubles(dim)) and proj (index_proj_doubles(count)) and the index view.
void build_texton_index(const std::int16_t* textons, std::int32_t count, std::int32_t dim, double* basis, double* proj,
                        TextonIndex& out);

// Squared integer distance between two dim-vectors.
std::int32_t texton_distance(const std::int16_t* a, const std::int16_t* b, std::int32_t dim);

// Naive nearest texton: all distances, first minimum wins.
std::int32_t nearest_texton_naive(const std::int16_t* x, const std::int16_t* textons, std::int32_t count,
                                  std::int32_t dim);
// Fast exact nearest texton (same result as the naive search). seed: a texton to start from (for
// example the previous pixel's), or -1. Returns the index; distance_evals counts work (may be null).
std::int32_t nearest_texton_fast(const std::int16_t* x, const TextonIndex& index, std::int32_t seed,
                                 std::uint64_t* distance_evals);

// Scratch memory for one patch: sized by max_pixels (width x height) at init.
struct FeatureScratch {
  std::int16_t* plane = nullptr;  // max_pixels x channels, quantised texton channels
  std::uint8_t* gray = nullptr;   // max_pixels, gray intensity
  std::int32_t max_pixels = 0;
};
inline std::size_t scratch_plane_elems(std::int32_t max_pixels) { return static_cast<std::size_t>(max_pixels) * 3; }

enum class SearchMode : std::uint8_t { Fast = 0, Naive = 1 };

// Quantised texton vectors of a patch, row-major over the valid pixels ((w-4) x (h-4)), each dim
// values. Used by training (k-means samples) and by compute_features. `out` holds
// valid_pixels x dim values. Returns the number of vectors, or -1 on bad input.
std::int32_t extract_texton_vectors(const ConstImageU8& patch, const FeatureConfig& cfg, FeatureScratch& scratch,
                                    std::int16_t* out, std::int32_t max_vectors);

// The feature vector of a patch (cfg.feature_length() floats). InvalidArgument when the patch is
// too small, too large for the scratch, or has channels the model cannot use (a colour model needs
// 3-channel patches; a gray model converts colour patches to gray).
Status compute_features(const ConstImageU8& patch, const FeatureConfig& cfg, const TextonIndex& index,
                        FeatureScratch& scratch, float* features, SearchMode mode = SearchMode::Fast,
                        std::uint64_t* distance_evals = nullptr);

// The LBP block (cfg.lbp radii, lbp_bins(cfg.lbp) values, weighted cfg.w_lbp) and the gradient block
// (grad_bins(cfg.grad) values, weighted cfg.w_grad) of a grey plane g of w x h >= 5 x 5 pixels,
// added into next (zeroed by the caller). Used by compute_features and the cascade's cheap stages.
void lbp_block(const std::uint8_t* g, std::int32_t w, std::int32_t h, const FeatureConfig& cfg, float* next);
void grad_block(const std::uint8_t* g, std::int32_t w, std::int32_t h, const FeatureConfig& cfg, float* next);

// Chi-square distance: sum over i of (a_i - b_i)^2 / (a_i + b_i), terms with a_i + b_i = 0 skipped.
float chi_square(const float* a, const float* b, std::int32_t n);

// k-NN over a database of labelled feature vectors (n x len, labels in [0, class_count)).
struct KnnResult {
  std::int32_t votes[8] = {};
  std::int32_t nearest_class = -1;
  std::int32_t k_used = 0;
  std::int64_t elements = 0;  // chi-square terms evaluated (the work done, early termination included)
};
constexpr int kMaxK = 31;
// Keeps the k smallest chi-square distances (ties: lower database index first) and counts votes.
// early_termination: abandon a row once its partial sum reaches the current k-th best (exact: the
// same neighbours as computing every distance in full, which early_termination = false does).
Status knn_vote(const float* query, const float* database, const std::int32_t* labels, std::int32_t n,
                std::int32_t len, std::int32_t class_count, std::int32_t k, KnnResult& out,
                bool early_termination = true);

// Gray intensity of a BGR pixel (integer weights, deterministic).
inline std::uint8_t gray_of_bgr(std::uint8_t b, std::uint8_t g, std::uint8_t r) {
  return static_cast<std::uint8_t>((29 * b + 150 * g + 77 * r + 128) >> 8);
}

}  // namespace slipnav::terrain
