#pragma once
// Ground-side stereo calibration from chessboard pairs (OpenCV): each camera alone
// (calibrateCamera), then the pair (stereoCalibrate with those intrinsics as the guess).
#include <string>
#include <utility>
#include <vector>

#include "components/stereo/StereoCalibration.hpp"

namespace slipnav::ground {

struct StereoCalibrationReport {
  StereoCalibration calibration;
  double rms_px = -1;        // stereo reprojection RMS (pixels)
  double left_rms_px = -1;   // single-camera RMS
  double right_rms_px = -1;
  int pairs_total = 0;
  int pairs_used = 0;        // the board was found in both images
  double baseline_m = 0;
};

// Reads an OpenCV image list (e.g. stereo_calib.xml: left, right, left, right...); relative names
// are resolved against the list's folder.
bool read_image_list(const std::string& path, std::vector<std::pair<std::string, std::string>>* pairs,
                     std::string* error);
// Pairs left*/right* files of a folder, sorted by name.
bool list_folder_pairs(const std::string& dir, std::vector<std::pair<std::string, std::string>>* pairs,
                       std::string* error);
// board_w x board_h inner corners, squares of square_m metres.
bool calibrate_stereo(const std::vector<std::pair<std::string, std::string>>& pairs, int board_w, int board_h,
                      double square_m, StereoCalibrationReport* report, std::string* error);

}  // namespace slipnav::ground
