#include "components/terrain/TerrainFeatures.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace slipnav::terrain {
namespace {

inline std::int32_t clamp_q(float v) {
  const float r = std::floor(v + 0.5f);
  if (r > static_cast<float>(kQuantClamp)) return kQuantClamp;
  if (r < -static_cast<float>(kQuantClamp)) return -kQuantClamp;
  return static_cast<std::int32_t>(r);
}

// riu2 code of 8 ring bits (bit i = neighbour i >= centre): number of ones when the circular
// pattern has at most 2 transitions, else 9.
inline int riu2(unsigned bits) {
  const unsigned rot = ((bits >> 1) | (bits << 7)) & 0xFFu;
  const int transitions = __builtin_popcount((bits ^ rot) & 0xFFu);
  return transitions <= 2 ? __builtin_popcount(bits) : 9;
}

// Gathers the dim-vector of the neighbourhood centred at (x, y) of a quantised plane.
inline void gather(const std::int16_t* plane, std::int32_t width, std::int32_t channels, std::int32_t x,
                   std::int32_t y, std::int16_t* v) {
  const std::int32_t row_len = kNbhd * channels;
  for (std::int32_t dy = -kNbhdHalf; dy <= kNbhdHalf; ++dy) {
    const std::int16_t* src = plane + (static_cast<std::int64_t>(y + dy) * width + (x - kNbhdHalf)) * channels;
    std::memcpy(v, src, sizeof(std::int16_t) * static_cast<std::size_t>(row_len));
    v += row_len;
  }
}

// Prepares the gray plane and the quantised texton plane of a patch.
Status prepare_planes(const ConstImageU8& patch, const FeatureConfig& cfg, FeatureScratch& scratch) {
  if (!patch.valid() || (patch.channels != 1 && patch.channels != 3)) return Status::InvalidArgument;
  if (patch.width < kMinPatchSide || patch.height < kMinPatchSide) return Status::InvalidArgument;
  const std::int64_t pixels = static_cast<std::int64_t>(patch.width) * patch.height;
  if (pixels > scratch.max_pixels || scratch.plane == nullptr || scratch.gray == nullptr) {
    return Status::CapacityExceeded;
  }
  if (cfg.channels == 3 && patch.channels != 3) return Status::InvalidArgument;
  if (cfg.colour != 0 && patch.channels != 3) return Status::InvalidArgument;
  const std::int32_t w = patch.width;
  const std::int32_t h = patch.height;
  const std::int32_t ch = static_cast<std::int32_t>(cfg.channels);
  double sum = 0.0;
  double sum2 = 0.0;
  for (std::int32_t y = 0; y < h; ++y) {
    const std::uint8_t* src = patch.row(y);
    std::uint8_t* g = scratch.gray + static_cast<std::int64_t>(y) * w;
    std::int16_t* q = scratch.plane + static_cast<std::int64_t>(y) * w * ch;
    for (std::int32_t x = 0; x < w; ++x) {
      if (patch.channels == 3) {
        g[x] = gray_of_bgr(src[3 * x], src[3 * x + 1], src[3 * x + 2]);
      } else {
        g[x] = src[x];
      }
      if (ch == 1) {
        q[x] = g[x];
        sum += g[x];
        sum2 += static_cast<double>(g[x]) * g[x];
      } else {
        for (std::int32_t c = 0; c < 3; ++c) {
          const std::uint8_t v = src[3 * x + c];
          q[3 * x + c] = v;
          sum += v;
          sum2 += static_cast<double>(v) * v;
        }
      }
    }
  }
  if (cfg.normalise == Normalise::PatchMeanStd) {
    const double n = static_cast<double>(pixels) * ch;
    const double mean = sum / n;
    double var = sum2 / n - mean * mean;
    if (var < 0.0) var = 0.0;
    double sd = std::sqrt(var);
    if (sd < 1.0) sd = 1.0;  // flat patch: do not blow quantisation noise up
    const float scale = static_cast<float>(kQuantScale / sd);
    const float meanf = static_cast<float>(mean);
    const std::int64_t total = pixels * ch;
    for (std::int64_t i = 0; i < total; ++i) {
      scratch.plane[i] = static_cast<std::int16_t>(clamp_q((static_cast<float>(scratch.plane[i]) - meanf) * scale));
    }
  }
  return Status::Ok;
}

void normalise_block(float* block, std::int32_t n, float total, float weight) {
  const float s = total > 0.0f ? weight / total : 0.0f;
  for (std::int32_t i = 0; i < n; ++i) block[i] *= s;
}

}  // namespace

