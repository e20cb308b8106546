#pragma once
// Ground-side stereo scoring: runs our SgmMatcher, OpenCV's StereoSGBM and StereoBM (one thread)
// on one rectified pair and scores each against ground truth. Desktop only (allocates freely).
//   bad_pixel_rate: fraction of the pixels with ground truth (truth > 0) whose disparity is missing
//     or off by more than 1 px (full image, "no disparity" counts as bad);
//   density: fraction of those pixels that got a disparity; time_ms: best of `repeats` runs, in
//     CPU time of the calling thread (all three run on it: OpenCV with cv::setNumThreads(1)).
#include <opencv2/core.hpp>
#include <string>

namespace slipnav::ground {

struct MatcherScore {
  double bad_pixel_rate = 1.0;
  double density = 0.0;
  double time_ms = 0.0;
  cv::Mat disparity;  // CV_32F pixels, < 0 = none
};

struct PairScores {
  MatcherScore slipnav, opencv_sgbm, opencv_bm;
};

// truth: CV_32F disparity in pixels, 0 = unknown. Grey CV_8U inputs of the same size.
double score_disparity(const cv::Mat& disparity, const cv::Mat& truth, double* density);
// The OpenCV references with the settings (grey input, MODE_SGBM, block 5, P1 8*25,
// P2 32*25, uniqueness 10, speckle 100/2, disp12MaxDiff 1, preFilterCap 63); BM block 9.
cv::Mat run_opencv_sgbm(const cv::Mat& left, const cv::Mat& right, int num_disparities);
cv::Mat run_opencv_bm(const cv::Mat& left, const cv::Mat& right, int num_disparities);
// Loads a Middlebury truth image and divides by the scale (0 stays unknown).
bool load_truth(const std::string& path, double scale, cv::Mat* truth, std::string* error);
bool load_grey(const std::string& path, cv::Mat* grey, std::string* error);
// Scores all three matchers on one pair; num_disparities = max_disparity rounded up to 16.
bool score_pair(const cv::Mat& left, const cv::Mat& right, const cv::Mat& truth, int max_disparity,
                int repeats, PairScores* scores, std::string* error);
// 8-bit visualisation: d * 255 / max_disparity, 0 where none.
cv::Mat disparity_png(const cv::Mat& disparity, int max_disparity);

}  // namespace slipnav::ground
