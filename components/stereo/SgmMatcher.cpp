// SgmMatcher: census + 5-path semi-global matching over fixed row buffers. See SgmMatcher.hpp.
#include "components/stereo/SgmMatcher.hpp"

#include <cstring>

#include "platform/base/Assert.hpp"

// Row kernels are inlined into a default and an AVX2 clone (x86); 32-byte vectors by value in
// inline helpers would otherwise draw the "ABI changes with AVX" note.
#pragma GCC diagnostic ignored "-Wpsabi"
#define SLIPNAV_STEREO_INLINE inline __attribute__((always_inline))

namespace slipnav {
namespace {

// GCC/Clang generic vectors of int16 lanes: 8 lanes (one SSE2 or NEON register, plain scalar code
// where the target has no vector unit) and, in the AVX2 clone of the row kernel that x86 CPUs
// with AVX2 take (chosen once at init), 16 lanes. Both give bit-identical results.
typedef std::int16_t v8s __attribute__((vector_size(16)));   // SSE2 / NEON / scalar
typedef std::int16_t v16s __attribute__((vector_size(32)));  // AVX2 clone only
template <typename V>
constexpr int lanes() {
  return static_cast<int>(sizeof(V) / sizeof(std::int16_t));
}

template <typename V>
SLIPNAV_STEREO_INLINE V ld(const std::int16_t* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <typename V>
SLIPNAV_STEREO_INLINE void st(std::int16_t* p, V v) { std::memcpy(p, &v, sizeof v); }
template <typename V>
SLIPNAV_STEREO_INLINE V splat(int s) {
  return V{} + static_cast<std::int16_t>(s);
}
template <typename V>
SLIPNAV_STEREO_INLINE V lane_index() {
  V v{};
  for (int i = 0; i < lanes<V>(); ++i) v[i] = static_cast<std::int16_t>(i);
  return v;
}
template <typename V>
SLIPNAV_STEREO_INLINE V vmin(V a, V b) {
  return a < b ? a : b;
}
// Horizontal minimum by halving shuffles (log2(lanes) steps). __builtin_shufflevector (GCC >= 12 and
// clang) rather than GCC's __builtin_shuffle, so clang-tidy can parse this file.
SLIPNAV_STEREO_INLINE std::int16_t hmin_v(v8s v) {
  v = vmin<v8s>(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3));
  v = vmin<v8s>(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 2, 3, 0, 1));
  v = vmin<v8s>(v, __builtin_shufflevector(v, v, 1, 0, 1, 0, 1, 0, 1, 0));
  return v[0];
}
SLIPNAV_STEREO_INLINE std::int16_t hmin_v(v16s v) {
  v = vmin<v16s>(v, __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7));
  v = vmin<v16s>(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 2, 3));
  v = vmin<v16s>(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1));
  v = vmin<v16s>(v, __builtin_shufflevector(v, v, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0));
  return v[0];
}
template <typename V>
SLIPNAV_STEREO_INLINE std::int16_t hmin(V v) {
  return hmin_v(v);
}

constexpr std::int16_t kBig = 0x3FFF;      // pad value of path arrays (never the minimum)
constexpr std::int16_t kSumMax = 0x7FFF;   // masked lanes in the winner search
constexpr std::int16_t kNoCost = 64;       // cost of a disparity that does not exist (d > x)
constexpr int kCensusBits = 62;            // 9x7 window without its centre
constexpr int kHalfW = 4, kHalfH = 3;

inline std::int32_t round16(std::int32_t d) { return (d + 15) / 16 * 16; }

// Four paths in one sweep over the disparities (the forward pass): s[d] = sum of the four lo[k][d].
template <typename V>
SLIPNAV_STEREO_INLINE void path_step4(const std::int16_t* c, const std::int16_t* const lp[4], std::int16_t* const lo[4],
                                      std::int16_t* s, std::int32_t dp, const std::int16_t mp[4], std::int16_t p1,
                                      const std::int16_t p2k[4], std::int16_t mins_out[4]) {
  const V p1v = splat<V>(p1);
  V mpv[4], mp2v[4], mins[4];
  for (int k = 0; k < 4; ++k) {
    mpv[k] = splat<V>(mp[k]);
    mp2v[k] = splat<V>(mp[k] + p2k[k]);
    mins[k] = splat<V>(kBig);
  }
  for (std::int32_t d = 0; d < dp; d += lanes<V>()) {
    const V cv = ld<V>(c + d);
    V acc = splat<V>(0);
    for (int k = 0; k < 4; ++k) {
      const std::int16_t* q = lp[k] + d;
      V m = vmin<V>(ld<V>(q), vmin<V>(ld<V>(q - 1), ld<V>(q + 1)) + p1v);
      m = vmin<V>(m, mp2v[k]);
      const V l = cv + m - mpv[k];
      st<V>(lo[k] + d, l);
      mins[k] = vmin<V>(mins[k], l);
      acc += l;
    }
    st<V>(s + d, acc);
  }
  for (int k = 0; k < 4; ++k) mins_out[k] = hmin<V>(mins[k]);
}

