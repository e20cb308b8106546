#include "components/terrain/TerrainClassifier.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace slipnav::terrain {
namespace {

void say(char* why, std::size_t len, const char* msg) {
  if (why != nullptr && len > 0) std::snprintf(why, len, "terrain classifier: %s", msg);
}

}  // namespace

std::size_t TerrainClassifier::arena_bytes(const TerrainCapacities& caps, const ModelMeta& meta) {
  const std::size_t pixels = static_cast<std::size_t>(caps.max_patch_width) * caps.max_patch_height;
  std::size_t n = 0;
  n += static_cast<std::size_t>(meta.texton_count) * meta.dim * sizeof(std::int16_t) + 64;
  n += (index_basis_doubles(meta.dim) + index_proj_doubles(meta.texton_count)) * sizeof(double) + 128;
  const std::size_t rows = static_cast<std::size_t>(meta.total_histograms());
  n += rows * meta.feature_length * sizeof(float) + 64;
  n += rows * sizeof(std::int32_t) + 64;
  n += scratch_plane_elems(static_cast<std::int32_t>(pixels)) * sizeof(std::int16_t) + 64;
  n += pixels + 64;
  n += static_cast<std::size_t>(meta.feature_length) * sizeof(float) + 64;
  return n + 256;
}

std::size_t TerrainClassifier::arena_bytes_max(const TerrainCapacities& caps, bool with_file) {
  ModelMeta worst;
  worst.features.channels = 3;
  worst.features.lbp = 2;
  worst.features.grad = 2;
  worst.features.colour = 1;
  worst.features.texton_count = static_cast<std::uint32_t>(caps.max_textons > 0 ? caps.max_textons : 0);
  worst.texton_count = caps.max_textons;
  worst.dim = worst.features.dim();
  worst.feature_length = worst.features.feature_length();
  worst.band_n[0] = static_cast<std::int32_t>(caps.max_train_histograms);
  return arena_bytes(caps, worst) + (with_file ? caps.max_model_bytes + 64 : 0);
}

Status TerrainClassifier::init(InitArena& arena, const TerrainCapacities& caps, const std::uint8_t* model,
                               std::size_t bytes, char* why, std::size_t why_len) {
  if (initialized_) return Status::AlreadyInitialized;
  if (caps.max_textons <= 0 || caps.max_train_histograms <= 0 || caps.max_patch_width < kMinPatchSide ||
      caps.max_patch_height < kMinPatchSide) {
    say(why, why_len, "capacities out of range");
    return Status::InvalidArgument;
  }
  ModelMeta meta;
  const Status parsed = parse_model(model, bytes, meta, nullptr, nullptr, nullptr, why, why_len);
  if (parsed != Status::Ok) return parsed;
  if (meta.texton_count > caps.max_textons) {
    say(why, why_len, "model has more textons than the configured max_textons");
    return Status::CapacityExceeded;
  }
  if (meta.total_histograms() > caps.max_train_histograms) {
    say(why, why_len, "model has more training histograms than the configured max_train_histograms");
    return Status::CapacityExceeded;
  }
  const std::int32_t pixels = caps.max_patch_width * caps.max_patch_height;
  const std::size_t rows = static_cast<std::size_t>(meta.total_histograms());
  textons_ = arena.take<std::int16_t>(static_cast<std::size_t>(meta.texton_count) * meta.dim);
  basis_ = arena.take<double>(index_basis_doubles(meta.dim));
  proj_ = arena.take<double>(index_proj_doubles(meta.texton_count));
  histograms_ = arena.take<float>(rows * static_cast<std::size_t>(meta.feature_length));
  labels_ = arena.take<std::int32_t>(rows);
  scratch_.plane = arena.take<std::int16_t>(scratch_plane_elems(pixels));
  scratch_.gray = arena.take<std::uint8_t>(static_cast<std::size_t>(pixels));
  scratch_.max_pixels = pixels;
  features_ = arena.take<float>(static_cast<std::size_t>(meta.feature_length));
  if (textons_ == nullptr || basis_ == nullptr || proj_ == nullptr || histograms_ == nullptr ||
      labels_ == nullptr || scratch_.plane == nullptr || scratch_.gray == nullptr || features_ == nullptr) {
    say(why, why_len, "init arena exhausted");
    return Status::CapacityExceeded;
  }
  const Status decoded = parse_model(model, bytes, meta, textons_, histograms_, labels_, why, why_len);
  if (decoded != Status::Ok) return decoded;
  meta_ = meta;
  build_texton_index(textons_, meta_.texton_count, meta_.dim, basis_, proj_, index_);
  std::int64_t off = 0;
  for (std::int32_t b = 0; b < kRangeBands; ++b) {
    band_offset_[b] = off;
    off += meta_.band_n[b];
  }
  for (std::int32_t b = 0; b < kRangeBands; ++b) {  // nearest non-empty band (nearer first on ties)
    std::int32_t src = -1;
    for (std::int32_t d = 0; d < kRangeBands && src < 0; ++d) {
      if (b - d >= 0 && meta_.band_n[b - d] > 0) {
        src = b - d;
      } else if (b + d < kRangeBands && meta_.band_n[b + d] > 0) {
        src = b + d;
      }
    }
    band_source_[b] = src;
  }
  max_w_ = caps.max_patch_width;
  max_h_ = caps.max_patch_height;
  initialized_ = true;
  return Status::Ok;
}

