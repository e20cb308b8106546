#pragma once
// The terrain model file: what train-terrain writes and the rover loads at init.
//
// Format (version 1). Every multi-byte field is little-endian, written and read byte by byte with
// shifts, so the file is identical and readable on any host byte order (tested on s390x).
//   offset 0   4 bytes  magic "SNTX"
//   offset 4   u32      version (1)
//   offset 8   u32      payload byte count
//   offset 12  u32      CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320) of the payload
//   offset 16  payload:
//     u32 channels, u32 normalise, u32 lbp, u32 grad, u32 colour
//     f32 w_texton, w_lbp, w_grad, w_colour
//     u32 knn_k, f32 vote_alpha
//     f32 focal_px, cell_m, native_range_m            (camera used to emulate far bands)
//     f32 band_upper_m[4]                             (band limits, default 2, 3, 4, 5 m)
//     u32 class_count, then class_count x 32-byte NUL-padded names
//     u32 texton_count, u32 dim, texton_count x dim i16 (padded to 4 bytes)
//     u32 feature_length
//     u32 band_count (5), then per band: u32 n, n x (u32 class, feature_length x f32)
// f32 are IEEE-754 bit patterns stored as u32. A damaged, truncated, wrong-version or inconsistent
// file is refused with a Status and a message naming the problem.
#include <cstddef>
#include <cstdint>

#include "components/interfaces/Terrain.hpp"
#include "components/terrain/TerrainFeatures.hpp"
#include "platform/base/LeBytes.hpp"
#include "platform/base/Status.hpp"

namespace slipnav::terrain {

constexpr std::uint8_t kModelMagic[4] = {'S', 'N', 'T', 'X'};
constexpr std::uint32_t kModelVersion = 1;
constexpr std::size_t kModelHeaderBytes = 16;
constexpr int kClassNameBytes = 32;
constexpr std::int32_t kMaxModelTextons = kMaxTextons;

// The file is protected by crc32_ieee (platform/base/LeBytes.hpp), the LWPR model file's CRC too.

struct ModelMeta {
  FeatureConfig features;
  std::uint32_t knn_k = 7;
  float vote_alpha = 0.5f;  // vote smoothing: p = (votes + alpha) / (k + C alpha)
  float focal_px = 400.0f;
  float cell_m = 0.2f;
  float native_range_m = 2.5f;
  float band_upper_m[kRangeBands - 1] = {2.0f, 3.0f, 4.0f, 5.0f};
  std::int32_t class_count = 0;
  char class_names[kMaxTerrainClasses][kClassNameBytes] = {};
  std::int32_t texton_count = 0;
  std::int32_t dim = 0;
  std::int32_t feature_length = 0;
  std::int32_t band_count = kRangeBands;
  std::int32_t band_n[kRangeBands] = {};

  std::int64_t total_histograms() const {
    std::int64_t n = 0;
    for (std::int32_t b = 0; b < kRangeBands; ++b) n += band_n[b];
    return n;
  }
  // The band of a range under this model's limits (NaN or negative: the farthest band).
  std::int32_t band_of(float range_m) const {
    if (!(range_m >= 0.0f)) return kRangeBands - 1;
    for (std::int32_t b = 0; b < kRangeBands - 1; ++b) {
      if (range_m < band_upper_m[b]) return b;
    }
    return kRangeBands - 1;
  }
};

// Exact byte size of a serialised model with this metadata.
std::size_t model_file_bytes(const ModelMeta& meta);

// Writes the model into out (capacity bytes). Returns the bytes written, 0 when it does not fit or
// the metadata is inconsistent. textons: texton_count x dim; histograms/labels: the bands' rows in
// order (band 0 first), total_histograms() rows of feature_length.
std::size_t serialise_model(const ModelMeta& meta, const std::int16_t* textons, const float* histograms,
                            const std::int32_t* labels, std::uint8_t* out, std::size_t capacity);

// Parses and validates a model image. With null outputs only the metadata is filled (first pass);
// with outputs sized from it the arrays are decoded. why (may be null) receives a message.
Status parse_model(const std::uint8_t* bytes, std::size_t n, ModelMeta& meta, std::int16_t* textons,
                   float* histograms, std::int32_t* labels, char* why, std::size_t why_len);

}  // namespace slipnav::terrain