// The last path (right-to-left) added into s; also returns the minimum of the final s in *smin.
template <typename V>
SLIPNAV_STEREO_INLINE std::int16_t path_step_last(const std::int16_t* c, const std::int16_t* lp, std::int16_t* lo,
                                                  std::int16_t* s, std::int32_t dp, std::int16_t minp,
                                                  std::int16_t p1, std::int16_t p2, std::int16_t* smin) {
  const V p1v = splat<V>(p1), mpv = splat<V>(minp), mp2v = splat<V>(minp + p2);
  V mins = splat<V>(kBig), sm = splat<V>(kSumMax);
  for (std::int32_t d = 0; d < dp; d += lanes<V>()) {
    const std::int16_t* q = lp + d;
    V m = vmin<V>(ld<V>(q), vmin<V>(ld<V>(q - 1), ld<V>(q + 1)) + p1v);
    m = vmin<V>(m, mp2v);
    const V l = ld<V>(c + d) + m - mpv;
    st<V>(lo + d, l);
    mins = vmin<V>(mins, l);
    const V sv = ld<V>(s + d) + l;
    st<V>(s + d, sv);
    sm = vmin<V>(sm, sv);
  }
  *smin = hmin<V>(sm);
  return hmin<V>(mins);
}


// Census matching cost of one row: c[x * dp + d] = popcount(l[x] ^ r[x - d]) for d <= x, d < nd.
template <typename Dummy = void>
inline __attribute__((always_inline)) void cost_kernel(const std::uint64_t* cl, const std::uint64_t* cr,
                                                       std::int16_t* cost, std::int32_t w,
                                                       std::int32_t nd, std::int32_t dp) {
  for (std::int32_t x = 0; x < w; ++x) {
    std::int16_t* c = cost + static_cast<std::ptrdiff_t>(x) * dp;
    const std::uint64_t l = cl[x];
    const std::int32_t dm = x + 1 < nd ? x + 1 : nd;
    const std::uint64_t* r = cr + x;
#pragma GCC unroll 4
    for (std::int32_t d = 0; d < dm; ++d) c[d] = static_cast<std::int16_t>(__builtin_popcountll(l ^ r[-d]));
    for (std::int32_t d = dm; d < dp; ++d) c[d] = kNoCost;
  }
}

void cost_generic(const std::uint64_t* cl, const std::uint64_t* cr, std::int16_t* cost, std::int32_t w,
                  std::int32_t nd, std::int32_t dp) {
  cost_kernel(cl, cr, cost, w, nd, dp);
}

#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
#define SLIPNAV_STEREO_X86_POPCNT 1
__attribute__((target("popcnt"))) void cost_popcnt(const std::uint64_t* cl, const std::uint64_t* cr,
                                                   std::int16_t* cost, std::int32_t w, std::int32_t nd,
                                                   std::int32_t dp) {
  cost_kernel(cl, cr, cost, w, nd, dp);
}
#endif

inline std::int16_t* slot(std::int16_t* base, std::int32_t index, std::int32_t ls) {
  return base + static_cast<std::ptrdiff_t>(index) * ls + 8;
}

}  // namespace

std::size_t SgmMatcher::arena_bytes(const SgmConfig& c) {
  const std::size_t w = static_cast<std::size_t>(c.max_width);
  const std::size_t d = static_cast<std::size_t>(round16(c.max_disparities));
  const std::size_t ls = d + 16;
  std::size_t b = 0;
  auto add = [&b](std::size_t bytes) { b += (bytes + 63) / 64 * 64; };
  add(7 * (w + 2 * kHalfW));      // pad rows
  add(8 * w);                     // planes
  add(8 * w);                     // census left
  add(8 * w);                     // census right
  add(2 * w * d);                 // cost
  add(2 * w * d);                 // raw
  for (int i = 0; i < 2 * c.cost_radius + 1; ++i) add(2 * w * d);  // ring
  add(2 * w * d);                 // sum
  for (int i = 0; i < 6; ++i) {
    add(2 * (w + 2) * ls);
    add(2 * (w + 2));
  }
  add(2 * 3 * ls);                // horizontal slots
  add(4 * w);                     // edge flags
  add(4 * w);                     // disparity row
  for (int i = 0; i < 3; ++i) add(2 * w);  // best, right cost, right disparity
  for (int i = 0; i < 3; ++i) add(4 * w);  // median ring
  return b + 64;
}