Status read_model_image(InitArena& arena, std::size_t max_bytes, const char* path, const std::uint8_t** image,
                        std::size_t* bytes, char* why, std::size_t why_len) {
  std::FILE* f = path != nullptr ? std::fopen(path, "rb") : nullptr;
  if (f == nullptr) {
    say(why, why_len, "cannot open the model file");
    return Status::IoError;
  }
  long size = -1;
  if (std::fseek(f, 0, SEEK_END) == 0) size = std::ftell(f);
  if (size < 0 || std::fseek(f, 0, SEEK_SET) != 0) {
    std::fclose(f);
    say(why, why_len, "cannot size the model file");
    return Status::IoError;
  }
  if (static_cast<std::size_t>(size) > max_bytes) {
    std::fclose(f);
    say(why, why_len, "model file larger than max_model_bytes");
    return Status::CapacityExceeded;
  }
  std::uint8_t* buf = arena.take<std::uint8_t>(static_cast<std::size_t>(size) + 1);
  if (buf == nullptr) {
    std::fclose(f);
    say(why, why_len, "init arena exhausted (model file)");
    return Status::CapacityExceeded;
  }
  const std::size_t got = std::fread(buf, 1, static_cast<std::size_t>(size), f);
  std::fclose(f);
  if (got != static_cast<std::size_t>(size)) {
    say(why, why_len, "short read of the model file");
    return Status::IoError;
  }
  *image = buf;
  *bytes = got;
  return Status::Ok;
}

Status TerrainClassifier::init_from_file(InitArena& arena, const TerrainCapacities& caps, const char* path,
                                         char* why, std::size_t why_len) {
  const std::uint8_t* image = nullptr;
  std::size_t bytes = 0;
  const Status read = read_model_image(arena, caps.max_model_bytes, path, &image, &bytes, why, why_len);
  if (read != Status::Ok) return read;
  return init(arena, caps, image, bytes, why, why_len);
}

const char* TerrainClassifier::class_name(std::int32_t c) const {
  if (c < 0 || c >= meta_.class_count) return "?";
  return meta_.class_names[c];
}

