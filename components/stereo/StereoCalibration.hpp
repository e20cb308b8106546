#pragma once
// Stereo calibration: the two cameras' intrinsics and distortion and the right camera's pose in the
// left camera's frame (OpenCV convention: x_right = R * x_left + T, T in metres). Stored as OpenCV
// FileStorage YAML with keys K1 D1 K2 D2 R T image_width image_height (written by
// `slipnav calibrate-stereo`). Loading is init-time only; it reads with the strict CalibrationYaml
// reader (never cv::FileStorage, whose parser can hang on a corrupt file).
#include <cstdint>

#include "platform/base/Status.hpp"

namespace slipnav {

struct StereoCalibration {
  double k1[9] = {};  // row-major 3x3
  double d1[8] = {};  // k1 k2 p1 p2 k3 k4 k5 k6 (unused = 0)
  double k2[9] = {};
  double d2[8] = {};
  double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double t[3] = {};
  std::int32_t image_width = 0;
  std::int32_t image_height = 0;
  double rms_px = -1.0;  // reprojection error of the calibration, when known
  bool valid() const { return image_width > 0 && image_height > 0 && k1[0] > 0 && k2[0] > 0; }
};

// Reads a calibration.yaml (init only). BadData when a key is missing or malformed.
Status load_stereo_calibration(const char* path, StereoCalibration* out);
// Writes one (ground tools). IoError on failure.
Status save_stereo_calibration(const char* path, const StereoCalibration& cal);

}  // namespace slipnav
