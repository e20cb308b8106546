#include "components/terrain/TerrainCascade.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "platform/base/LeBytes.hpp"

namespace slipnav::terrain {
namespace {

void say(char* why, std::size_t len, const char* msg) {
  if (why != nullptr && len > 0) std::snprintf(why, len, "terrain cascade: %s", msg);
}

std::int32_t block_len(std::uint32_t block, std::uint32_t channels) {
  const bool colour = channels == 3;
  if (block == kBlockMean) return colour ? 4 : 2;
  if (block == kBlockHist) return colour ? kColourBins : kGrayHistBins;
  if (block == kBlockTexture) return 2 * kLbpBinsPerRadius + kGradBinsPerScale;
  return 0;
}

std::size_t stage_bytes(const CascadeMeta& meta, const CascadeStage& s) {
  const std::size_t len = static_cast<std::size_t>(s.length);
  return 5 * 4 + 2 * len * 4 + static_cast<std::size_t>(meta.class_count) * (len + 1) * 4;
}

// Stage costs are bounded (a patch of the largest size stays far inside u32 units).
constexpr float kMaxCostFixedUnits = 1.0e6f;
constexpr float kMaxCostUnitsPerPixel = 100.0f;
bool cost_ok(float v, float max) { return std::isfinite(v) && v >= 0.0f && v <= max; }
bool finite_nonneg(float v) { return cost_ok(v, kMaxCostFixedUnits); }

std::uint32_t to_units(float cost) {
  const float c = std::ceil(cost);
  return c >= 4.0e9f ? 4000000000u : static_cast<std::uint32_t>(c);
}

// Consistency of the stages (also used before serialising).
const char* check_meta(const CascadeMeta& m) {
  if (m.channels != 1 && m.channels != 3) return "channels must be 1 or 3";
  if (m.class_count < 2 || m.class_count > kMaxTerrainClasses) return "class count out of range";
  if (m.stage_count < 1 || m.stage_count > kMaxCheapStages) return "stage count out of range";
  if (!finite_nonneg(m.final_cost_fixed_units) || !cost_ok(m.final_cost_units_per_pixel, kMaxCostUnitsPerPixel)) {
    return "final stage cost not finite, non-negative and bounded";
  }
  std::uint32_t prev = 0;
  for (std::int32_t i = 0; i < m.stage_count; ++i) {
    const CascadeStage& s = m.stages[i];
    if (s.blocks == 0 || (s.blocks & ~kAllCheapBlocks) != 0 || (s.blocks & prev) != prev || s.blocks == prev) {
      return "stage blocks must be a growing set of known blocks";
    }
    prev = s.blocks;
    if (s.length != cheap_length(s.blocks, m.channels) || s.length > kMaxStageFeatures) {
      return "stage feature length does not match its blocks";
    }
    if (!(s.threshold >= 0.0f && s.threshold <= 1.0f)) return "stage threshold outside [0, 1]";
    if (!finite_nonneg(s.cost_fixed_units) || !cost_ok(s.cost_units_per_pixel, kMaxCostUnitsPerPixel)) {
      return "stage cost not finite, non-negative and bounded";
    }
    for (std::int32_t j = 0; j < s.length; ++j) {
      if (!std::isfinite(s.mean[j]) || !std::isfinite(s.inv_scale[j])) return "non-finite standardisation";
    }
    for (std::int32_t j = 0; j < s.length * m.class_count; ++j) {
      if (!std::isfinite(s.weight[j])) return "non-finite weight";
    }
    for (std::int32_t c = 0; c < m.class_count; ++c) {
      if (!std::isfinite(s.bias[c])) return "non-finite bias";
    }
  }
  return nullptr;
}

bool read_floats(ByteReader& r, float* out, std::int32_t n) {
  for (std::int32_t i = 0; i < n; ++i) {
    if (!r.f32(out[i])) return false;
  }
  return true;
}

// Decodes one stage; false when truncated or its sizes are out of range (checked before reading).
bool read_stage(ByteReader& r, std::int32_t class_count, CascadeStage& s) {
  std::uint32_t blocks = 0, length = 0;
  if (!r.u32(blocks) || !r.u32(length) || !r.f32(s.threshold) || !r.f32(s.cost_fixed_units) ||
      !r.f32(s.cost_units_per_pixel)) {
    return false;
  }
  if (length > static_cast<std::uint32_t>(kMaxStageFeatures)) return false;
  s.blocks = blocks;
  s.length = static_cast<std::int32_t>(length);
  return read_floats(r, s.mean, s.length) && read_floats(r, s.inv_scale, s.length) &&
         read_floats(r, s.weight, s.length * class_count) && read_floats(r, s.bias, class_count);
}

}  // namespace

std::int32_t cheap_length(std::uint32_t blocks, std::uint32_t channels) {
  std::int32_t n = 0;
  for (std::uint32_t b = kBlockMean; b <= kBlockTexture; b <<= 1) {
    if ((blocks & b) != 0) n += block_len(b, channels);
  }
  return n;
}

std::size_t cascade_file_bytes(const CascadeMeta& meta, std::size_t texton_bytes) {
  std::size_t n = kCascadeHeaderBytes + 3 * 4 + 2 * 4;
  for (std::int32_t i = 0; i < meta.stage_count && i < kMaxCheapStages; ++i) n += stage_bytes(meta, meta.stages[i]);
  n += 4 + (texton_bytes + 3) / 4 * 4;
  return n;
}

std::size_t serialise_cascade(const CascadeMeta& meta, const std::uint8_t* texton, std::size_t texton_bytes,
                              std::uint8_t* out, std::size_t capacity) {
  if (check_meta(meta) != nullptr || texton == nullptr || out == nullptr || texton_bytes > 0xFFFFFFF0u) return 0;
  const std::size_t total = cascade_file_bytes(meta, texton_bytes);
  if (total > capacity) return 0;
  ByteWriter w(out, capacity);
  w.bytes(kCascadeMagic, 4);
  w.u32(kCascadeVersion);
  w.u32(static_cast<std::uint32_t>(total - kCascadeHeaderBytes));
  w.u32(0);  // CRC, patched below
  w.u32(meta.channels);
  w.u32(static_cast<std::uint32_t>(meta.class_count));
  w.u32(static_cast<std::uint32_t>(meta.stage_count));
  w.f32(meta.final_cost_fixed_units);
  w.f32(meta.final_cost_units_per_pixel);
  for (std::int32_t i = 0; i < meta.stage_count; ++i) {
    const CascadeStage& s = meta.stages[i];
    w.u32(s.blocks);
    w.u32(static_cast<std::uint32_t>(s.length));
    w.f32(s.threshold);
    w.f32(s.cost_fixed_units);
    w.f32(s.cost_units_per_pixel);
    for (std::int32_t j = 0; j < s.length; ++j) w.f32(s.mean[j]);
    for (std::int32_t j = 0; j < s.length; ++j) w.f32(s.inv_scale[j]);
    for (std::int32_t j = 0; j < s.length * meta.class_count; ++j) w.f32(s.weight[j]);
    for (std::int32_t c = 0; c < meta.class_count; ++c) w.f32(s.bias[c]);
  }
  w.u32(static_cast<std::uint32_t>(texton_bytes));
  w.bytes(texton, texton_bytes);
  while (w.size() % 4 != 0) w.u8(0);
  if (w.overflow() || w.size() != total) return 0;
  w.patch_u32(12, crc32_ieee(out + kCascadeHeaderBytes, total - kCascadeHeaderBytes));
  return total;
}

bool is_cascade_image(const std::uint8_t* bytes, std::size_t n) {
  return bytes != nullptr && n >= 4 && std::memcmp(bytes, kCascadeMagic, 4) == 0;
}

Status parse_cascade(const std::uint8_t* bytes, std::size_t n, CascadeMeta& meta, const std::uint8_t** texton,
                     std::size_t* texton_bytes, char* why, std::size_t why_len) {
  if (bytes == nullptr || n < kCascadeHeaderBytes) {
    say(why, why_len, "truncated header");
    return Status::BadData;
  }
  ByteReader r(bytes, n);
  if (!is_cascade_image(bytes, n)) {
    say(why, why_len, "bad magic (not a cascade model)");
    return Status::BadData;
  }
  (void)r.skip(4);
  const std::uint32_t version = r.u32();
  const std::uint32_t payload = r.u32();
  const std::uint32_t crc = r.u32();
  if (version != kCascadeVersion) {
    say(why, why_len, "unsupported version");
    return Status::VersionMismatch;
  }
  if (payload != n - kCascadeHeaderBytes) {
    say(why, why_len, "payload size does not match the file size");
    return Status::BadData;
  }
  if (crc32_ieee(bytes + kCascadeHeaderBytes, payload) != crc) {
    say(why, why_len, "CRC mismatch (damaged file)");
    return Status::ChecksumMismatch;
  }
  CascadeMeta m;
  std::uint32_t channels = 0, classes = 0, stages = 0;
  if (!r.u32(channels) || !r.u32(classes) || !r.u32(stages) || !r.f32(m.final_cost_fixed_units) ||
      !r.f32(m.final_cost_units_per_pixel)) {
    say(why, why_len, "truncated payload");
    return Status::BadData;
  }
  if (classes < 2 || classes > static_cast<std::uint32_t>(kMaxTerrainClasses) || stages < 1 ||
      stages > static_cast<std::uint32_t>(kMaxCheapStages)) {
    say(why, why_len, "class or stage count out of range");
    return Status::BadData;
  }
  m.channels = channels;
  m.class_count = static_cast<std::int32_t>(classes);
  m.stage_count = static_cast<std::int32_t>(stages);
  for (std::int32_t i = 0; i < m.stage_count; ++i) {
    if (!read_stage(r, m.class_count, m.stages[i])) {
      say(why, why_len, "truncated or oversized stage");
      return Status::BadData;
    }
  }
  const char* bad = check_meta(m);
  if (bad != nullptr) {
    say(why, why_len, bad);
    return Status::BadData;
  }
  std::uint32_t tn = 0;
  if (!r.u32(tn) || tn > r.remaining()) {
    say(why, why_len, "truncated texton model");
    return Status::BadData;
  }
  const std::uint8_t* t = r.here();
  (void)r.skip(tn);
  const std::size_t pad = (4 - tn % 4) % 4;
  if (r.remaining() != pad) {
    say(why, why_len, "trailing bytes after the texton model");
    return Status::BadData;
  }
  for (std::size_t i = 0; i < pad; ++i) {
    if (r.u8() != 0) {
      say(why, why_len, "non-zero padding");
      return Status::BadData;
    }
  }
  meta = m;
  if (texton != nullptr) *texton = t;
  if (texton_bytes != nullptr) *texton_bytes = tn;
  return Status::Ok;
}

Status CheapFeatures::begin(const ConstImageU8& patch, std::uint32_t channels) {
  have_ = 0;
  if (!patch.valid() || (patch.channels != 1 && patch.channels != 3)) return Status::InvalidArgument;
  if (channels == 3 && patch.channels != 3) return Status::InvalidArgument;
  pad_ = (patch.width < kMinPatchSide || patch.height < kMinPatchSide) ? kNbhdHalf : 0;
  w_ = patch.width + 2 * pad_;
  h_ = patch.height + 2 * pad_;
  if (gray_ == nullptr || static_cast<std::int64_t>(w_) * h_ > gray_capacity_) return Status::CapacityExceeded;
  patch_ = patch;
  channels_ = channels;
  for (std::int32_t y = 0; y < h_; ++y) {
    std::int32_t sy = y - pad_;
    sy = sy < 0 ? 0 : (sy >= patch.height ? patch.height - 1 : sy);
    const std::uint8_t* src = patch.row(sy);
    std::uint8_t* g = gray_ + static_cast<std::int64_t>(y) * w_;
    for (std::int32_t x = 0; x < w_; ++x) {
      std::int32_t sx = x - pad_;
      sx = sx < 0 ? 0 : (sx >= patch.width ? patch.width - 1 : sx);
      const std::uint8_t* px = src + static_cast<std::int64_t>(sx) * patch.channels;
      g[x] = patch.channels == 3 ? gray_of_bgr(px[0], px[1], px[2]) : px[0];
    }
  }
  return Status::Ok;
}

void CheapFeatures::mean_block(float* out) const {
  double sum[3] = {0.0, 0.0, 0.0};
  double gsum = 0.0, gsum2 = 0.0;
  for (std::int32_t y = 0; y < patch_.height; ++y) {
    const std::uint8_t* src = patch_.row(y);
    const std::uint8_t* g = gray_ + static_cast<std::int64_t>(y + pad_) * w_ + pad_;
    for (std::int32_t x = 0; x < patch_.width; ++x) {
      if (channels_ == 3) {
        for (int c = 0; c < 3; ++c) sum[c] += src[3 * x + c];
      }
      gsum += g[x];
      gsum2 += static_cast<double>(g[x]) * g[x];
    }
  }
  const double n = static_cast<double>(patch_.width) * patch_.height;
  const double gmean = gsum / n;
  double var = gsum2 / n - gmean * gmean;
  var = var < 0.0 ? 0.0 : var;
  const float sd = static_cast<float>(std::sqrt(var) / 64.0);
  if (channels_ == 3) {
    for (int c = 0; c < 3; ++c) out[c] = static_cast<float>(sum[c] / n / 255.0);
    out[3] = sd;
  } else {
    out[0] = static_cast<float>(gmean / 255.0);
    out[1] = sd;
  }
}

void CheapFeatures::hist_block(float* out) const {
  const std::int32_t bins = block_len(kBlockHist, channels_);
  for (std::int32_t i = 0; i < bins; ++i) out[i] = 0.0f;
  for (std::int32_t y = 0; y < patch_.height; ++y) {
    const std::uint8_t* src = patch_.row(y);
    const std::uint8_t* g = gray_ + static_cast<std::int64_t>(y + pad_) * w_ + pad_;
    for (std::int32_t x = 0; x < patch_.width; ++x) {
      if (channels_ == 3) {
        out[((src[3 * x] >> 6) << 4) | ((src[3 * x + 1] >> 6) << 2) | (src[3 * x + 2] >> 6)] += 1.0f;
      } else {
        out[g[x] >> 4] += 1.0f;
      }
    }
  }
  const float inv = 1.0f / static_cast<float>(patch_.width * patch_.height);
  for (std::int32_t i = 0; i < bins; ++i) out[i] = std::sqrt(out[i] * inv);
}

void CheapFeatures::texture_block(float* out) const {
  const std::int32_t n = block_len(kBlockTexture, channels_);
  for (std::int32_t i = 0; i < n; ++i) out[i] = 0.0f;
  FeatureConfig cfg;
  cfg.lbp = 1;
  cfg.grad = 1;
  lbp_block(gray_, w_, h_, cfg, out);
  grad_block(gray_, w_, h_, cfg, out + lbp_bins(1));
  for (std::int32_t i = 0; i < n; ++i) out[i] = std::sqrt(out[i]);
}

std::int32_t CheapFeatures::compute(std::uint32_t blocks) {
  std::int32_t len = 0;
  std::int32_t slot = 0;
  for (std::uint32_t b = kBlockMean; b <= kBlockTexture; b <<= 1, ++slot) {
    if ((blocks & b) == 0) continue;
    if ((have_ & b) == 0) {
      if (b == kBlockMean) mean_block(blocks_[slot]);
      if (b == kBlockHist) hist_block(blocks_[slot]);
      if (b == kBlockTexture) texture_block(blocks_[slot]);
      have_ |= b;
    }
    const std::int32_t n = block_len(b, channels_);
    std::memcpy(vector_ + len, blocks_[slot], sizeof(float) * static_cast<std::size_t>(n));
    len += n;
  }
  return len;
}

void stage_distribution(const CascadeStage& stage, std::int32_t class_count, const float* x, ClassDistribution& out) {
  float z[kMaxTerrainClasses];
  float zmax = -1e30f;
  for (std::int32_t c = 0; c < class_count; ++c) {
    const float* wc = stage.weight + static_cast<std::ptrdiff_t>(c) * stage.length;
    float acc = stage.bias[c];
    for (std::int32_t j = 0; j < stage.length; ++j) acc += wc[j] * ((x[j] - stage.mean[j]) * stage.inv_scale[j]);
    z[c] = acc;
    zmax = acc > zmax ? acc : zmax;
  }
  float sum = 0.0f;
  for (std::int32_t c = 0; c < class_count; ++c) {
    z[c] = std::exp(z[c] - zmax);
    sum += z[c];
  }
  out = ClassDistribution{};
  out.class_count = class_count;
  for (std::int32_t c = 0; c < class_count; ++c) out.p[c] = z[c] / sum;
  finish_distribution(out);
}

std::size_t CascadeClassifier::arena_bytes_max(const TerrainCapacities& caps, bool with_file) {
  const std::size_t gray = static_cast<std::size_t>(caps.max_patch_width + 2 * kNbhdHalf) *
                           static_cast<std::size_t>(caps.max_patch_height + 2 * kNbhdHalf);
  return TerrainClassifier::arena_bytes_max(caps, with_file) + gray + 64;
}

Status CascadeClassifier::init(InitArena& arena, const TerrainCapacities& caps, const std::uint8_t* model,
                               std::size_t bytes, char* why, std::size_t why_len) {
  if (initialized_) return Status::AlreadyInitialized;
  CascadeMeta meta;
  const std::uint8_t* texton = nullptr;
  std::size_t texton_bytes = 0;
  const Status parsed = parse_cascade(model, bytes, meta, &texton, &texton_bytes, why, why_len);
  if (parsed != Status::Ok) return parsed;
  const Status inner = final_.init(arena, caps, texton, texton_bytes, why, why_len);
  if (inner != Status::Ok) return inner;
  const FeatureConfig& f = final_.meta().features;
  const std::uint32_t want_channels = (f.channels == 3 || f.colour != 0) ? 3u : 1u;
  if (final_.class_count() != meta.class_count || want_channels != meta.channels) {
    say(why, why_len, "texton model classes or channels do not match the cheap stages");
    return Status::BadData;
  }
  const std::int32_t gray = (caps.max_patch_width + 2 * kNbhdHalf) * (caps.max_patch_height + 2 * kNbhdHalf);
  std::uint8_t* plane = arena.take<std::uint8_t>(static_cast<std::size_t>(gray));
  if (plane == nullptr) {
    say(why, why_len, "init arena exhausted");
    return Status::CapacityExceeded;
  }
  cheap_.attach(plane, gray);
  meta_ = meta;
  // Seed of the texton stage's cost estimate a pixel: kTextonSeedFactor x its declared cost on a
  // 32 x 32 patch (what it counts is about 4x what it declares; the first patches must not
  // overdraw the cycle before anything was counted: a seed at 1x overran tick 55 of a replay).
  texton_units_per_pixel_ = kTextonSeedFactor *
                            (meta.final_cost_fixed_units + meta.final_cost_units_per_pixel * 1024.0f) /
                            static_cast<float>(1024 + kTextonFixedPixels);
  initialized_ = true;
  return Status::Ok;
}

Status CascadeClassifier::init_from_file(InitArena& arena, const TerrainCapacities& caps, const char* path, char* why,
                                         std::size_t why_len) {
  const std::uint8_t* image = nullptr;
  std::size_t bytes = 0;
  const Status read = read_model_image(arena, caps.max_model_bytes, path, &image, &bytes, why, why_len);
  if (read != Status::Ok) return read;
  return init(arena, caps, image, bytes, why, why_len);
}

float CascadeClassifier::stage_cost_units(std::int32_t stage, std::int32_t pixels) const {
  if (stage >= 0 && stage < meta_.stage_count) {
    const CascadeStage& s = meta_.stages[stage];
    // Stage 0 also pays the patch's setup (gray plane, padding, the feature vector's copies).
    const float setup = stage == 0 ? kSetupUnitsPerPixel * static_cast<float>(pixels) : 0.0f;
    return s.cost_fixed_units + s.cost_units_per_pixel * static_cast<float>(pixels) + setup;
  }
  return meta_.final_cost_fixed_units + meta_.final_cost_units_per_pixel * static_cast<float>(pixels);
}

Status CascadeClassifier::leave_at(std::int32_t stage, float cost) {
  last_cost_units_ = to_units(cost);
  last_exit_stage_ = stage;
  ++exits_[stage];
  return Status::Ok;
}

float CascadeClassifier::texton_estimate_units(std::int32_t pixels) const {
  return texton_units_per_pixel_ * static_cast<float>(pixels + kTextonFixedPixels);
}

std::uint32_t CascadeClassifier::min_cost_units(std::int32_t pixels) const {
  const std::uint32_t u = to_units(stage_cost_units(0, pixels));
  return u > 0 ? u : 1;
}

Status CascadeClassifier::classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) {
  return classify_band(patch, final_.band_of(range_m), out, -1);
}

