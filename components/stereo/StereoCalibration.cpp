// calibration.yaml reading and writing with OpenCV FileStorage (init-time / ground only).
#include "components/stereo/StereoCalibration.hpp"

#include <opencv2/core.hpp>

namespace slipnav {
namespace {

bool read_mat(const cv::FileStorage& fs, const char* key, int rows, int max_cols, double* out) {
  cv::Mat m;
  fs[key] >> m;
  if (m.empty() || m.total() > static_cast<std::size_t>(rows * max_cols) || m.total() < static_cast<std::size_t>(rows)) {
    return false;
  }
  m.convertTo(m, CV_64F);
  m = m.reshape(1, 1);
  for (int i = 0; i < static_cast<int>(m.total()); ++i) out[i] = m.at<double>(0, i);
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
  }
}

Status save_stereo_calibration(const char* path, const StereoCalibration& c) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return Status::IoError;
    fs << "K1" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.k1));
    fs << "D1" << cv::Mat(1, 5, CV_64F, const_cast<double*>(c.d1));
    fs << "K2" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.k2));
    fs << "D2" << cv::Mat(1, 5, CV_64F, const_cast<double*>(c.d2));
    fs << "R" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.r));
    fs << "T" << cv::Mat(3, 1, CV_64F, const_cast<double*>(c.t));
    fs << "image_width" << c.image_width << "image_height" << c.image_height;
    fs << "rms_px" << c.rms_px;
    return Status::Ok;
  } catch (const cv::Exception&) {
    return Status::IoError;
  }
}

}  // namespace slipnav
