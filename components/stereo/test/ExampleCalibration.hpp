#pragma once
// Test helper: a small, valid stereo calibration (320 x 240, 0.12 m baseline, no distortion).
#include "components/stereo/StereoCalibration.hpp"

namespace slipnav::test {

inline StereoCalibration example_calibration() {
  StereoCalibration c;
  const double k[9] = {400.5, 0, 160.25, 0, 401.75, 120.125, 0, 0, 1};
  for (int i = 0; i < 9; ++i) c.k1[i] = c.k2[i] = k[i];
  c.t[0] = -0.12;
  c.image_width = 320;
  c.image_height = 240;
  return c;
}

}  // namespace slipnav::test