Status SgmMatcher::init(InitArena& arena, const SgmConfig& config) {
  if (initialized_) return Status::AlreadyInitialized;
  if (config.max_width < 16 || config.max_width > 8192 || config.max_height < 8 || config.max_height > 8192 ||
      config.max_disparities < 1 || config.max_disparities > kMaxDisparities || config.p1 < 0 ||
      config.p2 < config.p1 || config.p2_min < config.p1 || config.p2_min > config.p2 || config.uniqueness_pct < 0 ||
      config.uniqueness_pct >= 100 || config.cost_radius < 0 || config.cost_radius > 2 ||
      5 * (config.p2 + 64 * (2 * config.cost_radius + 1) * (2 * config.cost_radius + 1)) > 32000) {
    // The last bound keeps the five path costs and their sum inside int16.
    return Status::InvalidArgument;
  }
  config_ = config;
  cap_w_ = config.max_width;
  cap_h_ = config.max_height;
  cap_d_ = round16(config.max_disparities);
  ls_ = cap_d_ + 16;
  const std::size_t w = static_cast<std::size_t>(cap_w_);
  const std::size_t wd = w * static_cast<std::size_t>(cap_d_);
  const std::size_t slots = (w + 2) * static_cast<std::size_t>(ls_);
  pad_rows_ = arena.take<std::uint8_t>(7 * (w + 2 * kHalfW));
  planes_ = arena.take<std::uint8_t>(8 * w);
  census_l_ = arena.take<std::uint64_t>(w);
  census_r_ = arena.take<std::uint64_t>(w);
  cost_ = arena.take<std::int16_t>(wd);
  sum_ = arena.take<std::int16_t>(wd);
  raw_ = arena.take<std::int16_t>(wd);
  bool ok_all = pad_rows_ && planes_ && census_l_ && census_r_ && cost_ && sum_ && raw_;
  for (int i = 0; i < 2 * config.cost_radius + 1; ++i) {
    ring_[i] = arena.take<std::int16_t>(wd);
    ok_all = ok_all && ring_[i];
  }
  for (int b = 0; b < 2; ++b) {
    for (int k = 0; k < 3; ++k) {
      lpath_[b][k] = arena.take<std::int16_t>(slots);
      lmin_[b][k] = arena.take<std::int16_t>(w + 2);
      ok_all = ok_all && lpath_[b][k] && lmin_[b][k];
    }
  }
  std::int16_t* h = arena.take<std::int16_t>(3 * static_cast<std::size_t>(ls_));
  std::uint8_t* edges = arena.take<std::uint8_t>(4 * w);
  disp_row_ = arena.take<float>(w);
  best_d_ = arena.take<std::int16_t>(w);
  right_cost_ = arena.take<std::int16_t>(w);
  right_disp_ = arena.take<std::int16_t>(w);
  ok_all = ok_all && h && edges && disp_row_ && best_d_ && right_cost_ && right_disp_;
  for (int i = 0; i < 3; ++i) {
    orig_[i] = arena.take<float>(w);
    ok_all = ok_all && orig_[i];
  }
  if (!ok_all) return Status::CapacityExceeded;
  lh_[0] = h;  // [0], [1]: ping-pong; the zero slot lives at index 2
  lh_[1] = h + ls_;
  for (int k = 0; k < 3; ++k) edge_up_[k] = edges + static_cast<std::size_t>(k) * w;
  edge_h_ = edges + 3 * w;
#ifdef SLIPNAV_STEREO_X86_POPCNT
  __builtin_cpu_init();
  use_popcnt_ = __builtin_cpu_supports("popcnt") != 0;
  use_avx2_ = use_popcnt_ && __builtin_cpu_supports("avx2") != 0 && config.allow_avx2;
#endif
  initialized_ = true;
  return Status::Ok;
}

