#pragma once
// SgmMatcher: dense stereo matching over fixed buffers (no heap after init).
//
// Purpose: disparity of a rectified grey pair (left reference), for range and the elevation map.
// Method (after Hirschmueller's semi-global matching and OpenCV's single-pass MODE_SGBM):
//   - 9x7 census transform (62 bits per pixel, border replicated), matching cost = Hamming
//     distance of the census words (0..62) summed over a small box (3x3 by default), row by row;
//   - semi-global aggregation along 5 paths in one top-to-bottom pass (left-to-right,
//     right-to-left, top, top-left, top-right) with penalties P1 (|dd| = 1) and P2 (|dd| > 1),
//     P2 optionally reduced across strong intensity edges;
//   - winner-take-all with a uniqueness test, parabola sub-pixel refinement, and a left-right
//     consistency check on the same aggregated costs (right disparities by the left winners' votes);
//   - left border pixels (x < disparities) are matched over the disparities that exist (d <= x);
//   - optionally a 3x3 median of the disparity (one row behind the matching, so slicing is kept).
// Inputs: two rectified 8-bit single-channel images of the same size (<= configured max).
// Outputs: ImageF32 disparity in pixels (left image), -1 = no disparity.
// Limits: width <= max_width, height <= max_height, disparities <= max_disparities (rounded up
//   to 16, at most 256). Memory is O(width * disparities) from the InitArena (rows, not volumes).
// Slicing: begin() then run_slice(budget) processes whole rows; one row costs
//   units_per_row() work units (disparities / 16). match() is the full-frame call.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/interfaces/Image.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

struct SgmConfig {
  std::int32_t max_width = 320;
  std::int32_t max_height = 240;
  std::int32_t max_disparities = 64;  // capacity; rounded up to a multiple of 16
  // Penalties in cost units (a cost is a sum of (2r+1)^2 Hamming distances of 0..62). Defaults
  // tuned on the Middlebury pairs (tsukuba, venus, teddy, cones) for the 3x3 box.
  std::int16_t p1 = 60;               // penalty for a disparity change of 1
  std::int16_t p2 = 800;              // penalty for larger changes
  std::int16_t p2_min = 300;          // P2 across an intensity edge (adaptive P2); = p2 disables
  std::int16_t edge_threshold = 24;   // grey-level step along a path that counts as an edge
  std::int32_t cost_radius = 1;       // census costs summed over a (2r+1)^2 box; 0..2
  std::int32_t uniqueness_pct = 5;    // 0 disables
  std::int32_t lr_max_diff = 1;       // < 0 disables the left-right check
  bool subpixel = true;
  bool median3 = true;     // 3x3 median of the disparity (fills isolated holes, removes speckles)
  // x86: use the AVX2 clone when the CPU has it (bit-identical results). Off by default: on this
  // project's x86 build host (AMD EPYC) it measured slower than the SSE2 kernel.
  bool allow_avx2 = false;
};

class SgmMatcher {
 public:
  static constexpr float kInvalid = -1.0f;
  static constexpr std::int32_t kMaxDisparities = 256;

  SgmMatcher() = default;
  SgmMatcher(const SgmMatcher&) = delete;
  SgmMatcher& operator=(const SgmMatcher&) = delete;

  // Takes every buffer from the arena. InvalidArgument on a bad configuration, CapacityExceeded
  // when the arena is too small.
  Status init(InitArena& arena, const SgmConfig& config);
  // Bytes init() will take for a configuration (to size an arena).
  static std::size_t arena_bytes(const SgmConfig& config);

  // Starts a frame: checks the images and output, resets the row state. num_disparities is the
  // search range [0, num_disparities). On error nothing is started (and the error is counted).
  Status begin(ConstImageU8 left, ConstImageU8 right, std::int32_t num_disparities, ImageF32 out);
  // Processes rows while the budget allows; true when the frame is complete.
  bool run_slice(WorkBudget& budget);
  // Full frame: begin + all rows.
  Status match(ConstImageU8 left, ConstImageU8 right, std::int32_t num_disparities, ImageF32 out);

