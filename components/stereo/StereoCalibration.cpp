// calibration.yaml reading and writing with OpenCV FileStorage (init-time / ground only).
#include "components/stereo/StereoCalibration.hpp"

#include <exception>

#include <opencv2/core.hpp>

namespace slipnav {
namespace {

bool read_mat(const cv::FileStorage& fs, const char* key, int rows, int max_cols, double* out) {
  // The matrix header is checked before OpenCV allocates what it declares (fuzz_calibration: a
  // "rows: 80000000" made it try 80 GB).
  const cv::FileNode node = fs[key];
  if (!node.isMap()) return false;
  const long long r = static_cast<int>(node["rows"]), c = static_cast<int>(node["cols"]);
  if (r <= 0 || c <= 0 || r * c > static_cast<long long>(rows) * max_cols) return false;
  cv::Mat m;
  node >> m;
  if (m.empty() || m.total() > static_cast<std::size_t>(rows) * static_cast<std::size_t>(max_cols) || m.total() < static_cast<std::size_t>(rows)) {
    return false;
  }
  m.convertTo(m, CV_64F);
  m = m.reshape(1, 1);
  // + 0.0 turns -0.0 into +0.0: OpenCV writes both as "0.", so without it a calibration saved and
  // loaded again would differ in a bit (fuzz_calibration's round-trip property found a "-0.0").
  for (int i = 0; i < static_cast<int>(m.total()); ++i) out[i] = m.at<double>(0, i) + 0.0;
  return true;
}

}  // namespace

Status load_stereo_calibration(const char* path, StereoCalibration* out) {
  if (path == nullptr || out == nullptr) return Status::InvalidArgument;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return Status::IoError;
    StereoCalibration c;
    if (!read_mat(fs, "K1", 9, 1, c.k1) || !read_mat(fs, "K2", 9, 1, c.k2) || !read_mat(fs, "D1", 1, 8, c.d1) ||
        !read_mat(fs, "D2", 1, 8, c.d2) || !read_mat(fs, "R", 9, 1, c.r) || !read_mat(fs, "T", 3, 1, c.t)) {
      return Status::BadData;
    }
    c.image_width = static_cast<int>(fs["image_width"]);
    c.image_height = static_cast<int>(fs["image_height"]);
    if (!fs["rms_px"].empty()) c.rms_px = static_cast<double>(fs["rms_px"]);
    if (!c.valid()) return Status::BadData;
    *out = c;
    return Status::Ok;
  } catch (const cv::Exception&) {
    return Status::BadData;
  } catch (const std::exception&) {
    // OpenCV's parser lets std::length_error escape on some malformed files (found by fuzz_calibration).
    return Status::BadData;
  }
}

namespace {
// 5 coefficients (k1 k2 p1 p2 k3), or all 8 when the rational model's k4..k6 are in use: a
// calibration that is loaded and saved again keeps every coefficient (fuzz_calibration found
// k4..k6 dropped).
int distortion_count(const double* d) { return d[5] != 0.0 || d[6] != 0.0 || d[7] != 0.0 ? 8 : 5; }
}  // namespace

Status save_stereo_calibration(const char* path, const StereoCalibration& c) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return Status::IoError;
    fs << "K1" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.k1));
    fs << "D1" << cv::Mat(1, distortion_count(c.d1), CV_64F, const_cast<double*>(c.d1));
    fs << "K2" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.k2));
    fs << "D2" << cv::Mat(1, distortion_count(c.d2), CV_64F, const_cast<double*>(c.d2));
    fs << "R" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.r));
    fs << "T" << cv::Mat(3, 1, CV_64F, const_cast<double*>(c.t));
    fs << "image_width" << c.image_width << "image_height" << c.image_height;
    fs << "rms_px" << c.rms_px;
    return Status::Ok;
  } catch (const cv::Exception&) {
    return Status::IoError;
  } catch (const std::exception&) {
    return Status::IoError;
  }
}

}  // namespace slipnav