Status SgmMatcher::begin(ConstImageU8 left, ConstImageU8 right, std::int32_t num_disparities, ImageF32 out) {
  if (!initialized_) {
    ++rejected_;
    return Status::NotInitialized;
  }
  if (!left.valid() || !right.valid() || left.channels != 1 || right.channels != 1 || left.width != right.width ||
      left.height != right.height || left.width > cap_w_ || left.height > cap_h_ || left.width < 2 * kHalfW + 1 ||
      left.height < 2 * kHalfH + 1 || num_disparities < 1 || num_disparities > cap_d_ || out.data == nullptr ||
      out.width != left.width || out.height != left.height || out.stride_floats < out.width) {
    ++rejected_;
    active_ = false;
    return Status::InvalidArgument;
  }
  left_ = left;
  right_ = right;
  out_ = out;
  w_ = left.width;
  h_ = left.height;
  nd_ = num_disparities;
  dp_ = round16(num_disparities);
  row_ = 0;
  next_raw_ = 0;
  reset_row_state();
  active_ = true;
  return Status::Ok;
}

void SgmMatcher::reset_row_state() {
  // Path arrays: data 0 (a path starts with L = C), pads kBig, minima 0.
  for (int b = 0; b < 2; ++b) {
    for (int k = 0; k < 3; ++k) {
      for (std::int32_t s = 0; s < w_ + 2; ++s) {
        std::int16_t* p = slot(lpath_[b][k], s, ls_);
        for (std::int32_t d = -8; d < 0; ++d) p[d] = kBig;
        for (std::int32_t d = 0; d < dp_; ++d) p[d] = 0;
        for (std::int32_t d = dp_; d < ls_ - 8; ++d) p[d] = kBig;
        lmin_[b][k][s] = 0;
      }
    }
  }
  std::int16_t* h = lh_[0] - 0;
  for (int s = 0; s < 3; ++s) {
    std::int16_t* p = h + static_cast<std::ptrdiff_t>(s) * ls_ + 8;
    for (std::int32_t d = -8; d < 0; ++d) p[d] = kBig;
    for (std::int32_t d = 0; d < dp_; ++d) p[d] = 0;
    for (std::int32_t d = dp_; d < ls_ - 8; ++d) p[d] = kBig;
  }
  cur_ = 0;
}

bool SgmMatcher::run_slice(WorkBudget& budget) {
  if (!active_) return true;
  while (row_ < h_) {
    if (!budget.take(units_per_row())) return false;
    process_row(row_);
    ++row_;
  }
  active_ = false;
  ++frames_;
  return true;
}

Status SgmMatcher::match(ConstImageU8 left, ConstImageU8 right, std::int32_t num_disparities, ImageF32 out) {
  const Status s = begin(left, right, num_disparities, out);
  if (!ok(s)) return s;
  WorkBudget unlimited(0);
  while (!run_slice(unlimited)) {
  }
  return Status::Ok;
}

SLIPNAV_STEREO_INLINE void SgmMatcher::census_row(const ConstImageU8& img, std::int32_t y, std::uint64_t* out) {
  const std::int32_t w = w_;
  const std::int32_t pw = w + 2 * kHalfW;
  for (std::int32_t dy = -kHalfH; dy <= kHalfH; ++dy) {
    std::int32_t sy = y + dy;
    sy = sy < 0 ? 0 : (sy >= h_ ? h_ - 1 : sy);
    const std::uint8_t* src = img.row(sy);
    std::uint8_t* dst = pad_rows_ + static_cast<std::ptrdiff_t>(dy + kHalfH) * pw;
    std::memcpy(dst + kHalfW, src, static_cast<std::size_t>(w));
    for (int i = 0; i < kHalfW; ++i) {
      dst[i] = src[0];
      dst[kHalfW + w + i] = src[w - 1];
    }
  }
  std::memset(planes_, 0, 8 * static_cast<std::size_t>(w));
  const std::uint8_t* centre = pad_rows_ + static_cast<std::ptrdiff_t>(kHalfH) * pw + kHalfW;
  int bit = 0;
  for (std::int32_t dy = -kHalfH; dy <= kHalfH; ++dy) {
    for (std::int32_t dx = -kHalfW; dx <= kHalfW; ++dx) {
      if (dy == 0 && dx == 0) continue;
      const std::uint8_t* nb = pad_rows_ + static_cast<std::ptrdiff_t>(dy + kHalfH) * pw + kHalfW + dx;
      std::uint8_t* pl = planes_ + static_cast<std::ptrdiff_t>(bit >> 3) * w;
      for (std::int32_t x = 0; x < w; ++x) {
        pl[x] = static_cast<std::uint8_t>((pl[x] << 1) | (nb[x] < centre[x] ? 1 : 0));
      }
      ++bit;
    }
  }
  SLIPNAV_ASSERT(bit == kCensusBits, bit, kCensusBits);
  for (std::int32_t x = 0; x < w; ++x) {
    std::uint64_t v = 0;
    for (int j = 0; j < 8; ++j) v |= static_cast<std::uint64_t>(planes_[j * w + x]) << (8 * j);
    out[x] = v;
  }
}