void build_texton_index(const std::int16_t* textons, std::int32_t count, std::int32_t dim, float* sorted_norm,
                        std::int32_t* sorted_id) {
  for (std::int32_t i = 0; i < count; ++i) {
    std::int64_t n2 = 0;
    const std::int16_t* t = textons + static_cast<std::int64_t>(i) * dim;
    for (std::int32_t j = 0; j < dim; ++j) n2 += static_cast<std::int64_t>(t[j]) * t[j];
    const float n = std::sqrt(static_cast<float>(n2));
    std::int32_t k = i;
    while (k > 0 && sorted_norm[k - 1] > n) {
      sorted_norm[k] = sorted_norm[k - 1];
      sorted_id[k] = sorted_id[k - 1];
      --k;
    }
    sorted_norm[k] = n;
    sorted_id[k] = i;
  }
}

std::int32_t texton_distance(const std::int16_t* a, const std::int16_t* b, std::int32_t dim) {
  std::int32_t d = 0;
  for (std::int32_t j = 0; j < dim; ++j) {
    const std::int32_t e = static_cast<std::int32_t>(a[j]) - b[j];
    d += e * e;
  }
  return d;
}

std::int32_t nearest_texton_naive(const std::int16_t* x, const std::int16_t* textons, std::int32_t count,
                                  std::int32_t dim) {
  std::int32_t best = -1;
  std::int32_t best_d = std::numeric_limits<std::int32_t>::max();
  for (std::int32_t k = 0; k < count; ++k) {
    const std::int32_t d = texton_distance(x, textons + static_cast<std::int64_t>(k) * dim, dim);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

std::int32_t nearest_texton_fast(const std::int16_t* x, const TextonIndex& index, std::int32_t seed,
                                 std::uint64_t* distance_evals) {
  const std::int32_t dim = index.dim;
  const std::int32_t count = index.count;
  std::int64_t xn2 = 0;
  for (std::int32_t j = 0; j < dim; ++j) xn2 += static_cast<std::int64_t>(x[j]) * x[j];
  const float xn = std::sqrt(static_cast<float>(xn2));
  std::int32_t best = -1;
  std::int32_t best_d = std::numeric_limits<std::int32_t>::max();
  std::uint64_t evals = 0;
  if (seed >= 0 && seed < count) {
    best = seed;
    best_d = texton_distance(x, index.textons + static_cast<std::int64_t>(seed) * dim, dim);
    ++evals;
  }
  // First sorted position with norm >= |x|.
  std::int32_t lo_b = 0;
  std::int32_t hi_b = count;
  while (lo_b < hi_b) {
    const std::int32_t mid = (lo_b + hi_b) / 2;
    if (index.sorted_norm[mid] < xn) {
      lo_b = mid + 1;
    } else {
      hi_b = mid;
    }
  }
  std::int32_t hi = lo_b;
  std::int32_t lo = lo_b - 1;
  const float inf = std::numeric_limits<float>::infinity();
  const std::int32_t chunk = dim >= 25 ? dim / 5 : dim;
  while (lo >= 0 || hi < count) {
    const float dl = lo >= 0 ? xn - index.sorted_norm[lo] : inf;
    const float dh = hi < count ? index.sorted_norm[hi] - xn : inf;
    const bool take_lo = dl <= dh;
    const float gap = take_lo ? dl : dh;
    // Lower bound (|x| - |t|)^2 <= |x - t|^2, with a margin covering float rounding: a texton is only
    // skipped when its true distance is certainly greater than the best, so ties are never lost.
    if (gap * gap > static_cast<float>(best_d) * 1.0001f + 1.0f) break;  // every farther norm is worse
    const std::int32_t id = take_lo ? index.sorted_id[lo--] : index.sorted_id[hi++];
    if (id == seed) continue;
    const std::int16_t* t = index.textons + static_cast<std::int64_t>(id) * dim;
    std::int32_t d = 0;
    std::int32_t j = 0;
    bool abandoned = false;
    while (j < dim) {
      const std::int32_t end = j + chunk < dim ? j + chunk : dim;
      for (; j < end; ++j) {
        const std::int32_t e = static_cast<std::int32_t>(x[j]) - t[j];
        d += e * e;
      }
      if (d > best_d) {
        abandoned = true;
        break;
      }
    }
    ++evals;
    if (abandoned) continue;
    if (d < best_d || (d == best_d && id < best)) {
      best_d = d;
      best = id;
    }
  }
  if (distance_evals != nullptr) *distance_evals += evals;
  return best;
}

std::int32_t extract_texton_vectors(const ConstImageU8& patch, const FeatureConfig& cfg, FeatureScratch& scratch,
                                    std::int16_t* out, std::int32_t max_vectors) {
  if (prepare_planes(patch, cfg, scratch) != Status::Ok) return -1;
  const std::int32_t dim = cfg.dim();
  const std::int32_t ch = static_cast<std::int32_t>(cfg.channels);
  std::int32_t n = 0;
  for (std::int32_t y = kNbhdHalf; y < patch.height - kNbhdHalf; ++y) {
    for (std::int32_t x = kNbhdHalf; x < patch.width - kNbhdHalf; ++x) {
      if (n >= max_vectors) return n;
      gather(scratch.plane, patch.width, ch, x, y, out + static_cast<std::int64_t>(n) * dim);
      ++n;
    }
  }
  return n;
}

Status compute_features(const ConstImageU8& patch, const FeatureConfig& cfg, const TextonIndex& index,
                        FeatureScratch& scratch, float* features, SearchMode mode, std::uint64_t* distance_evals) {
  if (!cfg.valid() || index.count != static_cast<std::int32_t>(cfg.texton_count) || index.dim != cfg.dim() ||
      features == nullptr) {
    return Status::InvalidArgument;
  }
  const Status prepared = prepare_planes(patch, cfg, scratch);
  if (prepared != Status::Ok) return prepared;
  const std::int32_t len = cfg.feature_length();
  for (std::int32_t i = 0; i < len; ++i) features[i] = 0.0f;
  const std::int32_t w = patch.width;
  const std::int32_t h = patch.height;
  const std::int32_t ch = static_cast<std::int32_t>(cfg.channels);
  const std::int32_t dim = cfg.dim();

  // Textons.
  float* tex = features;
  std::int16_t v[kMaxTextonDim];
  std::int32_t row_seed = -1;
  float valid_pixels = 0.0f;
  for (std::int32_t y = kNbhdHalf; y < h - kNbhdHalf; ++y) {
    std::int32_t seed = row_seed;
    for (std::int32_t x = kNbhdHalf; x < w - kNbhdHalf; ++x) {
      gather(scratch.plane, w, ch, x, y, v);
      const std::int32_t t = mode == SearchMode::Fast ? nearest_texton_fast(v, index, seed, distance_evals)
                                                      : nearest_texton_naive(v, index.textons, index.count, dim);
      if (mode == SearchMode::Naive && distance_evals != nullptr) *distance_evals += static_cast<std::uint64_t>(index.count);
      if (x == kNbhdHalf) row_seed = t;
      seed = t;
      tex[t] += 1.0f;
      valid_pixels += 1.0f;
    }
  }
  normalise_block(tex, static_cast<std::int32_t>(cfg.texton_count), valid_pixels, cfg.w_texton);
  float* next = features + cfg.texton_count;

  const std::uint8_t* g = scratch.gray;
  if (cfg.lbp != 0) {
    // Ring order (counter-clockwise from east) for radius 1 and 2 (square ring, corners at 2,2).
    static constexpr std::int32_t kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
    static constexpr std::int32_t kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};
    float total = 0.0f;
    for (std::int32_t y = kNbhdHalf; y < h - kNbhdHalf; ++y) {
      for (std::int32_t x = kNbhdHalf; x < w - kNbhdHalf; ++x) {
        const std::int32_t c = g[y * w + x];
        unsigned b1 = 0;
        unsigned b2 = 0;
        for (int i = 0; i < 8; ++i) {
          if (g[(y + kDy[i]) * w + x + kDx[i]] >= c) b1 |= 1u << i;
          if (g[(y + 2 * kDy[i]) * w + x + 2 * kDx[i]] >= c) b2 |= 1u << i;
        }
        next[riu2(b1)] += 1.0f;
        next[10 + riu2(b2)] += 1.0f;
        total += 1.0f;
      }
    }
    normalise_block(next, kLbpBins, total, cfg.w_lbp);
    next += kLbpBins;
  }
  if (cfg.grad != 0) {
    double sum = 0.0;
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(w) * h; ++i) sum += g[i];
    const float mean = static_cast<float>(sum / (static_cast<double>(w) * h)) + 1.0f;
    static constexpr float kEdges[kGradBins - 1] = {0.02f, 0.04f, 0.08f, 0.16f, 0.32f, 0.64f, 1.28f};
    float total = 0.0f;
    for (std::int32_t y = 1; y < h - 1; ++y) {
      for (std::int32_t x = 1; x < w - 1; ++x) {
        const std::int32_t gx = g[y * w + x + 1] - g[y * w + x - 1];
        const std::int32_t gy = g[(y + 1) * w + x] - g[(y - 1) * w + x];
        const float r = static_cast<float>((gx < 0 ? -gx : gx) + (gy < 0 ? -gy : gy)) / mean;
        int bin = 0;
        while (bin < kGradBins - 1 && r >= kEdges[bin]) ++bin;
        next[bin] += 1.0f;
        total += 1.0f;
      }
    }
    normalise_block(next, kGradBins, total, cfg.w_grad);
    next += kGradBins;
  }
  if (cfg.colour != 0) {
    float total = 0.0f;
    for (std::int32_t y = 0; y < h; ++y) {
      const std::uint8_t* src = patch.row(y);
      for (std::int32_t x = 0; x < w; ++x) {
        const int bin = ((src[3 * x] >> 6) << 4) | ((src[3 * x + 1] >> 6) << 2) | (src[3 * x + 2] >> 6);
        next[bin] += 1.0f;
        total += 1.0f;
      }
    }
    normalise_block(next, kColourBins, total, cfg.w_colour);
  }
  return Status::Ok;
}

