// Ground-side stereo scoring against ground truth. See StereoEvalCore.hpp.
#include "sim_io/stereo_tools/StereoEvalCore.hpp"

#include <algorithm>
#include <ctime>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "components/stereo/SgmMatcher.hpp"
#include "platform/base/InitArena.hpp"

namespace slipnav::ground {
namespace {

// CPU time of this thread: every matcher runs on the calling thread (OpenCV with one thread), and
// on a shared machine wall time would mostly measure the other processes.
double now_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

cv::Mat fixed16_to_float(const cv::Mat& d16) {
  cv::Mat f(d16.size(), CV_32F);
  for (int y = 0; y < d16.rows; ++y) {
    const short* s = d16.ptr<short>(y);
    float* o = f.ptr<float>(y);
    for (int x = 0; x < d16.cols; ++x) o[x] = s[x] < 0 ? -1.0f : static_cast<float>(s[x]) / 16.0f;
  }
  return f;
}

int round16(int d) { return (d + 15) / 16 * 16; }

}  // namespace

double score_disparity(const cv::Mat& disparity, const cv::Mat& truth, double* density) {
  std::int64_t known = 0, bad = 0, valid = 0;
  for (int y = 0; y < truth.rows; ++y) {
    const float* t = truth.ptr<float>(y);
    const float* d = disparity.ptr<float>(y);
    for (int x = 0; x < truth.cols; ++x) {
      if (!(t[x] > 0.0f)) continue;
      ++known;
      if (!(d[x] >= 0.0f)) {
        ++bad;
        continue;
      }
      ++valid;
      if (std::fabs(d[x] - t[x]) > 1.0f) ++bad;
    }
  }
  if (density != nullptr) *density = known == 0 ? 0.0 : static_cast<double>(valid) / static_cast<double>(known);
  return known == 0 ? 1.0 : static_cast<double>(bad) / static_cast<double>(known);
}

cv::Mat run_opencv_sgbm(const cv::Mat& left, const cv::Mat& right, int num_disparities) {
  cv::Ptr<cv::StereoSGBM> sgbm =
      cv::StereoSGBM::create(0, round16(num_disparities), 5, 8 * 25, 32 * 25, 1, 63, 10, 100, 2, cv::StereoSGBM::MODE_SGBM);
  cv::Mat d16;
  sgbm->compute(left, right, d16);
  return fixed16_to_float(d16);
}

cv::Mat run_opencv_bm(const cv::Mat& left, const cv::Mat& right, int num_disparities) {
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(round16(num_disparities), 9);
  bm->setUniquenessRatio(10);
  bm->setSpeckleWindowSize(100);
  bm->setSpeckleRange(2);
  bm->setDisp12MaxDiff(1);
  cv::Mat d16;
  bm->compute(left, right, d16);
  return fixed16_to_float(d16);
}

bool load_truth(const std::string& path, double scale, cv::Mat* truth, std::string* error) {
  const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (raw.empty() || raw.channels() != 1 || scale <= 0.0) {
    *error = "cannot read ground truth " + path;
    return false;
  }
  raw.convertTo(*truth, CV_32F, 1.0 / scale);
  return true;
}

bool load_grey(const std::string& path, cv::Mat* grey, std::string* error) {
  *grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (grey->empty()) {
    *error = "cannot read image " + path;
    return false;
  }
  return true;
}

bool score_pair(const cv::Mat& left, const cv::Mat& right, const cv::Mat& truth, int max_disparity, int repeats,
                PairScores* scores, std::string* error) {
  if (left.empty() || left.size() != right.size() || left.size() != truth.size() || left.type() != CV_8UC1 ||
      right.type() != CV_8UC1 || max_disparity < 1 || max_disparity > SgmMatcher::kMaxDisparities) {
    *error = "images, truth and disparity range do not match";
    return false;
  }
  const int nd = round16(max_disparity);
  repeats = std::max(1, repeats);
  cv::setNumThreads(1);

  // Ours: arena sized for this image.
  SgmConfig config;
  config.max_width = left.cols;
  config.max_height = left.rows;
  config.max_disparities = nd;
  InitArena arena;
  if (!arena.reserve(SgmMatcher::arena_bytes(config))) {
    *error = "arena reservation failed";
    return false;
  }
  SgmMatcher matcher;
  if (!ok(matcher.init(arena, config))) {
    *error = "matcher init failed";
    return false;
  }
  cv::Mat ours(left.size(), CV_32F);
  const ConstImageU8 l(left.data, left.cols, left.rows, static_cast<std::int32_t>(left.step), 1);
  const ConstImageU8 r(right.data, right.cols, right.rows, static_cast<std::int32_t>(right.step), 1);
  ImageF32 out;
  out.data = ours.ptr<float>(0);
  out.width = ours.cols;
  out.height = ours.rows;
  out.stride_floats = static_cast<std::int32_t>(ours.step / sizeof(float));

  double best_ours = 1e300, best_sgbm = 1e300, best_bm = 1e300;
  cv::Mat sgbm, bm;
  try {
    for (int i = 0; i < repeats; ++i) {
      double t0 = now_ms();
      if (!ok(matcher.match(l, r, nd, out))) {
        *error = "matcher rejected the pair";
        return false;
      }
      double t1 = now_ms();
      best_ours = std::min(best_ours, t1 - t0);
      t0 = now_ms();
      sgbm = run_opencv_sgbm(left, right, nd);
      t1 = now_ms();
      best_sgbm = std::min(best_sgbm, t1 - t0);
      t0 = now_ms();
      bm = run_opencv_bm(left, right, nd);
      t1 = now_ms();
      best_bm = std::min(best_bm, t1 - t0);
    }
  } catch (const cv::Exception& e) {
    *error = std::string("OpenCV: ") + e.what();
    return false;
  }
  scores->slipnav.disparity = ours;
  scores->slipnav.time_ms = best_ours;
  scores->slipnav.bad_pixel_rate = score_disparity(ours, truth, &scores->slipnav.density);
  scores->opencv_sgbm.disparity = sgbm;
  scores->opencv_sgbm.time_ms = best_sgbm;
  scores->opencv_sgbm.bad_pixel_rate = score_disparity(sgbm, truth, &scores->opencv_sgbm.density);
  scores->opencv_bm.disparity = bm;
  scores->opencv_bm.time_ms = best_bm;
  scores->opencv_bm.bad_pixel_rate = score_disparity(bm, truth, &scores->opencv_bm.density);
  return true;
}

cv::Mat disparity_png(const cv::Mat& disparity, int max_disparity) {
  cv::Mat png(disparity.size(), CV_8U);
  const double k = 255.0 / std::max(1, max_disparity);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    unsigned char* o = png.ptr<unsigned char>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      o[x] = d[x] < 0.0f ? 0 : cv::saturate_cast<unsigned char>(d[x] * k);
    }
  }
  return png;
}

}  // namespace slipnav::ground