SLIPNAV_STEREO_INLINE void SgmMatcher::raw_cost_row(std::int32_t y) {
  census_row(left_, y, census_l_);
  census_row(right_, y, census_r_);
  const std::int32_t r = config_.cost_radius;
  std::int16_t* dst = ring_[y % (2 * r + 1)];
  std::int16_t* raw = r == 0 ? dst : raw_;
#ifdef SLIPNAV_STEREO_X86_POPCNT
  if (use_popcnt_) {
    cost_popcnt(census_l_, census_r_, raw, w_, nd_, dp_);
  } else {
    cost_generic(census_l_, census_r_, raw, w_, nd_, dp_);
  }
#else
  cost_generic(census_l_, census_r_, raw, w_, nd_, dp_);
#endif
  if (r == 0) return;
  // Horizontal box at fixed d (border columns replicated).
  const std::ptrdiff_t dp = dp_;
  const std::ptrdiff_t lo = r * dp, hi = static_cast<std::ptrdiff_t>(w_ - r) * dp;
  if (r == 1) {
    for (std::ptrdiff_t i = lo; i < hi; ++i) dst[i] = static_cast<std::int16_t>(raw[i - dp] + raw[i] + raw[i + dp]);
  } else {
    for (std::ptrdiff_t i = lo; i < hi; ++i) {
      dst[i] = static_cast<std::int16_t>(raw[i - 2 * dp] + raw[i - dp] + raw[i] + raw[i + dp] + raw[i + 2 * dp]);
    }
  }
  for (std::int32_t x = 0; x < w_; ++x) {
    if (x == r && w_ - r > r) x = w_ - r;  // the interior is done
    for (std::ptrdiff_t d = 0; d < dp; ++d) {
      std::int32_t acc = 0;
      for (std::int32_t k = -r; k <= r; ++k) {
        std::int32_t xx = x + k;
        xx = xx < 0 ? 0 : (xx >= w_ ? w_ - 1 : xx);
        acc += raw[xx * dp + d];
      }
      dst[x * dp + d] = static_cast<std::int16_t>(acc);
    }
  }
}

SLIPNAV_STEREO_INLINE void SgmMatcher::cost_row(std::int32_t y) {
  const std::int32_t r = config_.cost_radius, k = 2 * r + 1;
  const std::int32_t last = y + r < h_ ? y + r : h_ - 1;
  while (next_raw_ <= last) {
    raw_cost_row(next_raw_);
    ++next_raw_;
  }
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(w_) * dp_;
  if (r == 0) {
    std::memcpy(cost_, ring_[y % k], static_cast<std::size_t>(n) * sizeof(std::int16_t));
    return;
  }
  // Ring row of image row y + j (clamped at the borders). Named rows rather than a rows[2r+1]
  // array the analyzer cannot see filled (it reported rows[] as garbage).
  auto row = [&](std::int32_t j) -> const std::int16_t* {
    std::int32_t yy = y + j;
    yy = yy < 0 ? 0 : (yy >= h_ ? h_ - 1 : yy);
    return ring_[yy % k];
  };
  if (r == 1) {
    const std::int16_t *a = row(-1), *b = row(0), *c = row(1);
    for (std::ptrdiff_t i = 0; i < n; ++i) cost_[i] = static_cast<std::int16_t>(a[i] + b[i] + c[i]);
  } else {  // r == 2 (cost_radius is 0, 1 or 2)
    const std::int16_t *a = row(-2), *b = row(-1), *c = row(0), *d = row(1), *e = row(2);
    for (std::ptrdiff_t i = 0; i < n; ++i) cost_[i] = static_cast<std::int16_t>(a[i] + b[i] + c[i] + d[i] + e[i]);
  }
}