std::uint32_t TerrainClassifier::work_units(std::int32_t width, std::int32_t height, std::uint64_t evals,
                                           std::uint64_t knn_terms) const {
  // Instructions per counted operation (callgrind over a replay, docs/reliability.md "cost model"),
  // rounded up: a texton-search operation (one projection / lower-bound / distance term), a k-NN
  // chi-square term, and a patch pixel of the other feature blocks (planes, LBP, gradients, colour).
  constexpr std::uint64_t kInstrPerTextonOp = 8;   // measured 7.0
  constexpr std::uint64_t kInstrPerKnnTerm = 12;   // measured 11.1
  constexpr std::uint64_t kInstrPerPixel = 600;    // measured 537
  const std::uint64_t w = width > 0 ? static_cast<std::uint64_t>(width) : 0u;
  const std::uint64_t h = height > 0 ? static_cast<std::uint64_t>(height) : 0u;
  const std::uint64_t px = w * h;
  // Texton pixels: every pixel whose whole neighbourhood lies inside the patch.
  const std::uint64_t border = 2u * static_cast<std::uint64_t>(kNbhdHalf);
  const std::uint64_t tpx = (w > border ? w - border : 0u) * (h > border ? h - border : 0u);
  const std::uint64_t dim = static_cast<std::uint64_t>(meta_.features.dim());
  const std::uint64_t count = static_cast<std::uint64_t>(meta_.features.texton_count);
  const std::uint64_t tex = tpx * (kProjDims * (dim + count) + count + dim) + evals * dim;
  const std::uint64_t instr = kInstrPerTextonOp * tex + kInstrPerKnnTerm * knn_terms + kInstrPerPixel * px;
  const std::uint64_t units = instr / kPatchUnitInstructions + 1u;
  return units > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(units);
}

namespace {

// Texton pixels of a patch: those whose whole neighbourhood lies inside it.
std::uint64_t texton_pixels(std::int32_t width, std::int32_t height) {
  const std::int64_t border = 2 * kNbhdHalf;
  const std::int64_t w = width > border ? width - border : 0;
  const std::int64_t h = height > border ? height - border : 0;
  return static_cast<std::uint64_t>(w * h);
}

}  // namespace

std::uint32_t TerrainClassifier::estimate_cost_units(std::int32_t pixels, float range_m) const {
  if (!initialized_ || pixels <= 0) return 0;
  std::int32_t side = static_cast<std::int32_t>(std::sqrt(static_cast<double>(pixels)));
  if ((side + 1) * (side + 1) <= pixels) ++side;  // sqrt rounded down on a perfect square
  const std::int32_t band = meta_.band_of(range_m);
  const std::int32_t src = band >= 0 && band < kRangeBands ? band_source_[band] : -1;
  if (src < 0) return 0;
  const double tpx = static_cast<double>(texton_pixels(side, side));
  const double per_px = evals_seen_ >= kEnvelopeWarmupPatches ? evals_per_texton_px_max_
                                                               : static_cast<double>(meta_.features.texton_count);
  const std::uint64_t evals = static_cast<std::uint64_t>(std::ceil(per_px * tpx));
  const std::uint64_t full_knn = static_cast<std::uint64_t>(meta_.band_n[src]) *
                                 static_cast<std::uint64_t>(meta_.feature_length > 0 ? meta_.feature_length : 0);
  const std::uint64_t terms = knn_seen_[src] >= kEnvelopeWarmupPatches ? knn_terms_max_[src] : full_knn;
  return work_units(side, side, evals, terms);
}

void TerrainClassifier::update_envelopes(const ConstImageU8& patch, std::int32_t src, std::uint64_t evals,
                                         std::uint64_t terms) {
  const std::uint64_t tpx = texton_pixels(patch.width, patch.height);
  if (tpx > 0) {
    const double per_px = static_cast<double>(evals) / static_cast<double>(tpx);
    if (per_px > evals_per_texton_px_max_) evals_per_texton_px_max_ = per_px;
    if (evals_seen_ < kEnvelopeWarmupPatches) ++evals_seen_;
  }
  if (terms > knn_terms_max_[src]) knn_terms_max_[src] = terms;
  if (knn_seen_[src] < kEnvelopeWarmupPatches) ++knn_seen_[src];
}

Status TerrainClassifier::classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) {
  return classify_band(patch, meta_.band_of(range_m), out, SearchMode::Fast);
}

