#pragma once
// Variable-length terrain classification (thesis chapter 5, docs/terrain.md "Cascade"): a hierarchy
// of classifiers of growing cost over the same patch. Each cheap stage s computes the feature
// blocks it needs beyond the stages before it (features so far), gives P(class | features so far)
// by a softmax over standardised features, and the patch leaves at the first stage whose risk
// R(i|X) = 1 - P(i|X) of deciding its best class i is below that stage's threshold. A patch that no
// cheap stage lets go is decided by the full texton classifier (TerrainClassifier), the last stage.
//
// Cheap feature blocks (order inside a stage's vector: mean, histogram, texture):
//   kBlockMean     gray: mean / 255, spread / 64 (2); colour: B, G, R means / 255, gray spread / 64 (4)
//   kBlockHist     gray: 16-bin intensity histogram; colour: 4x4x4 joint BGR histogram (64); sqrt of
//                  the fractions (Hellinger embedding)
//   kBlockTexture  LBP riu2 r = 1, 2 (20) + gradient magnitude / mean (8) of the gray patch, sqrt
// Cost: every stage declares its work in the index's work units (1 unit = one pixel of the texton
// stage, about 2.2 k instructions: what MapCellIndex charged per pixel before the cascade) as
// fixed + per_pixel x pixels; last_cost_units() is the sum over the cheap stages the last patch used
// plus, when it reached the texton stage, what that stage counted it did
// (TerrainClassifier::counted_cost_units(): the declared texton cost under-states it about 4x).
// With limit_next_cost_units(), a patch whose next stage is not expected to fit decides at the
// stage before (a cheap stage's cost is declared, the texton stage's is estimated from what it
// counted so far; counted in capped(); last_provisional() is then true as for any early exit).
//
// Model file (version 1, little-endian, byte by byte as TerrainModel):
//   offset 0  "SNTC", u32 version, u32 payload bytes, u32 CRC-32 (IEEE) of the payload
//   payload:  u32 channels (1 gray, 3 colour cheap features), u32 class_count, u32 stage_count (1..3)
//             f32 final_cost_fixed_units, f32 final_cost_units_per_pixel
//             per stage: u32 blocks, u32 length, f32 threshold, f32 cost_fixed_units,
//                        f32 cost_units_per_pixel, length x f32 mean, length x f32 inv_scale,
//                        class_count x length f32 weights (class-major), class_count x f32 bias
//             u32 texton model bytes, the texton model image (TerrainModel format, its own CRC),
//             zero padding to 4 bytes
// Refused with a Status and a message: truncated, size mismatch, bad magic, wrong version, CRC
// mismatch, inconsistent stages (blocks not growing, length not the blocks' length, threshold
// outside [0, 1], non-finite or negative values, costs above 1e6 units fixed or 100 a pixel), a texton model that is refused or whose classes
// or channels do not match, trailing bytes.
// Limits: at most kMaxCheapStages cheap stages, kMaxStageFeatures features a stage; classify()
// allocates nothing (stage parameters live in the object, scratch in InitArena memory).
#include <cstddef>
#include <cstdint>

#include "components/interfaces/Terrain.hpp"
#include "components/terrain/TerrainClassifier.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"