// Edge flags for the adaptive P2 (left image): |grey step| >= edge_threshold to the pixels above
// (three directions) and to the left.
void SgmMatcher::edge_flags(std::int32_t y) {
  const std::int32_t w = w_;
  const std::uint8_t* il = left_.row(y);
  const std::uint8_t* iu = left_.row(y > 0 ? y - 1 : 0);
  const int thr = config_.edge_threshold;
  for (std::int32_t x = 0; x < w; ++x) {
    const int c = il[x];
    const int xl = x > 0 ? x - 1 : 0, xr = x + 1 < w ? x + 1 : w - 1;
    const int a0 = c - iu[xl], a1 = c - iu[x], a2 = c - iu[xr], ah = c - il[xl];
    edge_up_[0][x] = static_cast<std::uint8_t>((a0 < 0 ? -a0 : a0) >= thr);
    edge_up_[1][x] = static_cast<std::uint8_t>((a1 < 0 ? -a1 : a1) >= thr);
    edge_up_[2][x] = static_cast<std::uint8_t>((a2 < 0 ? -a2 : a2) >= thr);
    edge_h_[x] = static_cast<std::uint8_t>((ah < 0 ? -ah : ah) >= thr);
  }
}

// Left-right consistency (as OpenCV: both roundings of the disparity must disagree), the output
// row, then the 3x3 median of the row above once its neighbours exist.
void SgmMatcher::finish_row(std::int32_t y) {
  const std::int32_t w = w_;
  float* out = out_.row(y);
  const int maxdiff = config_.lr_max_diff;
  for (std::int32_t x = 0; x < w; ++x) {
    float d1 = disp_row_[x];
    if (maxdiff >= 0 && d1 >= 0.0f) {
      const std::int32_t lo = static_cast<std::int32_t>(d1);
      const std::int32_t hi = static_cast<float>(lo) < d1 ? lo + 1 : lo;
      const std::int32_t xa = x - lo, xb = x - hi;
      const bool bad_a = xa >= 0 && xa < w && right_disp_[xa] >= 0 &&
                         (right_disp_[xa] - lo > maxdiff || lo - right_disp_[xa] > maxdiff);
      const bool bad_b = xb >= 0 && xb < w && right_disp_[xb] >= 0 &&
                         (right_disp_[xb] - hi > maxdiff || hi - right_disp_[xb] > maxdiff);
      if (bad_a && bad_b) d1 = kInvalid;
    }
    out[x] = d1;
  }
  cur_ ^= 1;
  if (config_.median3) {
    std::memcpy(orig_[y % 3], out, static_cast<std::size_t>(w) * sizeof(float));
    if (y >= 1) median_row(y - 1);
    if (y == h_ - 1) median_row(y);
  }
}

// The winner of one pixel's aggregated costs s over d in [0, dmax] (the smallest d holding the
// smallest cost), its neighbours for the sub-pixel fit, and the uniqueness test against the best
// cost outside the winner's +-1 (masking s in place when every lane is a real disparity).
template <typename V>
SLIPNAV_STEREO_INLINE SgmMatcher::Winner SgmMatcher::pick_winner(std::int16_t* s, std::int32_t x, std::int16_t smin) const {
  constexpr int kLanes = lanes<V>();
  const std::int32_t dp = dp_;
  const int uniq = config_.uniqueness_pct;
  const V lane = lane_index<V>();
  Winner out;
  const std::int32_t dmax = x < nd_ - 1 ? x : nd_ - 1;
  const std::int32_t dend = (dmax / kLanes + 1) * kLanes;
  const V dmaxv = splat<V>(dmax);
  V dv = lane;
  const bool all_lanes = dmax == dp - 1;  // every lane is a real disparity: no masking
  std::int16_t min_s, bd;
  if (all_lanes) {
    // The minimum came with the last path; the winner is the smallest d holding it.
    min_s = smin;
    const V target = splat<V>(min_s);
    V first = splat<V>(kSumMax);
    for (std::int32_t d = 0; d < dend; d += kLanes) {
      first = vmin<V>(first, ld<V>(s + d) == target ? dv : splat<V>(kSumMax));
      dv += static_cast<std::int16_t>(kLanes);
    }
    bd = hmin<V>(first);
  } else {
    V best = splat<V>(kSumMax), bidx = splat<V>(0);
    for (std::int32_t d = 0; d < dend; d += kLanes) {
      V v = ld<V>(s + d);
      v = dv > dmaxv ? splat<V>(kSumMax) : v;
      const V lt = v < best;
      best = lt ? v : best;
      bidx = lt ? dv : bidx;
      dv += static_cast<std::int16_t>(kLanes);
    }
    // Smallest cost, then the smallest disparity holding it.
    min_s = hmin<V>(best);
    bd = hmin<V>(best == splat<V>(min_s) ? bidx : splat<V>(kSumMax));
  }
  out.valid = true;
  // Neighbours of the winner for the sub-pixel fit (read before the uniqueness pass masks them).
  out.s_lo = bd > 0 ? s[bd - 1] : 0;
  out.s_hi = bd + 1 < dp ? s[bd + 1] : 0;
  out.s_0 = s[bd];
  if (uniq > 0 && dmax >= 2) {
    V second = splat<V>(kSumMax);
    if (all_lanes) {
      // Mask the winner and its two neighbours in place (the row is not read again after this).
      s[bd] = kSumMax;
      if (bd > 0) s[bd - 1] = kSumMax;
      if (bd + 1 < dp) s[bd + 1] = kSumMax;
      for (std::int32_t d = 0; d < dend; d += kLanes) second = vmin<V>(second, ld<V>(s + d));
    } else {
      dv = lane;
      const V lo1 = splat<V>(bd - 1), hi1 = splat<V>(bd + 1);
      for (std::int32_t d = 0; d < dend; d += kLanes) {
        V v = ld<V>(s + d);
        v = ((dv >= lo1) & (dv <= hi1)) | (dv > dmaxv) ? splat<V>(kSumMax) : v;
        second = vmin<V>(second, v);
        dv += static_cast<std::int16_t>(kLanes);
      }
    }
    const std::int32_t sec = hmin<V>(second);
    out.valid = sec * (100 - uniq) >= static_cast<std::int32_t>(min_s) * 100;
  }
  out.dmax = dmax;
  out.min_s = min_s;
  out.bd = bd;
  return out;
}