  bool busy() const { return active_; }
  std::int32_t rows_done() const { return row_; }
  std::uint32_t units_per_row() const { return static_cast<std::uint32_t>(dp_ / 16); }
  std::uint64_t frames_completed() const { return frames_; }
  std::uint64_t rejected_frames() const { return rejected_; }
  bool initialized() const { return initialized_; }
  const SgmConfig& config() const { return config_; }

 private:
  void reset_row_state();
  void process_row(std::int32_t y);       // dispatches to one of the two clones below
  template <typename V>
  void process_row_body(std::int32_t y);  // the row kernel on V vectors (inlined into the clones)
  void process_row_avx2(std::int32_t y);
  void census_row(const ConstImageU8& img, std::int32_t y, std::uint64_t* out);
  void raw_cost_row(std::int32_t y);  // census of row y, Hamming costs, horizontal box -> ring
  void cost_row(std::int32_t y);      // vertical box of the ring rows -> cost_
  void median_row(std::int32_t y);    // 3x3 median of output row y from the unfiltered ring
  struct Winner {
    std::int32_t dmax = 0;  // the largest disparity this pixel can have
    std::int16_t min_s = 0, bd = 0;  // the winning cost and disparity
    std::int32_t s_lo = 0, s_hi = 0, s_0 = 0;  // costs at bd - 1, bd + 1, bd (sub-pixel fit)
    bool valid = true;  // passed the uniqueness test
  };
  template <typename V>
  Winner pick_winner(std::int16_t* s, std::int32_t x, std::int16_t smin) const;
  void edge_flags(std::int32_t y);    // edge flags of row y for the adaptive P2
  void finish_row(std::int32_t y);    // left-right check into the output row, then the median

  SgmConfig config_{};
  bool initialized_ = false;
  bool active_ = false;
  std::int32_t cap_w_ = 0, cap_h_ = 0, cap_d_ = 0;
  std::int32_t ls_ = 0;  // stride of one path slot (disparities + 16 pad)
  // Frame state.
  ConstImageU8 left_{}, right_{};
  ImageF32 out_{};
  std::int32_t w_ = 0, h_ = 0, nd_ = 0, dp_ = 0;
  std::int32_t row_ = 0;
  std::uint64_t frames_ = 0, rejected_ = 0;
  // Buffers (arena).
  std::uint8_t* pad_rows_ = nullptr;    // 7 rows of (w + 8) for the census window
  std::uint8_t* planes_ = nullptr;      // 8 bit planes of w
  std::uint64_t* census_l_ = nullptr;   // w
  std::uint64_t* census_r_ = nullptr;   // w
  std::int16_t* cost_ = nullptr;        // w * dp
  std::int16_t* raw_ = nullptr;         // w * dp Hamming costs of one row
  std::int16_t* ring_[5] = {};          // horizontally boxed rows, 2r+1 of them
  std::int32_t next_raw_ = 0;           // next row whose boxed costs go into the ring
  std::int16_t* sum_ = nullptr;         // w * dp
  std::int16_t* lpath_[2][3] = {};      // prev/cur row for top-left, top, top-right: (w + 2) slots
  std::int16_t* lmin_[2][3] = {};       // (w + 2) minima
  std::int16_t* lh_[2] = {};            // horizontal path, two slots
  std::uint8_t* edge_up_[3] = {};       // per x: edge flag towards the previous row (tl, t, tr)
  std::uint8_t* edge_h_ = nullptr;      // per x: edge flag towards x - 1
  float* disp_row_ = nullptr;           // w
  float* orig_[3] = {};                 // unfiltered disparity rows for the median (ring of 3)
  std::int16_t* best_d_ = nullptr;      // w, integer winner (or -1)
  std::int16_t* right_cost_ = nullptr;  // w
  std::int16_t* right_disp_ = nullptr;  // w
  int cur_ = 0;                         // which of the two row buffers is current
  bool use_popcnt_ = false;
  bool use_avx2_ = false;
};

}  // namespace slipnav