Status CascadeClassifier::classify_band(const ConstImageU8& patch, std::int32_t band, ClassDistribution& out,
                                        std::int32_t stop_after_stage) {
  out = ClassDistribution{};
  last_cost_units_ = 0;
  if (!initialized_) return Status::NotInitialized;
  const Status begun = cheap_.begin(patch, meta_.channels);
  if (begun != Status::Ok) {
    ++rejected_;
    return begun;
  }
  const std::int32_t pixels = patch.width * patch.height;
  const std::uint32_t limit = cost_limit_units_;
  cost_limit_units_ = 0;  // one patch only
  float cost = 0.0f;
  for (std::int32_t s = 0; s < meta_.stage_count; ++s) {
    const CascadeStage& st = meta_.stages[s];
    // A later cheap stage that would not fit the limit: the stage before decides.
    if (s > 0 && limit > 0 && stop_after_stage < 0 && cost + stage_cost_units(s, pixels) > static_cast<float>(limit)) {
      ++capped_;
      return leave_at(s - 1, cost);
    }
    (void)cheap_.compute(st.blocks);
    cost += stage_cost_units(s, pixels);
    stage_distribution(st, meta_.class_count, cheap_.vector(), out);
    bool leave = stop_after_stage >= 0 ? s == stop_after_stage : (1.0f - out.confidence) < st.threshold;
    // The last cheap stage decides when the texton stage is not expected to fit the limit.
    if (!leave && s == meta_.stage_count - 1 && limit > 0 &&
        cost + texton_estimate_units(pixels) > static_cast<float>(limit)) {
      leave = true;
      ++capped_;
    }
    if (leave) return leave_at(s, cost);
  }
  const Status st = final_.classify_band(patch, band, out);
  if (st != Status::Ok) {
    ++rejected_;
    return st;
  }
  // Charged what the texton stage counted it did (honest), not its declared cost.
  const float texton = static_cast<float>(final_.counted_cost_units());
  cost += texton;
  // Upper envelope (up at once, down slowly): an under-estimate would overdraw the cycle.
  const float rate = texton / static_cast<float>(pixels + kTextonFixedPixels);
  texton_units_per_pixel_ = rate > texton_units_per_pixel_ ? rate : texton_units_per_pixel_ + (rate - texton_units_per_pixel_) / 32.0f;
  last_cost_units_ = to_units(cost);
  last_exit_stage_ = meta_.stage_count;
  ++exits_[meta_.stage_count];
  return Status::Ok;
}

}  // namespace slipnav::terrain