template <typename V>
SLIPNAV_STEREO_INLINE void SgmMatcher::process_row_body(std::int32_t y) {
  const std::int32_t w = w_, dp = dp_, ls = ls_;
  cost_row(y);

  edge_flags(y);

  const int prev = cur_ ^ 1;  // the row above was written into [cur_ ^ 1]; cur_ flips at the end
  const int cur = cur_;
  const std::int16_t p2 = config_.p2, p2e = config_.p2_min;
  std::int16_t* hzero = lh_[0] + 2 * static_cast<std::ptrdiff_t>(ls) + 8;
  std::int16_t hmin_prev = 0;

  // Forward pass: left-to-right, top-left, top, top-right.
  for (std::int32_t x = 0; x < w; ++x) {
    const std::int16_t* c = cost_ + static_cast<std::ptrdiff_t>(x) * dp;
    std::int16_t* s = sum_ + static_cast<std::ptrdiff_t>(x) * dp;
    const std::int16_t* lp[4];
    std::int16_t* lo[4];
    std::int16_t mp[4];
    std::int16_t p2k[4];
    lp[0] = x == 0 ? hzero : lh_[(x - 1) & 1] + 8;
    lo[0] = lh_[x & 1] + 8;
    mp[0] = x == 0 ? 0 : hmin_prev;
    p2k[0] = edge_h_[x] ? p2e : p2;
    for (int k = 0; k < 3; ++k) {
      lp[k + 1] = slot(lpath_[prev][k], x + k, ls);  // slot index = x + dx + 1 with dx = k - 1
      lo[k + 1] = slot(lpath_[cur][k], x + 1, ls);
      mp[k + 1] = lmin_[prev][k][x + k];
      p2k[k + 1] = edge_up_[k][x] ? p2e : p2;
    }
    std::int16_t mins[4];
    path_step4<V>(c, lp, lo, s, dp, mp, config_.p1, p2k, mins);
    hmin_prev = mins[0];
    for (int k = 0; k < 3; ++k) lmin_[cur][k][x + 1] = mins[k + 1];
  }

  // Backward pass: right-to-left path, then winner, uniqueness, sub-pixel, right-image votes.
  for (std::int32_t x = 0; x < w; ++x) {
    right_cost_[x] = kSumMax;
    right_disp_[x] = -1;
  }
  hmin_prev = 0;
  for (std::int32_t x = w - 1; x >= 0; --x) {
    const std::int16_t* c = cost_ + static_cast<std::ptrdiff_t>(x) * dp;
    std::int16_t* s = sum_ + static_cast<std::ptrdiff_t>(x) * dp;
    const std::int16_t* lpb = x == w - 1 ? hzero : lh_[(x + 1) & 1] + 8;
    std::int16_t* lob = lh_[x & 1] + 8;
    const std::int16_t p2b = (x + 1 < w && edge_h_[x + 1]) ? p2e : p2;
    std::int16_t smin = kSumMax;
    hmin_prev = path_step_last<V>(c, lpb, lob, s, dp, hmin_prev, config_.p1, p2b, &smin);

    const Winner win = pick_winner<V>(s, x, smin);
    const std::int32_t dmax = win.dmax;
    const std::int16_t min_s = win.min_s, bd = win.bd;
    const std::int32_t s_lo = win.s_lo, s_hi = win.s_hi, s_0 = win.s_0;
    const bool valid = win.valid;
    if (!valid) {
      disp_row_[x] = kInvalid;
      best_d_[x] = -1;
      continue;
    }
    float disp = static_cast<float>(bd);
    if (config_.subpixel && bd > 0 && bd < dmax) {
      const std::int32_t sm = s_lo, sp = s_hi, s0 = s_0;
      std::int32_t den = sm + sp - 2 * s0;
      den = den < 1 ? 1 : den;
      disp += static_cast<float>(sm - sp) / static_cast<float>(2 * den);
    }
    disp_row_[x] = disp;
    best_d_[x] = bd;
    const std::int32_t xr = x - bd;
    if (right_cost_[xr] > min_s) {
      right_cost_[xr] = min_s;
      right_disp_[xr] = bd;
    }
  }

  finish_row(y);
}

