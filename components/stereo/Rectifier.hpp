#pragma once
// Rectifier: per-frame stereo rectification by our own bilinear remap over fixed maps.
// Inputs: raw 8-bit grey images (left = camera 0, right = camera 1). Outputs: rectified images.
// The maps are computed once at init (OpenCV stereoRectify + initUndistortRectifyMap, or any float
// maps) and stored in the InitArena as fixed point: source pixel (int16 x, y) and 5-bit fractional
// bilinear weights (OpenCV's INTER_BITS), so the periodic path allocates nothing. Sources outside
// the raw image read as 0 (as cv::remap with BORDER_CONSTANT). Rows can be done in slices.
// Limits: images up to 32767 px a side; output size = the rectified size given at init.
#include <cstddef>
#include <cstdint>

#include "components/interfaces/Image.hpp"
#include "components/interfaces/Pose.hpp"
#include "components/stereo/StereoCalibration.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

class Rectifier {
 public:
  struct Entry {
    std::int16_t x = 0, y = 0;  // integer source pixel (top-left of the 2x2)
    std::uint8_t fx = 0, fy = 0;  // fractions in 1/32
    std::uint8_t inside = 0;      // all four taps inside the source image
    std::uint8_t pad = 0;
  };

  Rectifier() = default;
  Rectifier(const Rectifier&) = delete;
  Rectifier& operator=(const Rectifier&) = delete;

  // OpenCV rectification (alpha as cv::stereoRectify: 0 = only valid pixels, 1 = all source pixels).
  // Output size = the calibration's image size. Fails with InvalidArgument on a bad calibration.
  Status init(InitArena& arena, const StereoCalibration& cal, double alpha = 0.0);
  // Any float maps (row-major out_w x out_h, source pixel coordinates), e.g. for tests.
  Status init_from_maps(InitArena& arena, std::int32_t src_w, std::int32_t src_h, std::int32_t out_w,
                        std::int32_t out_h, const float* map_x[2], const float* map_y[2]);
  static std::size_t arena_bytes(std::int32_t out_w, std::int32_t out_h) {
    return 2 * (static_cast<std::size_t>(out_w) * static_cast<std::size_t>(out_h) * sizeof(Entry) + 64);
  }

  // Rectifies rows [row_begin, row_end) of camera `which` (0 left, 1 right).
  Status rectify_rows(int which, ConstImageU8 raw, ImageU8 out, std::int32_t row_begin, std::int32_t row_end);
  Status rectify(int which, ConstImageU8 raw, ImageU8 out) { return rectify_rows(which, raw, out, 0, out_h_); }

  bool initialized() const { return maps_[0] != nullptr; }
  std::int32_t width() const { return out_w_; }
  std::int32_t height() const { return out_h_; }
  std::int32_t source_width() const { return src_w_; }
  std::int32_t source_height() const { return src_h_; }
  // Rectified left camera (and the right one shares it, shifted by the baseline along x).
  const PinholeCamera& camera() const { return camera_; }
  double baseline_m() const { return baseline_m_; }
  // Rotation from the raw left camera frame into the rectified left camera frame (R1).
  const Eigen::Matrix3d& rectifying_rotation() const { return r1_; }
  std::uint64_t rejected_calls() const { return rejected_; }

 private:
  Status store_maps(InitArena& arena, const float* map_x[2], const float* map_y[2]);

  Entry* maps_[2] = {};
  std::int32_t src_w_ = 0, src_h_ = 0, out_w_ = 0, out_h_ = 0;
  PinholeCamera camera_{};
  double baseline_m_ = 0.0;
  Eigen::Matrix3d r1_ = Eigen::Matrix3d::Identity();
  std::uint64_t rejected_ = 0;
};

}  // namespace slipnav
