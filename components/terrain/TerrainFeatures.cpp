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
// Patches narrower than the 5x5 neighbourhood (the map-cell index cuts far cells as small as 4 px)
// are padded by edge replication to (w + 4) x (h + 4), so every original pixel is a texton centre.
// plane_w/plane_h receive the plane size.
Status prepare_planes(const ConstImageU8& patch, const FeatureConfig& cfg, FeatureScratch& scratch,
                      std::int32_t& plane_w, std::int32_t& plane_h) {
  if (!patch.valid() || (patch.channels != 1 && patch.channels != 3)) return Status::InvalidArgument;
  const std::int32_t pad = (patch.width < kMinPatchSide || patch.height < kMinPatchSide) ? kNbhdHalf : 0;
  const std::int32_t w = patch.width + 2 * pad;
  const std::int32_t h = patch.height + 2 * pad;
  const std::int64_t pixels = static_cast<std::int64_t>(w) * h;
  if (pixels > scratch.max_pixels || scratch.plane == nullptr || scratch.gray == nullptr) {
    return Status::CapacityExceeded;
  }
  if (cfg.channels == 3 && patch.channels != 3) return Status::InvalidArgument;
  if (cfg.colour != 0 && patch.channels != 3) return Status::InvalidArgument;
  plane_w = w;
  plane_h = h;
  const std::int32_t ch = static_cast<std::int32_t>(cfg.channels);
  double sum = 0.0;
  double sum2 = 0.0;
  for (std::int32_t y = 0; y < h; ++y) {
    std::int32_t sy = y - pad;
    sy = sy < 0 ? 0 : (sy >= patch.height ? patch.height - 1 : sy);
    const std::uint8_t* src_row = patch.row(sy);
    std::uint8_t* g = scratch.gray + static_cast<std::int64_t>(y) * w;
    std::int16_t* q = scratch.plane + static_cast<std::int64_t>(y) * w * ch;
    for (std::int32_t x = 0; x < w; ++x) {
      std::int32_t sx = x - pad;
      sx = sx < 0 ? 0 : (sx >= patch.width ? patch.width - 1 : sx);
      const std::uint8_t* px = src_row + static_cast<std::int64_t>(sx) * patch.channels;
      if (patch.channels == 3) {
        g[x] = gray_of_bgr(px[0], px[1], px[2]);
      } else {
        g[x] = px[0];
      }
      if (ch == 1) {
        q[x] = g[x];
        sum += g[x];
        sum2 += static_cast<double>(g[x]) * g[x];
      } else {
        for (std::int32_t c = 0; c < 3; ++c) {
          const std::uint8_t v = px[c];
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

void build_texton_index(const std::int16_t* textons, std::int32_t count, std::int32_t dim, double* basis, double* proj,
                        TextonIndex& out) {
  // 1-D DCT-II on 5 samples; 2-D products for the luminance directions.
  const double pi = 3.14159265358979323846;
  double b1[3][kNbhd];
  for (int u = 0; u < 3; ++u) {
    const double a = u == 0 ? std::sqrt(1.0 / kNbhd) : std::sqrt(2.0 / kNbhd);
    for (int i = 0; i < kNbhd; ++i) b1[u][i] = a * std::cos(pi * (2 * i + 1) * u / (2.0 * kNbhd));
  }
  static constexpr int kUv[8][2] = {{0, 0}, {0, 1}, {1, 0}, {1, 1}, {0, 2}, {2, 0}, {1, 2}, {2, 1}};
  const std::int32_t ch = dim / (kNbhd * kNbhd);
  const int luminance_dirs = ch == 3 ? 6 : 8;
  for (int k = 0; k < kProjDims; ++k) {
    for (int y = 0; y < kNbhd; ++y) {
      for (int x = 0; x < kNbhd; ++x) {
        for (int c = 0; c < ch; ++c) {
          double v = 0.0;
          if (k < luminance_dirs) {
            v = b1[kUv[k][0]][y] * b1[kUv[k][1]][x] * (ch == 3 ? std::sqrt(1.0 / 3.0) : 1.0);
          } else if (k == 6) {  // blue - red mean
            v = b1[0][y] * b1[0][x] * (c == 0 ? std::sqrt(0.5) : (c == 2 ? -std::sqrt(0.5) : 0.0));
          } else {  // (blue + red) - 2 green mean
            v = b1[0][y] * b1[0][x] * (c == 1 ? -2.0 / std::sqrt(6.0) : 1.0 / std::sqrt(6.0));
          }
          basis[static_cast<std::size_t>(k) * dim + (y * kNbhd + x) * ch + c] = v;
        }
      }
    }
  }
  for (std::int32_t t = 0; t < count; ++t) {  // direction-major: proj[k * count + t]
    const std::int16_t* tv = textons + static_cast<std::int64_t>(t) * dim;
    for (int k = 0; k < kProjDims; ++k) {
      const double* b = basis + static_cast<std::size_t>(k) * dim;
      double acc = 0.0;
      for (std::int32_t j = 0; j < dim; ++j) acc += b[j] * static_cast<double>(tv[j]);
      proj[static_cast<std::size_t>(k) * count + t] = acc;
    }
  }
  out.textons = textons;
  out.basis = basis;
  out.proj = proj;
  out.count = count;
  out.dim = dim;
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
  if (count > kMaxTextons) return nearest_texton_naive(x, index.textons, count, dim);
  // Projections and bounds in double: their rounding error (about 1e-9 here) is far below the 0.5
  // margin, so with integer distances a skipped texton is certainly farther than the best.
  double px[kProjDims];
  for (int k = 0; k < kProjDims; ++k) {
    const double* b = index.basis + static_cast<std::size_t>(k) * dim;
    double acc = 0.0;
    for (std::int32_t j = 0; j < dim; ++j) acc += b[j] * static_cast<double>(x[j]);
    px[k] = acc;
  }
  std::int32_t best = -1;
  std::int32_t best_d = std::numeric_limits<std::int32_t>::max();
  std::uint64_t evals = 0;
  if (seed >= 0 && seed < count) {
    best = seed;
    best_d = texton_distance(x, index.textons + static_cast<std::int64_t>(seed) * dim, dim);
    ++evals;
  }
  // Lower bounds of every texton at once (vectorises across textons).
  double lb[kMaxTextons];
  const std::int32_t n = count;
  for (std::int32_t id = 0; id < n; ++id) lb[id] = 0.0;
  for (int k = 0; k < kProjDims; ++k) {
    const double* pk = index.proj + static_cast<std::size_t>(k) * count;
    const double xk = px[k];
    for (std::int32_t id = 0; id < n; ++id) {
      const double e = xk - pk[id];
      lb[id] += e * e;
    }
  }
  const std::int32_t chunk = dim >= 25 ? 25 : dim;
  double bound = static_cast<double>(best_d) + 0.5;
  for (std::int32_t id = 0; id < n; ++id) {
    // Lower bound |P(x - t)|^2 <= |x - t|^2 (P orthonormal); skipped only when the integer distance
    // is certainly greater than the best, so ties are never lost.
    if (lb[id] > bound || id == seed) continue;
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
      bound = static_cast<double>(best_d) + 0.5;
    }
  }
  if (distance_evals != nullptr) *distance_evals += evals;
  return best;
}

std::int32_t extract_texton_vectors(const ConstImageU8& patch, const FeatureConfig& cfg, FeatureScratch& scratch,
                                    std::int16_t* out, std::int32_t max_vectors) {
  std::int32_t pw = 0;
  std::int32_t ph = 0;
  if (prepare_planes(patch, cfg, scratch, pw, ph) != Status::Ok) return -1;
  const std::int32_t dim = cfg.dim();
  const std::int32_t ch = static_cast<std::int32_t>(cfg.channels);
  std::int32_t n = 0;
  for (std::int32_t y = kNbhdHalf; y < ph - kNbhdHalf; ++y) {
    for (std::int32_t x = kNbhdHalf; x < pw - kNbhdHalf; ++x) {
      if (n >= max_vectors) return n;
      gather(scratch.plane, pw, ch, x, y, out + static_cast<std::int64_t>(n) * dim);
      ++n;
    }
  }
  return n;
}

// The LBP block (riu2 codes at radii 1, 2 and optionally 4) of the grey patch g (w x h), into next.
void lbp_block(const std::uint8_t* g, std::int32_t w, std::int32_t h, const FeatureConfig& cfg, float* next) {
  // Ring order (counter-clockwise from east); radius r samples the square ring at r (corners at
  // r, r). Radius 4 reads are clamped to the patch (edge replication).
  static constexpr std::int32_t kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
  static constexpr std::int32_t kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};
  const bool r4 = cfg.lbp >= 2;
  float total = 0.0f;
  for (std::int32_t y = kNbhdHalf; y < h - kNbhdHalf; ++y) {
    for (std::int32_t x = kNbhdHalf; x < w - kNbhdHalf; ++x) {
      const std::int32_t c = g[y * w + x];
      unsigned b1 = 0;
      unsigned b2 = 0;
      unsigned b4 = 0;
      for (int i = 0; i < 8; ++i) {
        if (g[(y + kDy[i]) * w + x + kDx[i]] >= c) b1 |= 1u << i;
        if (g[(y + 2 * kDy[i]) * w + x + 2 * kDx[i]] >= c) b2 |= 1u << i;
        if (r4) {
          std::int32_t yy = y + 4 * kDy[i];
          std::int32_t xx = x + 4 * kDx[i];
          yy = yy < 0 ? 0 : (yy >= h ? h - 1 : yy);
          xx = xx < 0 ? 0 : (xx >= w ? w - 1 : xx);
          if (g[yy * w + xx] >= c) b4 |= 1u << i;
        }
      }
      next[riu2(b1)] += 1.0f;
      next[kLbpBinsPerRadius + riu2(b2)] += 1.0f;
      if (r4) next[2 * kLbpBinsPerRadius + riu2(b4)] += 1.0f;
      total += 1.0f;
    }
  }
  const int radii = lbp_bins(cfg.lbp) / kLbpBinsPerRadius;  // exact: 10 bins per LBP radius
  normalise_block(next, lbp_bins(cfg.lbp), total * static_cast<float>(radii), cfg.w_lbp);
}

// The gradient block (magnitude relative to the mean grey level, steps 1 and optionally 2), into next.
void grad_block(const std::uint8_t* g, std::int32_t w, std::int32_t h, const FeatureConfig& cfg, float* next) {
  double sum = 0.0;
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(w) * h; ++i) sum += g[i];
  const float mean = static_cast<float>(sum / (static_cast<double>(w) * h)) + 1.0f;
  static constexpr float kEdges[kGradBinsPerScale - 1] = {0.02f, 0.04f, 0.08f, 0.16f, 0.32f, 0.64f, 1.28f};
  float total = 0.0f;
  for (std::int32_t y = 1; y < h - 1; ++y) {
    for (std::int32_t x = 1; x < w - 1; ++x) {
      const std::int32_t gx = g[y * w + x + 1] - g[y * w + x - 1];
      const std::int32_t gy = g[(y + 1) * w + x] - g[(y - 1) * w + x];
      const float r = static_cast<float>((gx < 0 ? -gx : gx) + (gy < 0 ? -gy : gy)) / mean;
      int bin = 0;
      while (bin < kGradBinsPerScale - 1 && r >= kEdges[bin]) ++bin;
      next[bin] += 1.0f;
      if (cfg.grad >= 2) {  // step 2, clamped; edges doubled (twice the baseline)
        const std::int32_t xl = x >= 2 ? x - 2 : 0;
        const std::int32_t xr = x + 2 < w ? x + 2 : w - 1;
        const std::int32_t yu = y >= 2 ? y - 2 : 0;
        const std::int32_t yd = y + 2 < h ? y + 2 : h - 1;
        const std::int32_t gx2 = g[y * w + xr] - g[y * w + xl];
        const std::int32_t gy2 = g[yd * w + x] - g[yu * w + x];
        const float r2 = 0.5f * static_cast<float>((gx2 < 0 ? -gx2 : gx2) + (gy2 < 0 ? -gy2 : gy2)) / mean;
        int bin2 = 0;
        while (bin2 < kGradBinsPerScale - 1 && r2 >= kEdges[bin2]) ++bin2;
        next[kGradBinsPerScale + bin2] += 1.0f;
      }
      total += 1.0f;
    }
  }
  normalise_block(next, grad_bins(cfg.grad), total * static_cast<float>(cfg.grad), cfg.w_grad);
}

Status compute_features(const ConstImageU8& patch, const FeatureConfig& cfg, const TextonIndex& index,
                        FeatureScratch& scratch, float* features, SearchMode mode, std::uint64_t* distance_evals) {
  if (!cfg.valid() || index.count != static_cast<std::int32_t>(cfg.texton_count) || index.dim != cfg.dim() ||
      features == nullptr) {
    return Status::InvalidArgument;
  }
  std::int32_t w = 0;
  std::int32_t h = 0;
  const Status prepared = prepare_planes(patch, cfg, scratch, w, h);
  if (prepared != Status::Ok) return prepared;
  const std::int32_t len = cfg.feature_length();
  for (std::int32_t i = 0; i < len; ++i) features[i] = 0.0f;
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
    lbp_block(g, w, h, cfg, next);
    next += lbp_bins(cfg.lbp);
  }
  if (cfg.grad != 0) {
    grad_block(g, w, h, cfg, next);
    next += grad_bins(cfg.grad);
  }
  if (cfg.colour != 0) {
    float total = 0.0f;
    for (std::int32_t y = 0; y < patch.height; ++y) {
      const std::uint8_t* src = patch.row(y);
      for (std::int32_t x = 0; x < patch.width; ++x) {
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
                std::int32_t len, std::int32_t class_count, std::int32_t k, KnnResult& out, bool early_termination) {
  out = KnnResult{};
  if (query == nullptr || database == nullptr || labels == nullptr || n <= 0 || len <= 0 || k <= 0 ||
      k > kMaxK || class_count <= 0 || class_count > 8) {
    return Status::InvalidArgument;
  }
  float best_d[kMaxK];
  std::int32_t best_i[kMaxK];
  const std::int32_t kk = k < n ? k : n;
  std::int32_t filled = 0;
  constexpr std::int32_t kChunk = 16;
  for (std::int32_t i = 0; i < n; ++i) {
    const float* row = database + static_cast<std::int64_t>(i) * len;
    float d = 0.0f;
    if (filled < kk || !early_termination) {
      d = chi_square(query, row, len);
      out.elements += len;
    } else {
      // Partial-distance search: the terms are non-negative and float addition is monotone, so
      // once the partial sum reaches the k-th best this row cannot enter (it needs d < k-th best).
      // Rows that complete are summed in the same order as chi_square(): identical distances.
      const float limit = best_d[kk - 1];
      std::int32_t j = 0;
      while (j < len && d < limit) {
        const std::int32_t end = j + kChunk < len ? j + kChunk : len;
        for (; j < end; ++j) {
          const float s = query[j] + row[j];
          if (s > 0.0f) {
            const float e = query[j] - row[j];
            d += e * e / s;
          }
        }
      }
      out.elements += j;
      if (!(d < limit)) continue;
    }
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
