#pragma once
// Grey image pyramids over fixed buffers, bilinear sampling, and the two optical-flow kernels of
// the visual odometry: pyramidal Lucas-Kanade tracking (2-D translation, OpenCV's formulation:
// template and its gradient from the previous image, Gauss-Newton on the next) and the same-row
// stereo match of a feature (SAD search along the row, then a 1-D Lucas-Kanade refinement with a
// brightness offset, for sub-pixel disparity).
// Inputs: 8-bit grey images of at most the configured size. Outputs: sub-pixel positions.
// Limits: at most kMaxLevels levels; window half size at most kMaxHalfWindow. Nothing allocates
// after init (buffers come from the InitArena).
#include <cstddef>
#include <cstdint>

#include "platform/base/InitArena.hpp"
#include "components/interfaces/Image.hpp"

namespace slipnav::vo {

constexpr int kMaxLevels = 5;
constexpr int kMaxHalfWindow = 10;

class Pyramid {
 public:
  // Buffers for levels of max_w x max_h and its halvings. False when the arena is exhausted.
  bool init(InitArena& arena, std::int32_t max_w, std::int32_t max_h, int levels);
  // Copies img into level 0 (sizes must fit). Levels above are built by build_level().
  bool set_base(ConstImageU8 img);
  // Level l (1..levels-1) from level l-1 by 2x2 averaging, rows [y0, y1) of level l.
  void build_rows(int level, std::int32_t y0, std::int32_t y1);
  int levels() const { return levels_; }
  ConstImageU8 level(int l) const { return ConstImageU8(img_[l]); }

 private:
  int levels_ = 0;
  std::int32_t max_w_ = 0, max_h_ = 0;
  ImageU8 img_[kMaxLevels]{};
};

// Bilinear sample of a grey image at (x, y); the caller keeps (x, y) inside [0, w-1] x [0, h-1].
inline float sample(const ConstImageU8& im, float x, float y) {
  const std::int32_t x0 = static_cast<std::int32_t>(x), y0 = static_cast<std::int32_t>(y);
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  const std::int32_t x1 = x0 + 1 < im.width ? x0 + 1 : x0;
  const std::uint8_t* r0 = im.row(y0);
  const std::uint8_t* r1 = y0 + 1 < im.height ? im.row(y0 + 1) : r0;
  const float top = static_cast<float>(r0[x0]) + ax * (static_cast<float>(r0[x1]) - static_cast<float>(r0[x0]));
  const float bot = static_cast<float>(r1[x0]) + ax * (static_cast<float>(r1[x1]) - static_cast<float>(r1[x0]));
  return top + ay * (bot - top);
}

struct LkParams {
  int half_window = 7;       // (2h+1)^2 window
  int max_iterations = 20;   // per level
  float epsilon_px = 0.01f;  // stop when the update is smaller
  float min_eigen = 1e-3f;   // of the window's normalised gradient matrix: below, no track
};

// Tracks (x, y) of pyramid a into pyramid b starting from the guess (gx, gy) (level-0 pixels).
// Returns false when the point leaves the image or the window has no usable gradient.
// `iterations` (optional) is increased by the Gauss-Newton iterations run over all levels (a
// track that does not converge runs max_iterations a level: the caller charges what was run).
bool track_lk(const Pyramid& a, const Pyramid& b, float x, float y, float gx, float gy, const LkParams& params,
              float* out_x, float* out_y, std::int32_t* iterations = nullptr);

struct StereoMatchParams {
  int half_window = 4;             // SAD window (2h+1)^2
  std::int32_t max_disparity = 64;  // pixels, search range [min, max]
  float min_disparity = 0.5f;
  float uniqueness = 0.9f;          // best SAD must be below uniqueness x second best (beyond +-1 px)
  int refine_half_window = 5;       // 1-D Lucas-Kanade refinement window
  float max_refine_shift_px = 1.0f;  // refinement moving further than this = no match
};

// Disparity of left pixel (x, y) on the same row of the right image. False when no unique match.
bool match_stereo(const ConstImageU8& left, const ConstImageU8& right, float x, float y,
                  const StereoMatchParams& params, float* disparity);

// Work of one call, in the units of VoCost (VisualOdometry.hpp): estimated instructions / 1000.
std::uint32_t lk_cost_units(int levels, const LkParams& params);
// Work of `calls` track_lk calls over `levels` levels that ran `iterations` iterations in all.
std::uint32_t lk_run_cost_units(int calls, int levels, std::int32_t iterations, const LkParams& params);
std::uint32_t stereo_cost_units(const StereoMatchParams& params);

}  // namespace slipnav::vo
