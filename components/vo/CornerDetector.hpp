#pragma once
// CornerDetector: Shi-Tomasi corners (the smaller eigenvalue of the 3x3-summed structure tensor
// of Sobel gradients) chosen on a grid so that features spread over the whole image: every grid
// cell keeps its best local maxima, none closer than min_distance_px to another feature or to a
// feature already tracked there (occupancy grid). Features on a grid make the motion estimate well
// conditioned; the strongest corners of an image cluster on a few objects.
// Inputs: a grey image of at most the configured size, sliced in rows (run_rows). Outputs:
// corner positions (integer pixels) and scores. Limits: kMaxCells grid cells, kCandidates per
// cell. Buffers from the InitArena; nothing allocates after init.
#include <cstdint>

#include "platform/base/InitArena.hpp"
#include "components/interfaces/Image.hpp"

namespace slipnav::vo {

struct CornerConfig {
  std::int32_t cell_px = 32;         // grid cell side
  std::int32_t per_cell = 4;         // features a cell may hold (tracked ones included)
  std::int32_t min_distance_px = 8;  // between features
  float quality_level = 0.01f;       // score >= quality_level x the image's best score (not in the relaxed pass)
  // Absolute floor: the smaller eigenvalue must show a gradient of at least this many grey levels a
  // pixel in both directions (~6 sigma of the simulator's sensor noise, sigma 2, through Sobel).
  float min_gradient = 3.0f;
  // An image that gives too few corners at that floor (low-contrast sand) is searched again at this
  // one: ~3.5 sigma of the gradient noise (sigma 2 a colour channel, independent: 1.34 in grey;
  // Sobel / 8 keeps sqrt(12) / 8 of it, 0.58 a pixel). Weak corners only where strong ones are few.
  float relaxed_gradient = 2.0f;
  std::int32_t border_px = 8;        // no corners this close to the image edge
};

struct Corner {
  float x = 0, y = 0;
  float score = 0;
};

class CornerDetector {
 public:
  static constexpr std::int32_t kMaxCells = 1024;
  static constexpr std::int32_t kCandidates = 8;

  bool init(InitArena& arena, std::int32_t max_w, std::int32_t max_h, const CornerConfig& config);
  // Starts a new image (kept by reference until select()).
  bool begin(ConstImageU8 image);
  // Scores up to `rows` more rows; true when the image is done.
  bool run_rows(std::int32_t rows);
  // Occupancy of features that exist already (call between begin() and select()).
  void occupy(float x, float y);
  // Picks corners into out[0..capacity); returns the count. The image must be done. relaxed: the
  // floor is relaxed_gradient; called after a first select(), it adds corners the first did not
  // take (the cells' limits count the corners taken before).
  std::int32_t select(Corner* out, std::int32_t capacity, bool relaxed = false);
  // Cost of scoring one row, in VoCost units (estimated instructions / 1000).
  std::uint32_t row_cost_units() const;
  std::int32_t rows_total() const { return image_.height + 1; }
  bool rows_done() const { return next_row_ > image_.height; }

 private:
  void gradient_row(std::int32_t y);
  void score_row(std::int32_t y);
  bool occupied(float x, float y) const;
  void mark(float x, float y);

  CornerConfig config_{};
  std::int32_t max_w_ = 0, max_h_ = 0;
  ConstImageU8 image_{};
  std::int16_t* gx_ = nullptr;
  std::int16_t* gy_ = nullptr;
  float* score_ = nullptr;
  std::uint8_t* occupancy_ = nullptr;
  std::int32_t occ_w_ = 0, occ_h_ = 0;
  Corner* candidates_ = nullptr;       // kMaxCells x kCandidates, best first
  std::uint8_t* candidate_count_ = nullptr;
  std::int32_t cells_x_ = 0, cells_y_ = 0;
  std::int32_t next_row_ = 0;
  float best_score_ = 0;
};

}  // namespace slipnav::vo