Status TerrainClassifier::classify_band(const ConstImageU8& patch, std::int32_t band, ClassDistribution& out,
                                        SearchMode mode) {
  out = ClassDistribution{};
  last_work_units_ = 0;
  if (!initialized_) return Status::NotInitialized;
  if (band < 0 || band >= kRangeBands || !patch.valid() || patch.width > max_w_ || patch.height > max_h_) {
    ++rejected_;
    return Status::InvalidArgument;
  }
  const std::uint64_t evals_before = distance_evals_;
  const Status fs = compute_features(patch, meta_.features, index_, scratch_, features_, mode, &distance_evals_);
  if (fs != Status::Ok) {
    ++rejected_;
    return fs;
  }
  const std::int32_t src = band_source_[band];
  KnnResult knn;
  const Status ks = knn_vote(features_, histograms_ + band_offset_[src] * meta_.feature_length,
                             labels_ + band_offset_[src], meta_.band_n[src], meta_.feature_length,
                             meta_.class_count, static_cast<std::int32_t>(meta_.knn_k), knn, mode == SearchMode::Fast);
  const std::uint64_t terms = knn.elements > 0 ? static_cast<std::uint64_t>(knn.elements) : 0u;
  const std::uint64_t evals = distance_evals_ - evals_before;
  last_work_units_ = work_units(patch.width, patch.height, evals, terms);
  knn_terms_ += terms;
  if (mode == SearchMode::Fast && src >= 0) update_envelopes(patch, src, evals, terms);
  if (ks != Status::Ok) {
    ++rejected_;
    return ks;
  }
  const float alpha = meta_.vote_alpha;
  const float denom = static_cast<float>(knn.k_used) + alpha * static_cast<float>(meta_.class_count);
  out.class_count = meta_.class_count;
  std::int32_t top = 0;
  for (std::int32_t c = 0; c < meta_.class_count; ++c) {
    out.p[c] = (static_cast<float>(knn.votes[c]) + alpha) / denom;
    if (knn.votes[c] > top) top = knn.votes[c];
  }
  // Winner: most votes; among tied classes the one holding the nearest neighbour, else lowest index.
  std::int32_t best = kNoClass;
  if (knn.votes[knn.nearest_class] == top) {
    best = knn.nearest_class;
  } else {
    for (std::int32_t c = 0; c < meta_.class_count && best == kNoClass; ++c) {
      if (knn.votes[c] == top) best = c;
    }
  }
  out.best = best;
  out.confidence = out.p[best];
  ++classified_;
  return Status::Ok;
}

void finish_distribution(ClassDistribution& d) {
  d.best = kNoClass;
  d.confidence = 0.0f;
  for (std::int32_t c = 0; c < d.class_count && c < kMaxTerrainClasses; ++c) {
    if (d.best == kNoClass || d.p[c] > d.confidence) {
      d.best = c;
      d.confidence = d.p[c];
    }
  }
}

Status neighbourhood_vote(const ClassDistribution* in, std::int32_t width, std::int32_t height, std::int32_t radius,
                          float centre_weight, ClassDistribution* out) {
  if (in == nullptr || out == nullptr || in == out || width <= 0 || height <= 0 || radius < 0 || radius > 16 ||
      !(centre_weight >= 0.0f)) {
    return Status::InvalidArgument;
  }
  for (std::int32_t y = 0; y < height; ++y) {
    for (std::int32_t x = 0; x < width; ++x) {
      const ClassDistribution& c = in[y * width + x];
      ClassDistribution& o = out[y * width + x];
      o = ClassDistribution{};
      if (!c.valid()) continue;
      o.class_count = c.class_count;
      float wsum = 0.0f;
      for (std::int32_t dy = -radius; dy <= radius; ++dy) {
        const std::int32_t yy = y + dy;
        if (yy < 0 || yy >= height) continue;
        for (std::int32_t dx = -radius; dx <= radius; ++dx) {
          const std::int32_t xx = x + dx;
          if (xx < 0 || xx >= width) continue;
          const ClassDistribution& n = in[yy * width + xx];
          if (!n.valid() || n.class_count != c.class_count) continue;
          const float w = (dx == 0 && dy == 0) ? centre_weight : 1.0f;
          for (std::int32_t k = 0; k < c.class_count; ++k) o.p[k] += w * n.p[k];
          wsum += w;
        }
      }
      if (wsum <= 0.0f) {
        o = c;
        continue;
      }
      for (std::int32_t k = 0; k < c.class_count; ++k) o.p[k] /= wsum;
      finish_distribution(o);
    }
  }
  return Status::Ok;
}

}  // namespace slipnav::terrain
