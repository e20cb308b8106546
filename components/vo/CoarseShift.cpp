#include "components/vo/CoarseShift.hpp"

namespace slipnav::vo {

namespace {

constexpr std::int32_t kMinSmall = 8;  // pixels of the small image, each side

// Sub-pixel offset of a minimum from three costs (left, centre, right): a parabola's vertex.
float parabola(double left, double centre, double right) {
  const double denom = left - 2.0 * centre + right;
  if (!(denom > 1e-12)) return 0.0f;
  double off = 0.5 * (left - right) / denom;
  if (off > 0.5) off = 0.5;
  if (off < -0.5) off = -0.5;
  return static_cast<float>(off);
}

}  // namespace

bool CoarseShift::init(InitArena& arena, std::int32_t max_w, std::int32_t max_h, const CoarseShiftConfig& config) {
  config_ = config;
  max_w_ = max_w / 2;
  max_h_ = max_h / 2;
  if (max_w_ < 1 || max_h_ < 1) return false;
  const std::size_t n = static_cast<std::size_t>(max_w_) * static_cast<std::size_t>(max_h_);
  a_ = arena.take<std::uint8_t>(n);
  b_ = arena.take<std::uint8_t>(n);
  return a_ != nullptr && b_ != nullptr;
}

void CoarseShift::shrink(const ConstImageU8& in, std::uint8_t* out) const {
  for (std::int32_t y = 0; y < h_; ++y) {
    const std::uint8_t* r0 = in.row(2 * y);
    const std::uint8_t* r1 = in.row(2 * y + 1);
    for (std::int32_t x = 0; x < w_; ++x) {
      const std::uint32_t s = static_cast<std::uint32_t>(r0[2 * x]) + r0[2 * x + 1] + r1[2 * x] + r1[2 * x + 1];
      out[y * w_ + x] = static_cast<std::uint8_t>((s + 2u) / 4u);
    }
  }
}

bool CoarseShift::score(std::int32_t sx, std::int32_t sy, std::uint64_t* sum, std::uint64_t* count) const {
  const std::int32_t x0 = sx < 0 ? -sx : 0, x1 = sx > 0 ? w_ - sx : w_;
  const std::int32_t y0 = sy < 0 ? -sy : 0, y1 = sy > 0 ? h_ - sy : h_;
  if (x1 - x0 <= 0 || y1 - y0 <= 0) return false;
  const double area = static_cast<double>(x1 - x0) * static_cast<double>(y1 - y0);
  if (area < config_.min_overlap * static_cast<double>(w_) * static_cast<double>(h_)) return false;
  std::uint64_t s = 0;
  for (std::int32_t y = y0; y < y1; ++y) {
    const std::uint8_t* ra = a_ + y * w_;
    const std::uint8_t* rb = b_ + (y + sy) * w_ + sx;
    std::uint32_t row = 0;
    for (std::int32_t x = x0; x < x1; ++x) {
      const std::int32_t d = static_cast<std::int32_t>(ra[x]) - static_cast<std::int32_t>(rb[x]);
      row += static_cast<std::uint32_t>(d < 0 ? -d : d);
    }
    s += row;
  }
  *sum = s;
  *count = static_cast<std::uint64_t>(area);
  return true;
}

bool CoarseShift::estimate(const ConstImageU8& from, const ConstImageU8& to, float* dx, float* dy) {
  if (from.width != to.width || from.height != to.height || a_ == nullptr) return false;
  w_ = from.width / 2;
  h_ = from.height / 2;
  if (w_ < kMinSmall || h_ < kMinSmall || w_ > max_w_ || h_ > max_h_) return false;
  shrink(from, a_);
  shrink(to, b_);
  const auto rx = static_cast<std::int32_t>(config_.max_shift_fraction_x * w_);
  const auto ry = static_cast<std::int32_t>(config_.max_shift_fraction_y * h_);
  // Costs as fractions sum / count, compared exactly by cross-multiplication (deterministic).
  bool found = false;
  std::int32_t bx = 0, by = 0;
  std::uint64_t best_s = 0, best_n = 1;
  for (std::int32_t sy = -ry; sy <= ry; ++sy) {
    for (std::int32_t sx = -rx; sx <= rx; ++sx) {
      std::uint64_t s = 0, n = 0;
      if (!score(sx, sy, &s, &n)) continue;
      if (!found || s * best_n < best_s * n) {
        found = true;
        best_s = s;
        best_n = n;
        bx = sx;
        by = sy;
      }
    }
  }
  if (!found) return false;
  auto mean_at = [&](std::int32_t sx, std::int32_t sy, double* m) {
    std::uint64_t s = 0, n = 0;
    if (!score(sx, sy, &s, &n)) return false;
    *m = static_cast<double>(s) / static_cast<double>(n);
    return true;
  };
  const double c = static_cast<double>(best_s) / static_cast<double>(best_n);
  double l = 0, r = 0, u = 0, d = 0;
  const float fx = mean_at(bx - 1, by, &l) && mean_at(bx + 1, by, &r) ? parabola(l, c, r) : 0.0f;
  const float fy = mean_at(bx, by - 1, &u) && mean_at(bx, by + 1, &d) ? parabola(u, c, d) : 0.0f;
  // Small-image pixels are 2 pixels of the input.
  *dx = 2.0f * (static_cast<float>(bx) + fx);
  *dy = 2.0f * (static_cast<float>(by) + fy);
  return true;
}

std::uint32_t CoarseShift::cost_units(std::int32_t w, std::int32_t h) const {
  const std::int64_t sw = w / 2, sh = h / 2;
  const auto rx = static_cast<std::int64_t>(config_.max_shift_fraction_x * static_cast<double>(sw));
  const auto ry = static_cast<std::int64_t>(config_.max_shift_fraction_y * static_cast<double>(sh));
  // Pixels compared over all shifts: the overlaps (sw - |sx|) (sh - |sy|) summed, ~3.5 instructions
  // each (callgrind: 1.62 M for the 494 k of a 320x240 camera), plus ~12 a pixel for the shrinks.
  const std::int64_t cols = (2 * rx + 1) * sw - rx * (rx + 1), rows = (2 * ry + 1) * sh - ry * (ry + 1);
  const std::int64_t compared = cols > 0 && rows > 0 ? cols * rows : 0;
  return static_cast<std::uint32_t>((compared * 7 / 2 + sw * sh * 24) / 1000 + 1);
}

}  // namespace slipnav::vo
