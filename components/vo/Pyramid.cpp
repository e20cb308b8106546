#include "components/vo/Pyramid.hpp"

#include <cmath>
#include <cstring>

namespace slipnav::vo {

namespace {

std::int32_t level_size(std::int32_t n, int l) { return n >> l; }

// Bilinear weights of the fractional offset shared by every pixel of a window.
struct Weights {
  std::int32_t x0 = 0, y0 = 0;
  float w00 = 0, w01 = 0, w10 = 0, w11 = 0;
};

Weights weights_at(float x, float y) {
  Weights w;
  w.x0 = static_cast<std::int32_t>(std::floor(x));
  w.y0 = static_cast<std::int32_t>(std::floor(y));
  const float ax = x - static_cast<float>(w.x0), ay = y - static_cast<float>(w.y0);
  w.w00 = (1.0f - ax) * (1.0f - ay);
  w.w01 = ax * (1.0f - ay);
  w.w10 = (1.0f - ax) * ay;
  w.w11 = ax * ay;
  return w;
}

inline float at(const ConstImageU8& im, const Weights& w, std::int32_t dx, std::int32_t dy) {
  const std::uint8_t* r0 = im.row(w.y0 + dy) + w.x0 + dx;
  const std::uint8_t* r1 = r0 + im.stride;
  return w.w00 * static_cast<float>(r0[0]) + w.w01 * static_cast<float>(r0[1]) + w.w10 * static_cast<float>(r1[0]) +
         w.w11 * static_cast<float>(r1[1]);
}

// True when a window of half size h (plus a margin m for gradients) around (x, y) lies inside.
bool inside(const ConstImageU8& im, float x, float y, int h, int m) {
  const float lo = static_cast<float>(h + m);
  return x >= lo && y >= lo && x < static_cast<float>(im.width - h - m - 2) &&
         y < static_cast<float>(im.height - h - m - 2);
}

struct Template {
  float i[(2 * kMaxHalfWindow + 1) * (2 * kMaxHalfWindow + 1)];
  float ix[(2 * kMaxHalfWindow + 1) * (2 * kMaxHalfWindow + 1)];
  float iy[(2 * kMaxHalfWindow + 1) * (2 * kMaxHalfWindow + 1)];
  float gxx = 0, gxy = 0, gyy = 0;
};

// Interpolated patch with a one-pixel margin, then central-difference gradients and the 2x2 matrix.
void make_template(const ConstImageU8& im, float x, float y, int h, Template* t) {
  const int n = 2 * h + 3;
  float grid[(2 * kMaxHalfWindow + 3) * (2 * kMaxHalfWindow + 3)];
  const Weights w = weights_at(x, y);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) grid[r * n + c] = at(im, w, c - h - 1, r - h - 1);
  }
  t->gxx = t->gxy = t->gyy = 0;
  const int m = 2 * h + 1;
  for (int r = 0; r < m; ++r) {
    for (int c = 0; c < m; ++c) {
      const int g = (r + 1) * n + (c + 1);
      const float gx = 0.5f * (grid[g + 1] - grid[g - 1]);
      const float gy = 0.5f * (grid[g + n] - grid[g - n]);
      const int k = r * m + c;
      t->i[k] = grid[g];
      t->ix[k] = gx;
      t->iy[k] = gy;
      t->gxx += gx * gx;
      t->gxy += gx * gy;
      t->gyy += gy * gy;
    }
  }
}

// Gauss-Newton on one level: q is updated in place. False when the window leaves the image.
bool iterate_level(const ConstImageU8& next, const Template& t, int h, const LkParams& p, float det, float* qx,
                   float* qy, std::int32_t* iterations) {
  const int m = 2 * h + 1;
  for (int it = 0; it < p.max_iterations; ++it) {
    if (!inside(next, *qx, *qy, h, 0)) return false;
    ++*iterations;
    const Weights w = weights_at(*qx, *qy);
    float bx = 0, by = 0;
    for (int r = 0; r < m; ++r) {
      for (int c = 0; c < m; ++c) {
        const int k = r * m + c;
        const float e = t.i[k] - at(next, w, c - h, r - h);
        bx += e * t.ix[k];
        by += e * t.iy[k];
      }
    }
    const float dx = (t.gyy * bx - t.gxy * by) / det;
    const float dy = (t.gxx * by - t.gxy * bx) / det;
    *qx += dx;
    *qy += dy;
    if (dx * dx + dy * dy < p.epsilon_px * p.epsilon_px) break;
  }
  return std::isfinite(*qx) && std::isfinite(*qy);
}

}  // namespace

