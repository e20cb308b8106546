#include "components/terrain/TerrainModel.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "platform/base/LeBytes.hpp"

namespace slipnav::terrain {
namespace {

using Writer = ByteWriter;  // the one little-endian codec of model files (platform/base/LeBytes.hpp)
using Reader = ByteReader;

void say(char* why, std::size_t len, const char* msg) {
  if (why != nullptr && len > 0) std::snprintf(why, len, "terrain model: %s", msg);
}

std::size_t texton_bytes_padded(std::int64_t count, std::int64_t dim) {
  return static_cast<std::size_t>((count * dim * 2 + 3) / 4 * 4);
}

bool finite_nonneg(float v) { return std::isfinite(v) && v >= 0.0f; }

}  // namespace

std::size_t model_file_bytes(const ModelMeta& meta) {
  std::size_t n = kModelHeaderBytes;
  n += 5 * 4 + 4 * 4 + 2 * 4 + 3 * 4 + 4 * 4;  // feature config, knn, camera, band limits
  n += 4 + static_cast<std::size_t>(meta.class_count) * kClassNameBytes;
  n += 8 + texton_bytes_padded(meta.texton_count, meta.dim);
  n += 4 + 4;
  for (std::int32_t b = 0; b < kRangeBands; ++b) {
    n += 4 + static_cast<std::size_t>(meta.band_n[b]) * (4 + 4 * static_cast<std::size_t>(meta.feature_length));
  }
  return n;
}

std::size_t serialise_model(const ModelMeta& meta, const std::int16_t* textons, const float* histograms,
                            const std::int32_t* labels, std::uint8_t* out, std::size_t capacity) {
  if (!meta.features.valid() || meta.class_count <= 0 || meta.class_count > kMaxTerrainClasses ||
      meta.texton_count != static_cast<std::int32_t>(meta.features.texton_count) ||
      meta.dim != meta.features.dim() || meta.feature_length != meta.features.feature_length() ||
      meta.band_count != kRangeBands || textons == nullptr || out == nullptr) {
    return 0;
  }
  const std::size_t total = model_file_bytes(meta);
  if (total > capacity) return 0;
  Writer w(out, capacity);
  w.bytes(kModelMagic, 4);
  w.u32(kModelVersion);
  w.u32(static_cast<std::uint32_t>(total - kModelHeaderBytes));
  w.u32(0);  // CRC, patched below
  const FeatureConfig& f = meta.features;
  w.u32(f.channels);
  w.u32(static_cast<std::uint32_t>(f.normalise));
  w.u32(f.lbp);
  w.u32(f.grad);
  w.u32(f.colour);
  w.f32(f.w_texton);
  w.f32(f.w_lbp);
  w.f32(f.w_grad);
  w.f32(f.w_colour);
  w.u32(meta.knn_k);
  w.f32(meta.vote_alpha);
  w.f32(meta.focal_px);
  w.f32(meta.cell_m);
  w.f32(meta.native_range_m);
  for (float b : meta.band_upper_m) w.f32(b);
  w.u32(static_cast<std::uint32_t>(meta.class_count));
  for (std::int32_t c = 0; c < meta.class_count; ++c) {
    char name[kClassNameBytes] = {};
    std::strncpy(name, meta.class_names[c], kClassNameBytes - 1);
    w.bytes(name, kClassNameBytes);
  }
  w.u32(static_cast<std::uint32_t>(meta.texton_count));
  w.u32(static_cast<std::uint32_t>(meta.dim));
  const std::int64_t tv = static_cast<std::int64_t>(meta.texton_count) * meta.dim;
  for (std::int64_t i = 0; i < tv; ++i) w.u16(static_cast<std::uint16_t>(textons[i]));
  if (tv % 2 != 0) w.u16(0);
  w.u32(static_cast<std::uint32_t>(meta.feature_length));
  w.u32(static_cast<std::uint32_t>(meta.band_count));
  std::int64_t row = 0;
  for (std::int32_t b = 0; b < kRangeBands; ++b) {
    w.u32(static_cast<std::uint32_t>(meta.band_n[b]));
    for (std::int32_t i = 0; i < meta.band_n[b]; ++i, ++row) {
      if (labels == nullptr || histograms == nullptr) return 0;
      w.u32(static_cast<std::uint32_t>(labels[row]));
      const float* h = histograms + row * meta.feature_length;
      for (std::int32_t j = 0; j < meta.feature_length; ++j) w.f32(h[j]);
    }
  }
  if (w.overflow() || w.size() != total) return 0;
  const std::uint32_t crc = crc32_ieee(out + kModelHeaderBytes, total - kModelHeaderBytes);
  Writer patch(out + 12, 4);
  patch.u32(crc);
  return total;
}

namespace {

// Magic, version, payload size and CRC of the 16-byte header; body/payload: what follows it.
Status check_header(const std::uint8_t* bytes, std::size_t n, const std::uint8_t*& body, std::uint32_t& payload,
                    char* why, std::size_t why_len) {
  if (bytes == nullptr || n < kModelHeaderBytes) {
    say(why, why_len, "file too short for the header (truncated or empty)");
    return Status::BadData;
  }
  if (std::memcmp(bytes, kModelMagic, 4) != 0) {
    say(why, why_len, "bad magic (not a slipnav terrain model, expected \"SNTX\")");
    return Status::BadData;
  }
  Reader h(bytes + 4, 12);
  std::uint32_t version = 0;
  std::uint32_t crc = 0;
  (void)h.u32(version);
  (void)h.u32(payload);
  (void)h.u32(crc);
  if (version != kModelVersion) {
    char msg[96];
    std::snprintf(msg, sizeof msg, "unsupported version %u (this build reads version %u)", version, kModelVersion);
    say(why, why_len, msg);
    return Status::VersionMismatch;
  }
  if (static_cast<std::uint64_t>(payload) != n - kModelHeaderBytes) {
    char msg[128];
    std::snprintf(msg, sizeof msg, "size mismatch: header says %u payload bytes, file has %zu (truncated?)", payload,
                  n - kModelHeaderBytes);
    say(why, why_len, msg);
    return Status::BadData;
  }
  body = bytes + kModelHeaderBytes;
  if (crc32_ieee(body, payload) != crc) {
    say(why, why_len, "checksum mismatch (file damaged)");
    return Status::ChecksumMismatch;
  }
  return Status::Ok;
}

// Feature configuration, k-NN and range-band parameters, class names, dictionary header; every
// value range-checked against this build's limits.
Status read_metadata(Reader& r, ModelMeta& m, char* why, std::size_t why_len) {
  FeatureConfig& f = m.features;
  std::uint32_t u = 0;
  bool okr = true;
  okr = okr && r.u32(f.channels);
  okr = okr && r.u32(u);
  f.normalise = static_cast<Normalise>(u);
  okr = okr && r.u32(f.lbp) && r.u32(f.grad) && r.u32(f.colour);
  okr = okr && r.f32(f.w_texton) && r.f32(f.w_lbp) && r.f32(f.w_grad) && r.f32(f.w_colour);
  okr = okr && r.u32(m.knn_k) && r.f32(m.vote_alpha);
  okr = okr && r.f32(m.focal_px) && r.f32(m.cell_m) && r.f32(m.native_range_m);
  for (float& b : m.band_upper_m) okr = okr && r.f32(b);
  okr = okr && r.u32(u);
  if (!okr) {
    say(why, why_len, "truncated metadata");
    return Status::BadData;
  }
  if (u == 0 || u > static_cast<std::uint32_t>(kMaxTerrainClasses)) {
    say(why, why_len, "class count out of range (1..8)");
    return Status::BadData;
  }
  m.class_count = static_cast<std::int32_t>(u);
  for (std::int32_t c = 0; c < m.class_count; ++c) {
    if (r.remaining() < static_cast<std::size_t>(kClassNameBytes)) {
      say(why, why_len, "truncated class names");
      return Status::BadData;
    }
    std::memcpy(m.class_names[c], r.here(), kClassNameBytes);
    m.class_names[c][kClassNameBytes - 1] = '\0';
    (void)r.skip(kClassNameBytes);
  }
  std::uint32_t tc = 0;
  std::uint32_t dim = 0;
  if (!r.u32(tc) || !r.u32(dim)) {
    say(why, why_len, "truncated dictionary header");
    return Status::BadData;
  }
  f.texton_count = tc;
  if (!f.valid() || !finite_nonneg(f.w_texton) || !finite_nonneg(f.w_lbp) || !finite_nonneg(f.w_grad) ||
      !finite_nonneg(f.w_colour)) {
    say(why, why_len, "invalid feature configuration");
    return Status::BadData;
  }
  if (tc > static_cast<std::uint32_t>(kMaxModelTextons) || dim != static_cast<std::uint32_t>(f.dim())) {
    say(why, why_len, "dictionary size or dimension inconsistent with the feature configuration");
    return Status::BadData;
  }
  if (m.knn_k == 0 || m.knn_k > static_cast<std::uint32_t>(kMaxK) || !finite_nonneg(m.vote_alpha)) {
    say(why, why_len, "k-NN parameters out of range");
    return Status::BadData;
  }
  for (std::int32_t b = 0; b < kRangeBands - 1; ++b) {
    if (!std::isfinite(m.band_upper_m[b]) || (b > 0 && !(m.band_upper_m[b] > m.band_upper_m[b - 1]))) {
      say(why, why_len, "band limits not increasing");
      return Status::BadData;
    }
  }
  m.texton_count = static_cast<std::int32_t>(tc);
  m.dim = static_cast<std::int32_t>(dim);
  return Status::Ok;
}

// The k-NN database: per range band, its row count then (label, feature vector) rows; decoded
// into labels / histograms when given, every value checked. Nothing may follow it.
Status read_database(Reader& r, ModelMeta& m, std::int32_t* labels, float* histograms, char* why, std::size_t why_len) {
  const FeatureConfig& f = m.features;
  std::uint32_t flen = 0;
  std::uint32_t bands = 0;
  if (!r.u32(flen) || !r.u32(bands)) {
    say(why, why_len, "truncated database header");
    return Status::BadData;
  }
  if (flen != static_cast<std::uint32_t>(f.feature_length()) || bands != static_cast<std::uint32_t>(kRangeBands)) {
    say(why, why_len, "feature length or band count inconsistent");
    return Status::BadData;
  }
  m.feature_length = static_cast<std::int32_t>(flen);
  m.band_count = kRangeBands;
  // First walk: band sizes and labels (bounds checked), decoding when outputs are given.
  std::int64_t row = 0;
  bool any = false;
  for (std::int32_t b = 0; b < kRangeBands; ++b) {
    std::uint32_t nb = 0;
    if (!r.u32(nb)) {
      say(why, why_len, "truncated database");
      return Status::BadData;
    }
    const std::uint64_t row_bytes = 4 + 4ull * flen;
    if (static_cast<std::uint64_t>(nb) * row_bytes > r.remaining()) {
      say(why, why_len, "truncated database rows");
      return Status::BadData;
    }
    m.band_n[b] = static_cast<std::int32_t>(nb);
    any = any || nb > 0;
    for (std::uint32_t i = 0; i < nb; ++i, ++row) {
      std::uint32_t label = 0;
      (void)r.u32(label);
      if (label >= static_cast<std::uint32_t>(m.class_count)) {
        say(why, why_len, "database label out of range");
        return Status::BadData;
      }
      if (labels != nullptr) labels[row] = static_cast<std::int32_t>(label);
      for (std::uint32_t j = 0; j < flen; ++j) {
        float v = 0.0f;
        (void)r.f32(v);
        if (!finite_nonneg(v)) {
          say(why, why_len, "database holds a non-finite or negative value");
          return Status::BadData;
        }
        if (histograms != nullptr) histograms[row * flen + j] = v;
      }
    }
  }
  if (!any) {
    say(why, why_len, "empty database");
    return Status::BadData;
  }
  if (r.remaining() != 0) {
    say(why, why_len, "trailing bytes after the database");
    return Status::BadData;
  }
  return Status::Ok;
}

// The dictionary (int16, little-endian) into textons (when given), each value within the quantiser's
// clamp. Checked on the metadata pass too (found by fuzz_terrain_model): a file the first pass
// accepts must decode, or the caller sizes its arrays for a model it cannot load.
Status decode_textons(const std::uint8_t* tp, std::size_t tbytes, const ModelMeta& m, std::int16_t* textons, char* why,
                      std::size_t why_len) {
  Reader tr(tp, tbytes);
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(m.texton_count) * m.dim; ++i) {
    std::uint16_t v = 0;
    (void)tr.u16(v);
    const std::int16_t s = static_cast<std::int16_t>(v);
    if (s > kQuantClamp || s < -kQuantClamp) {
      say(why, why_len, "texton value out of range");
      return Status::BadData;
    }
    if (textons != nullptr) textons[i] = s;
  }
  return Status::Ok;
}

}  // namespace

Status parse_model(const std::uint8_t* bytes, std::size_t n, ModelMeta& meta, std::int16_t* textons,
                   float* histograms, std::int32_t* labels, char* why, std::size_t why_len) {
  const std::uint8_t* body = nullptr;
  std::uint32_t payload = 0;
  Status st = check_header(bytes, n, body, payload, why, why_len);
  if (st != Status::Ok) return st;
  Reader r(body, payload);
  ModelMeta m;
  st = read_metadata(r, m, why, why_len);
  if (st != Status::Ok) return st;
  const std::size_t tbytes = texton_bytes_padded(m.texton_count, m.dim);
  if (r.remaining() < tbytes) {
    say(why, why_len, "truncated dictionary");
    return Status::BadData;
  }
  const std::uint8_t* tp = r.here();
  (void)r.skip(tbytes);
  st = read_database(r, m, labels, histograms, why, why_len);
  if (st != Status::Ok) return st;
  st = decode_textons(tp, tbytes, m, textons, why, why_len);
  if (st != Status::Ok) return st;
  meta = m;
  if (why != nullptr && why_len > 0) why[0] = '\0';
  return Status::Ok;
}

}  // namespace slipnav::terrain