float chi_square(const float* a, const float* b, std::int32_t n) {
  float d = 0.0f;
  for (std::int32_t i = 0; i < n; ++i) {
    const float s = a[i] + b[i];
    if (s > 0.0f) {
      const float e = a[i] - b[i];
      d += e * e / s;
    }
  }
  return d;
}

Status knn_vote(const float* query, const float* database, const std::int32_t* labels, std::int32_t n,
                std::int32_t len, std::int32_t class_count, std::int32_t k, KnnResult& out) {
  out = KnnResult{};
  if (query == nullptr || database == nullptr || labels == nullptr || n <= 0 || len <= 0 || k <= 0 ||
      k > kMaxK || class_count <= 0 || class_count > 8) {
    return Status::InvalidArgument;
  }
  float best_d[kMaxK];
  std::int32_t best_i[kMaxK];
  const std::int32_t kk = k < n ? k : n;
  std::int32_t filled = 0;
  for (std::int32_t i = 0; i < n; ++i) {
    const float d = chi_square(query, database + static_cast<std::int64_t>(i) * len, len);
    if (filled == kk && !(d < best_d[kk - 1])) continue;
    std::int32_t pos = filled < kk ? filled++ : kk - 1;
    while (pos > 0 && best_d[pos - 1] > d) {
      best_d[pos] = best_d[pos - 1];
      best_i[pos] = best_i[pos - 1];
      --pos;
    }
    best_d[pos] = d;
    best_i[pos] = i;
  }
  for (std::int32_t j = 0; j < filled; ++j) {
    const std::int32_t c = labels[best_i[j]];
    if (c < 0 || c >= class_count) return Status::BadData;
    ++out.votes[c];
  }
  out.k_used = filled;
  out.nearest_class = labels[best_i[0]];
  return Status::Ok;
}

}  // namespace slipnav::terrain
