#pragma once
// CoarseShift: the whole image's shift between two frames, found by exhaustive search on a small
// image (the top pyramid level averaged 2x2 once more: 40x30 for a 320x240 camera), for the
// tracker's recovery when a turn moves the features further than the pyramid's Lucas-Kanade
// reaches from its prediction (a yaw of 15 degrees is ~70 px at 320 px and 66 degrees field of
// view; three levels of a 15x15 window reach ~25 px). The idea of Klein & Murray's "small blurry
// image" (PTAM): at that size every shift is cheap to try, and a rotation moves the whole image.
// Score: mean absolute difference over the overlap (at least min_overlap of the small image),
// integer arithmetic (deterministic); the best shift is refined to sub-pixel by a parabola through
// its neighbours. Output in pixels of the level the small image was made from times `scale`.
// Inputs: two grey images of the same size (at most the configured one). Allocation free after
// init: the two small images come from the InitArena.
#include <cstdint>

#include "components/interfaces/Image.hpp"
#include "platform/base/InitArena.hpp"

namespace slipnav::vo {

struct CoarseShiftConfig {
  double max_shift_fraction_x = 0.35;  // searched shifts: +- this of the small image's width
  double max_shift_fraction_y = 0.35;  // and height
  double min_overlap = 0.4;            // of the small image's area, for a shift to be scored
};

class CoarseShift {
 public:
  // Buffers for images up to max_w x max_h (the level the small image is made from).
  bool init(InitArena& arena, std::int32_t max_w, std::int32_t max_h, const CoarseShiftConfig& config);
  // Shift (dx, dy) that moves `from` onto `to`: to(x + dx, y + dy) ~ from(x, y), in pixels of
  // these images. False when the images are too small or differ in size.
  bool estimate(const ConstImageU8& from, const ConstImageU8& to, float* dx, float* dy);
  // Work of one estimate for images of w x h, in VoCost units (~1000 instructions).
  std::uint32_t cost_units(std::int32_t w, std::int32_t h) const;

 private:
  void shrink(const ConstImageU8& in, std::uint8_t* out) const;
  // Mean absolute difference at shift (sx, sy) of the small images, as sum and count.
  bool score(std::int32_t sx, std::int32_t sy, std::uint64_t* sum, std::uint64_t* count) const;

  CoarseShiftConfig config_{};
  std::uint8_t* a_ = nullptr;
  std::uint8_t* b_ = nullptr;
  std::int32_t max_w_ = 0, max_h_ = 0;
  std::int32_t w_ = 0, h_ = 0;  // small image size of the current estimate
};

}  // namespace slipnav::vo
