#include "components/vo/CornerDetector.hpp"

#include <cmath>

namespace slipnav::vo {

bool CornerDetector::init(InitArena& arena, std::int32_t max_w, std::int32_t max_h, const CornerConfig& config) {
  if (max_w < 16 || max_h < 16 || config.cell_px < 8 || config.min_distance_px < 1 || config.per_cell < 1 ||
      config.per_cell > kCandidates) {
    return false;
  }
  config_ = config;
  max_w_ = max_w;
  max_h_ = max_h;
  const std::size_t px = static_cast<std::size_t>(max_w) * static_cast<std::size_t>(max_h);
  gx_ = arena.take<std::int16_t>(px);
  gy_ = arena.take<std::int16_t>(px);
  score_ = arena.take<float>(px);
  occ_w_ = (max_w + config.min_distance_px - 1) / config.min_distance_px;
  occ_h_ = (max_h + config.min_distance_px - 1) / config.min_distance_px;
  occupancy_ = arena.take<std::uint8_t>(static_cast<std::size_t>(occ_w_) * static_cast<std::size_t>(occ_h_));
  candidates_ = arena.take<Corner>(static_cast<std::size_t>(kMaxCells) * kCandidates);
  candidate_count_ = arena.take<std::uint8_t>(kMaxCells);
  const std::int32_t cx = (max_w + config.cell_px - 1) / config.cell_px;
  const std::int32_t cy = (max_h + config.cell_px - 1) / config.cell_px;
  if (cx * cy > kMaxCells) return false;
  return gx_ != nullptr && gy_ != nullptr && score_ != nullptr && occupancy_ != nullptr && candidates_ != nullptr &&
         candidate_count_ != nullptr;
}

bool CornerDetector::begin(ConstImageU8 image) {
  if (!image.valid() || image.channels != 1 || image.width > max_w_ || image.height > max_h_) return false;
  image_ = image;
  next_row_ = 0;
  best_score_ = 0;
  cells_x_ = (image.width + config_.cell_px - 1) / config_.cell_px;
  cells_y_ = (image.height + config_.cell_px - 1) / config_.cell_px;
  for (std::int32_t i = 0; i < cells_x_ * cells_y_; ++i) candidate_count_[i] = 0;
  for (std::int32_t i = 0; i < occ_w_ * occ_h_; ++i) occupancy_[i] = 0;
  return true;
}

void CornerDetector::gradient_row(std::int32_t y) {
  const std::int32_t w = image_.width;
  std::int16_t* gx = gx_ + static_cast<std::size_t>(y) * w;
  std::int16_t* gy = gy_ + static_cast<std::size_t>(y) * w;
  if (y == 0 || y == image_.height - 1) {
    for (std::int32_t x = 0; x < w; ++x) gx[x] = gy[x] = 0;
    return;
  }
  const std::uint8_t* a = image_.row(y - 1);
  const std::uint8_t* b = image_.row(y);
  const std::uint8_t* c = image_.row(y + 1);
  gx[0] = gy[0] = gx[w - 1] = gy[w - 1] = 0;
  for (std::int32_t x = 1; x < w - 1; ++x) {
    // Sobel (x8 the gradient in grey levels a pixel).
    gx[x] = static_cast<std::int16_t>((a[x + 1] - a[x - 1]) + 2 * (b[x + 1] - b[x - 1]) + (c[x + 1] - c[x - 1]));
    gy[x] = static_cast<std::int16_t>((c[x - 1] - a[x - 1]) + 2 * (c[x] - a[x]) + (c[x + 1] - a[x + 1]));
  }
}

void CornerDetector::score_row(std::int32_t y) {
  const std::int32_t w = image_.width;
  float* s = score_ + static_cast<std::size_t>(y) * w;
  for (std::int32_t x = 0; x < w; ++x) s[x] = 0;
  const std::int32_t b = config_.border_px < 2 ? 2 : config_.border_px;
  if (y < b || y >= image_.height - b) return;
  for (std::int32_t x = b; x < w - b; ++x) {
    float sxx = 0, syy = 0, sxy = 0;
    for (std::int32_t j = -1; j <= 1; ++j) {
      const std::size_t o = static_cast<std::size_t>(y + j) * w + static_cast<std::size_t>(x);
      for (std::int32_t i = -1; i <= 1; ++i) {
        const float gx = gx_[o + i], gy = gy_[o + i];
        sxx += gx * gx;
        syy += gy * gy;
        sxy += gx * gy;
      }
    }
    const float tr = 0.5f * (sxx + syy);
    const float d = 0.5f * (sxx - syy);
    const float e = tr - std::sqrt(d * d + sxy * sxy);
    s[x] = e;
    if (e > best_score_) best_score_ = e;
  }
}

bool CornerDetector::run_rows(std::int32_t rows) {
  // Step k computes gradient row k and scores row k-1 (which needs gradient rows k-2..k).
  for (std::int32_t i = 0; i < rows && next_row_ <= image_.height; ++i, ++next_row_) {
    if (next_row_ < image_.height) gradient_row(next_row_);
    if (next_row_ >= 1) score_row(next_row_ - 1);
  }
  return next_row_ > image_.height;
}

bool CornerDetector::occupied(float x, float y) const {
  const std::int32_t ox = static_cast<std::int32_t>(x) / config_.min_distance_px;
  const std::int32_t oy = static_cast<std::int32_t>(y) / config_.min_distance_px;
  for (std::int32_t j = oy - 1; j <= oy + 1; ++j) {
    for (std::int32_t i = ox - 1; i <= ox + 1; ++i) {
      if (i >= 0 && j >= 0 && i < occ_w_ && j < occ_h_ && occupancy_[j * occ_w_ + i] != 0) return true;
    }
  }
  return false;
}

void CornerDetector::mark(float x, float y) {
  const std::int32_t ox = static_cast<std::int32_t>(x) / config_.min_distance_px;
  const std::int32_t oy = static_cast<std::int32_t>(y) / config_.min_distance_px;
  if (ox >= 0 && oy >= 0 && ox < occ_w_ && oy < occ_h_) occupancy_[oy * occ_w_ + ox] = 1;
}

void CornerDetector::occupy(float x, float y) {
  if (!(x >= 0) || !(y >= 0) || x >= static_cast<float>(image_.width) || y >= static_cast<float>(image_.height)) return;
  mark(x, y);
  const std::int32_t cell = (static_cast<std::int32_t>(y) / config_.cell_px) * cells_x_ +
                            static_cast<std::int32_t>(x) / config_.cell_px;
  // A tracked feature uses one of its cell's places: candidate_count_ counts up from 0 for new
  // candidates, so the tracked ones are counted in the high bits.
  if (cell >= 0 && cell < cells_x_ * cells_y_ && (candidate_count_[cell] >> 4) < 15) candidate_count_[cell] += 16;
}

std::int32_t CornerDetector::select(Corner* out, std::int32_t capacity, bool relaxed) {
  const float g = (relaxed ? config_.relaxed_gradient : config_.min_gradient) * 8.0f;  // Sobel scale
  for (std::int32_t c = 0; c < cells_x_ * cells_y_; ++c) candidate_count_[c] &= 0xF0;  // lists from scratch
  const float floor_score = 9.0f * g * g;
  // The relative threshold keeps the strong corners of a textured image; the relaxed pass (too few
  // of them) takes every corner above the noise floor, however strong the image's best one (a few
  // rocks on the horizon put 1 % of the best far above the ground's texture).
  const float relative = relaxed ? 0.0f : best_score_ * config_.quality_level;
  const float threshold = relative > floor_score ? relative : floor_score;
  const std::int32_t w = image_.width, h = image_.height;
  // Local 3x3 maxima into their cell's best-first candidate list.
  for (std::int32_t y = 1; y < h - 1; ++y) {
    const float* r = score_ + static_cast<std::size_t>(y) * w;
    for (std::int32_t x = 1; x < w - 1; ++x) {
      const float s = r[x];
      if (s < threshold) continue;
      if (s < r[x - 1] || s <= r[x + 1] || s < r[x - w - 1] || s < r[x - w] || s < r[x - w + 1] || s <= r[x + w - 1] ||
          s <= r[x + w] || s <= r[x + w + 1]) {
        continue;
      }
      const std::int32_t cell = (y / config_.cell_px) * cells_x_ + x / config_.cell_px;
      Corner* list = candidates_ + static_cast<std::size_t>(cell) * kCandidates;
      std::int32_t n = candidate_count_[cell] & 15;
      std::int32_t pos = n < kCandidates ? n : kCandidates;
      while (pos > 0 && list[pos - 1].score < s) --pos;
      if (pos >= kCandidates) continue;
      const std::int32_t last = n < kCandidates ? n : kCandidates - 1;
      for (std::int32_t k = last; k > pos; --k) list[k] = list[k - 1];
      list[pos] = Corner{static_cast<float>(x), static_cast<float>(y), s};
      if (n < kCandidates) candidate_count_[cell] = static_cast<std::uint8_t>((candidate_count_[cell] & 0xF0) | (n + 1));
    }
  }
  std::int32_t count = 0;
  for (std::int32_t c = 0; c < cells_x_ * cells_y_ && count < capacity; ++c) {
    const std::int32_t n = candidate_count_[c] & 15;
    std::int32_t held = candidate_count_[c] >> 4;
    const Corner* list = candidates_ + static_cast<std::size_t>(c) * kCandidates;
    for (std::int32_t k = 0; k < n && held < config_.per_cell && count < capacity; ++k) {
      if (occupied(list[k].x, list[k].y)) continue;
      mark(list[k].x, list[k].y);
      out[count++] = list[k];
      ++held;
    }
    // Taken corners hold their places for a later relaxed pass.
    candidate_count_[c] = static_cast<std::uint8_t>((held < 15 ? held : 15) << 4);
  }
  return count;
}

std::uint32_t CornerDetector::row_cost_units() const {
  // ~12 instructions a pixel for the gradients, ~60 for the 3x3 tensor and eigenvalue.
  return static_cast<std::uint32_t>(image_.width > 0 ? image_.width : max_w_) * 72u / 1000u + 1u;
}

}  // namespace slipnav::vo