namespace slipnav::terrain {

constexpr std::uint8_t kCascadeMagic[4] = {'S', 'N', 'T', 'C'};
constexpr std::uint32_t kCascadeVersion = 1;
constexpr std::size_t kCascadeHeaderBytes = 16;
constexpr int kMaxCheapStages = 3;
constexpr int kMaxStageFeatures = 128;
constexpr int kGrayHistBins = 16;
constexpr std::uint32_t kBlockMean = 1u;
constexpr std::uint32_t kBlockHist = 2u;
constexpr std::uint32_t kBlockTexture = 4u;
constexpr std::uint32_t kAllCheapBlocks = kBlockMean | kBlockHist | kBlockTexture;
// Instructions a work unit stands for (the index's budget: FlightConfig::index_work ns per unit at
// 1 instruction per ns); --cost-limit-instructions is converted with it.
constexpr double kInstructionsPerUnit = 2200.0;
// The texton stage's per-patch work (k-NN over its database) in pixel-equivalents, for its running
// cost estimate: units ~ rate x (pixels + kTextonFixedPixels).
constexpr std::int32_t kTextonFixedPixels = 256;
constexpr float kTextonSeedFactor = 5.0f;
// Work of a patch's setup before any stage (CheapFeatures::begin: gray plane and padding; the
// stage vectors' copies), charged with stage 0: ~45 instructions a pixel measured (timing.cost_model).
constexpr float kSetupUnitsPerPixel = 0.02f;

// Feature count of a block mask (sum of its blocks) for gray (1) or colour (3) cheap features.
std::int32_t cheap_length(std::uint32_t blocks, std::uint32_t channels);

struct CascadeStage {
  std::uint32_t blocks = 0;    // cumulative mask: the features so far
  std::int32_t length = 0;     // cheap_length(blocks, channels)
  float threshold = 0.0f;      // leave when 1 - max P < threshold (0: never leaves here)
  float cost_fixed_units = 0.0f;
  float cost_units_per_pixel = 0.0f;
  float mean[kMaxStageFeatures] = {};
  float inv_scale[kMaxStageFeatures] = {};
  float weight[kMaxTerrainClasses * kMaxStageFeatures] = {};
  float bias[kMaxTerrainClasses] = {};
};

struct CascadeMeta {
  std::uint32_t channels = 1;
  std::int32_t class_count = 0;
  std::int32_t stage_count = 0;
  float final_cost_fixed_units = 300.0f;   // the texton stage's k-NN
  float final_cost_units_per_pixel = 1.0f;  // the texton stage's features
  CascadeStage stages[kMaxCheapStages];
};

// Exact byte size of a cascade file embedding a texton model of texton_bytes.
std::size_t cascade_file_bytes(const CascadeMeta& meta, std::size_t texton_bytes);
// Writes the cascade into out; returns the bytes written, 0 when it does not fit or meta is
// inconsistent (the texton image is copied as is, not validated here).
std::size_t serialise_cascade(const CascadeMeta& meta, const std::uint8_t* texton, std::size_t texton_bytes,
                              std::uint8_t* out, std::size_t capacity);
// Validates the cascade part of an image and decodes it into meta; texton/texton_bytes receive the
// embedded texton model (validated by TerrainClassifier::init). why (may be null): a message.
Status parse_cascade(const std::uint8_t* bytes, std::size_t n, CascadeMeta& meta, const std::uint8_t** texton,
                     std::size_t* texton_bytes, char* why, std::size_t why_len);
// True when the image starts with the cascade magic (a cascade rather than a plain texton model).
bool is_cascade_image(const std::uint8_t* bytes, std::size_t n);

// Cheap features of a patch, computed block by block into a caller-owned vector (no allocation).
class CheapFeatures {
 public:
  // gray: at least (w + 4) x (h + 4) bytes of the largest patch.
  void attach(std::uint8_t* gray, std::int32_t gray_capacity) {
    gray_ = gray;
    gray_capacity_ = gray_capacity;
  }
  // Starts a patch: the gray plane (padded by edge replication when smaller than 5 x 5).
  // InvalidArgument for an empty patch, 2-channel data or gray data with colour features;
  // CapacityExceeded when it does not fit the plane.
  Status begin(const ConstImageU8& patch, std::uint32_t channels);
  // Makes the vector hold exactly the blocks of `blocks` (computing those not yet computed) in
  // block order; returns its length.
  std::int32_t compute(std::uint32_t blocks);
  const float* vector() const { return vector_; }

 private:
  void mean_block(float* out) const;
  void hist_block(float* out) const;
  void texture_block(float* out) const;