namespace {
typedef float v4f __attribute__((vector_size(16)));

// Branch-free compare-exchange (scalar float or 4 lanes).
template <typename T>
SLIPNAV_STEREO_INLINE void sort2(T& a, T& b) {
  const T lo = a < b ? a : b, hi = a < b ? b : a;
  a = lo;
  b = hi;
}
SLIPNAV_STEREO_INLINE void sort2(float& a, float& b) {
  // Scalars through the same 4-lane path: no data-dependent branches.
  v4f va = v4f{a, a, a, a}, vb = v4f{b, b, b, b};
  sort2<v4f>(va, vb);
  a = va[0];
  b = vb[0];
}
// Median of 9 with 19 compare-exchanges (Paeth's network, as in Devillard's opt_med9).
template <typename T>
SLIPNAV_STEREO_INLINE T median9(T p0, T p1, T p2, T p3, T p4, T p5, T p6, T p7, T p8) {
  sort2(p1, p2); sort2(p4, p5); sort2(p7, p8);
  sort2(p0, p1); sort2(p3, p4); sort2(p6, p7);
  sort2(p1, p2); sort2(p4, p5); sort2(p7, p8);
  sort2(p0, p3); sort2(p5, p8); sort2(p4, p7);
  sort2(p3, p6); sort2(p1, p4); sort2(p2, p5);
  sort2(p4, p7); sort2(p4, p2); sort2(p6, p4);
  sort2(p4, p2);
  return p4;
}
SLIPNAV_STEREO_INLINE v4f ld4(const float* p) {
  v4f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
}  // namespace

void SgmMatcher::median_row(std::int32_t y) {
  const std::int32_t w = w_;
  const float* a = orig_[(y > 0 ? y - 1 : y) % 3];
  const float* b = orig_[y % 3];
  const float* c = orig_[(y + 1 < h_ ? y + 1 : y) % 3];
  float* out = out_.row(y);
  std::int32_t x = 1;
  for (; x + 4 <= w - 1; x += 4) {  // interior, 4 pixels at a time
    const v4f m = median9<v4f>(ld4(a + x - 1), ld4(a + x), ld4(a + x + 1), ld4(b + x - 1), ld4(b + x), ld4(b + x + 1),
                               ld4(c + x - 1), ld4(c + x), ld4(c + x + 1));
    std::memcpy(out + x, &m, sizeof m);
  }
  auto one = [&](std::int32_t xx) {
    const std::int32_t l = xx > 0 ? xx - 1 : 0, r = xx + 1 < w ? xx + 1 : w - 1;
    out[xx] = median9<float>(a[l], a[xx], a[r], b[l], b[xx], b[r], c[l], c[xx], c[r]);
  };
  one(0);
  for (; x < w; ++x) one(x);
}

void SgmMatcher::process_row(std::int32_t y) {
#ifdef SLIPNAV_STEREO_X86_POPCNT
  if (use_avx2_) {
    process_row_avx2(y);
    return;
  }
#endif
  process_row_body<v8s>(y);
}

#ifdef SLIPNAV_STEREO_X86_POPCNT
__attribute__((target("avx2,popcnt"))) void SgmMatcher::process_row_avx2(std::int32_t y) {
  process_row_body<v16s>(y);
}
#else
void SgmMatcher::process_row_avx2(std::int32_t y) { process_row_body<v8s>(y); }
#endif

}  // namespace slipnav