bool Pyramid::init(InitArena& arena, std::int32_t max_w, std::int32_t max_h, int levels) {
  if (levels < 1 || levels > kMaxLevels || max_w <= 0 || max_h <= 0) return false;
  levels_ = levels;
  max_w_ = max_w;
  max_h_ = max_h;
  for (int l = 0; l < levels; ++l) {
    const std::int32_t w = level_size(max_w, l), h = level_size(max_h, l);
    if (w < 8 || h < 8) return false;
    img_[l].data = arena.take<std::uint8_t>(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    if (img_[l].data == nullptr) return false;
    img_[l].width = w;
    img_[l].height = h;
    img_[l].stride = w;
  }
  return true;
}

bool Pyramid::set_base(ConstImageU8 img) {
  if (levels_ == 0 || img.channels != 1 || !img.valid()) return false;
  // Level sizes follow the image actually given (at most the buffers' size).
  if (img.width > max_w_ || img.height > max_h_) return false;
  for (int l = 0; l < levels_; ++l) {
    img_[l].width = level_size(img.width, l);
    img_[l].height = level_size(img.height, l);
    img_[l].stride = img_[l].width;
  }
  for (std::int32_t y = 0; y < img.height; ++y) {
    std::memcpy(img_[0].row(y), img.row(y), static_cast<std::size_t>(img.width));
  }
  return true;
}

void Pyramid::build_rows(int level, std::int32_t y0, std::int32_t y1) {
  if (level < 1 || level >= levels_) return;
  const ImageU8& src = img_[level - 1];
  const ImageU8& dst = img_[level];
  if (y1 > dst.height) y1 = dst.height;
  for (std::int32_t y = y0; y < y1; ++y) {
    const std::uint8_t* a = src.row(2 * y);
    const std::uint8_t* b = src.row(2 * y + 1);
    std::uint8_t* o = dst.row(y);
    for (std::int32_t x = 0; x < dst.width; ++x) {
      const std::uint32_t s = static_cast<std::uint32_t>(a[2 * x]) + a[2 * x + 1] + b[2 * x] + b[2 * x + 1];
      o[x] = static_cast<std::uint8_t>((s + 2u) >> 2);
    }
  }
}

bool track_lk(const Pyramid& a, const Pyramid& b, float x, float y, float gx, float gy, const LkParams& params,
              float* out_x, float* out_y, std::int32_t* iterations) {
  std::int32_t unused = 0;
  std::int32_t* iters = iterations != nullptr ? iterations : &unused;
  const int h = params.half_window;
  if (h < 1 || h > kMaxHalfWindow || a.levels() != b.levels()) return false;
  const int top = a.levels() - 1;
  const float top_scale = 1.0f / static_cast<float>(1 << top);
  float fx = (gx - x) * top_scale, fy = (gy - y) * top_scale;  // flow at the current level
  Template t;
  for (int l = top; l >= 0; --l) {
    const float scale = 1.0f / static_cast<float>(1 << l);
    const float px = x * scale, py = y * scale;
    const ConstImageU8 prev = a.level(l), next = b.level(l);
    // A coarse level whose window leaves the image is skipped (points near the border start
    // finer); at level 0 the point is lost.
    bool ok = inside(prev, px, py, h, 1);
    if (ok) {
      make_template(prev, px, py, h, &t);
      const float n = static_cast<float>((2 * h + 1) * (2 * h + 1));
      const float det = t.gxx * t.gyy - t.gxy * t.gxy;
      const float tr = 0.5f * (t.gxx + t.gyy) / n;
      const float min_eig = tr - std::sqrt(std::fmax(tr * tr - det / (n * n), 0.0f));
      ok = min_eig >= params.min_eigen && det > 0;
      float qx = px + fx, qy = py + fy;
      if (ok && iterate_level(next, t, h, params, det, &qx, &qy, iters)) {
        fx = qx - px;
        fy = qy - py;
      } else {
        ok = false;
      }
    }
    if (!ok && l == 0) return false;
    if (l > 0) {
      fx *= 2.0f;
      fy *= 2.0f;
    }
  }
  *out_x = x + fx;
  *out_y = y + fy;
  return true;
}

namespace {

std::uint32_t sad(const ConstImageU8& l, const ConstImageU8& r, std::int32_t xl, std::int32_t xr, std::int32_t y,
                  int h) {
  std::uint32_t s = 0;
  for (int j = -h; j <= h; ++j) {
    const std::uint8_t* a = l.row(y + j) + xl - h;
    const std::uint8_t* b = r.row(y + j) + xr - h;
    for (int i = 0; i < 2 * h + 1; ++i) {
      const int d = static_cast<int>(a[i]) - static_cast<int>(b[i]);
      s += static_cast<std::uint32_t>(d < 0 ? -d : d);
    }
  }
  return s;
}

// 1-D Lucas-Kanade along the row with a brightness offset: refines the right position xr.
bool refine_row(const ConstImageU8& left, const ConstImageU8& right, float x, float y, const StereoMatchParams& p,
                float* xr) {
  const int h = p.refine_half_window;
  if (!inside(left, x, y, h, 1)) return false;
  Template t;
  make_template(left, x, y, h, &t);
  const int m = 2 * h + 1;
  const float n = static_cast<float>(m * m);
  float sx = 0;
  for (int k = 0; k < m * m; ++k) sx += t.ix[k];
  // Normal equations of [dx, bias]: [[gxx, sx], [sx, n]].
  const float det = t.gxx * n - sx * sx;
  if (!(det > 1e-3f * n * n)) return false;
  const float start = *xr;
  for (int it = 0; it < 10; ++it) {
    if (!inside(right, *xr, y, h, 0)) return false;
    const Weights w = weights_at(*xr, y);
    float b0 = 0, b1 = 0;
    for (int r = 0; r < m; ++r) {
      for (int c = 0; c < m; ++c) {
        const int k = r * m + c;
        const float e = t.i[k] - at(right, w, c - h, r - h);
        b0 += e * t.ix[k];
        b1 += e;
      }
    }
    const float dx = (n * b0 - sx * b1) / det;
    *xr += dx;
    if (std::fabs(dx) < 0.01f) break;
  }
  return std::isfinite(*xr) && std::fabs(*xr - start) <= p.max_refine_shift_px;
}

}  // namespace

bool match_stereo(const ConstImageU8& left, const ConstImageU8& right, float x, float y,
                  const StereoMatchParams& p, float* disparity) {
  constexpr int kMaxD = 512;
  const int h = p.half_window;
  const std::int32_t xi = static_cast<std::int32_t>(std::lround(x)), yi = static_cast<std::int32_t>(std::lround(y));
  if (h < 1 || h > kMaxHalfWindow || p.max_disparity < 2 || p.max_disparity >= kMaxD) return false;
  if (left.width != right.width || left.height != right.height) return false;
  if (yi - h < 0 || yi + h >= left.height || xi - h < 0 || xi + h >= left.width) return false;
  const std::int32_t d_min = static_cast<std::int32_t>(std::floor(p.min_disparity));
  std::int32_t d_max = p.max_disparity;
  if (xi - h - d_max < 0) d_max = xi - h;  // the right window stays inside the image
  if (d_max - d_min < 2) return false;
  std::uint32_t cost[kMaxD];
  std::int32_t best = -1;
  for (std::int32_t d = d_min < 0 ? 0 : d_min; d <= d_max; ++d) {
    cost[d] = sad(left, right, xi, xi - d, yi, h);
    if (best < 0 || cost[d] < cost[best]) best = d;
  }
  const std::int32_t lo = d_min < 0 ? 0 : d_min;
  if (best <= lo || best >= d_max) return false;  // at the range's end: no minimum inside it
  std::uint32_t second = 0xFFFFFFFFu;
  for (std::int32_t d = lo; d <= d_max; ++d) {
    if (d < best - 1 || d > best + 1) second = cost[d] < second ? cost[d] : second;
  }
  if (static_cast<float>(cost[best]) > p.uniqueness * static_cast<float>(second)) return false;
  const float c0 = static_cast<float>(cost[best - 1]), c1 = static_cast<float>(cost[best]),
              c2 = static_cast<float>(cost[best + 1]);
  const float den = c0 - 2.0f * c1 + c2;
  const float sub = den > 0 ? 0.5f * (c0 - c2) / den : 0.0f;
  float xr = x - (static_cast<float>(best) + sub);
  if (!refine_row(left, right, x, y, p, &xr)) return false;
  const float d = x - xr;
  if (!(d >= p.min_disparity) || d > static_cast<float>(p.max_disparity)) return false;
  *disparity = d;
  return true;
}

std::uint32_t lk_cost_units(int levels, const LkParams& p) {
  const std::uint32_t win = static_cast<std::uint32_t>((2 * p.half_window + 1) * (2 * p.half_window + 1));
  // Template (~25 instructions a pixel with its margin) + ~4 iterations of ~14 a pixel, per level.
  return static_cast<std::uint32_t>(levels) * (win * 25u + 4u * win * 14u) / 1000u + 1u;
}

std::uint32_t lk_run_cost_units(int calls, int levels, std::int32_t iterations, const LkParams& p) {
  const int side = 2 * p.half_window + 1;
  const std::uint64_t win = static_cast<std::uint64_t>(side) * static_cast<std::uint64_t>(side);
  const std::uint64_t n = static_cast<std::uint64_t>(calls) * static_cast<std::uint64_t>(levels) * win * 25u +
                          static_cast<std::uint64_t>(iterations < 0 ? 0 : iterations) * win * 14u;
  return static_cast<std::uint32_t>(n / 1000u + 1u);
}

std::uint32_t stereo_cost_units(const StereoMatchParams& p) {
  const std::uint32_t win = static_cast<std::uint32_t>((2 * p.half_window + 1) * (2 * p.half_window + 1));
  const std::uint32_t rwin =
      static_cast<std::uint32_t>((2 * p.refine_half_window + 1) * (2 * p.refine_half_window + 1));
  return (static_cast<std::uint32_t>(p.max_disparity) * win * 3u + rwin * (25u + 4u * 14u)) / 1000u + 1u;
}

}  // namespace slipnav::vo