  std::uint8_t* gray_ = nullptr;
  std::int32_t gray_capacity_ = 0;
  float vector_[kMaxStageFeatures] = {};
  float blocks_[3][kMaxStageFeatures] = {};
  std::uint32_t have_ = 0;
  ConstImageU8 patch_;
  std::uint32_t channels_ = 1;
  std::int32_t w_ = 0, h_ = 0, pad_ = 0;
};

// P(class | x) of one cheap stage (softmax of bias + W (x - mean) inv_scale) into out.
void stage_distribution(const CascadeStage& stage, std::int32_t class_count, const float* x, ClassDistribution& out);

class CascadeClassifier final : public PatchClassifier {
 public:
  CascadeClassifier() = default;

  // Validates the cascade, then initialises the texton stage from the embedded model (arena).
  Status init(InitArena& arena, const TerrainCapacities& caps, const std::uint8_t* model, std::size_t bytes,
              char* why = nullptr, std::size_t why_len = 0);
  Status init_from_file(InitArena& arena, const TerrainCapacities& caps, const char* path, char* why = nullptr,
                        std::size_t why_len = 0);
  // Upper bound of the arena init() takes (plus the file image with init_from_file).
  static std::size_t arena_bytes_max(const TerrainCapacities& caps, bool with_file);

  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override;
  // The same on an explicit band of the texton stage (ground evaluation: band 0 for patches
  // without a range). stop_after_stage >= 0: the answer of that cheap stage whatever its risk
  // (Table 5.1: each base classifier alone); -1 the cascade.
  Status classify_band(const ConstImageU8& patch, std::int32_t band, ClassDistribution& out,
                       std::int32_t stop_after_stage = -1);
  std::int32_t class_count() const override { return final_.class_count(); }
  const char* class_name(std::int32_t c) const override { return final_.class_name(c); }
  std::uint32_t last_cost_units() const override { return last_cost_units_; }
  void limit_next_cost_units(std::uint32_t units) override { cost_limit_units_ = units; }
  bool last_provisional() const override { return last_exit_stage_ >= 0 && last_exit_stage_ < meta_.stage_count; }
  // Patches whose texton stage was skipped because its expected cost did not fit the limit.
  std::uint64_t capped() const { return capped_; }
  // Expected units of the texton stage on a patch of `pixels` (what it has used so far a pixel).
  float texton_estimate_units(std::int32_t pixels) const;
  // Stage 0's cost (at least 1 unit): what any patch costs.
  std::uint32_t min_cost_units(std::int32_t pixels) const override;

  bool initialized() const { return initialized_; }
  const CascadeMeta& meta() const { return meta_; }
  TerrainClassifier& final_stage() { return final_; }
  // Stage the last patch left at (stage_count() = the texton stage), -1 before the first.
  std::int32_t last_exit_stage() const { return last_exit_stage_; }
  std::int32_t stage_count() const { return meta_.stage_count + 1; }
  std::uint64_t exits(std::int32_t stage) const { return stage >= 0 && stage <= kMaxCheapStages ? exits_[stage] : 0; }
  std::uint64_t rejected() const { return rejected_; }
  // Units a cheap stage s (or the texton stage, s = stage_count() - 1) costs on a patch of pixels.
  float stage_cost_units(std::int32_t stage, std::int32_t pixels) const;

 private:
  // The patch leaves at `stage` (its distribution already in the caller's output) having cost `cost`.
  Status leave_at(std::int32_t stage, float cost);

  CascadeMeta meta_;
  TerrainClassifier final_;
  CheapFeatures cheap_;
  std::uint64_t exits_[kMaxCheapStages + 1] = {};
  std::uint64_t rejected_ = 0;
  std::uint32_t last_cost_units_ = 0;
  std::uint32_t cost_limit_units_ = 0;  // for the next classify() only; 0 = none
  std::uint64_t capped_ = 0;
  // Upper envelope of the texton stage's counted units a pixel (its k-NN included; rises at once,
  // decays by 1/32 a patch), seeded from the model file's declared cost: the admission estimate
  // for the cost limit.
  float texton_units_per_pixel_ = 0.0f;
  std::int32_t last_exit_stage_ = -1;
  bool initialized_ = false;
};

}  // namespace slipnav::terrain
