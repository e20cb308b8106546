// calibration.yaml reading (CalibrationYaml) and writing (OpenCV FileStorage, ground only).
#include "components/stereo/StereoCalibration.hpp"

#include "components/stereo/CalibrationYaml.hpp"

#include <exception>

#include <opencv2/core.hpp>

namespace slipnav {
namespace {

// A vector of 1..max_values coefficients, written as a row or a column (cv::stereoCalibrate gives
// 1 x 5, 1 x 8, ...); unused trailing coefficients stay 0.
bool read_vector(const CalYamlDoc& doc, const char* key, int max_values, double* out) {
  const CalYamlEntry* e = doc.find(key);
  if (e == nullptr || !e->is_matrix || (e->rows != 1 && e->cols != 1) || e->count < 1 || e->count > max_values) {
    return false;
  }
  // + 0.0 turns -0.0 into +0.0: OpenCV writes both as "0.", so without it a calibration saved and
  // loaded again would differ in a bit (fuzz_calibration's round-trip property found a "-0.0").
  for (int i = 0; i < e->count; ++i) out[i] = e->values[i] + 0.0;
  return true;
}

bool read_matrix(const CalYamlDoc& doc, const char* key, int rows, int cols, double* out) {
  if (!doc.matrix(key, rows, cols, out)) return false;
  for (int i = 0; i < rows * cols; ++i) out[i] += 0.0;
  return true;
}

}  // namespace

namespace {
// The parsed document of the one calibration being loaded or stamped: ~10 kB, not on the stack;
// used at init (load) or by a ground tool (save), one caller at a time.
CalYamlDoc g_calibration_doc;
}  // namespace

// Read with the strict CalibrationYaml reader, not cv::FileStorage: OpenCV's parser spins forever on
// some malformed files (fuzz_calibration), and this runs at the rover's start-up.
Status load_stereo_calibration(const char* path, StereoCalibration* out) {
  if (path == nullptr || out == nullptr) return Status::InvalidArgument;
  CalYamlDoc& doc = g_calibration_doc;
  const Status read = read_calibration_yaml(path, &doc);
  if (!ok(read)) return read;
  StereoCalibration c;
  const bool t_ok = read_matrix(doc, "T", 3, 1, c.t) || read_matrix(doc, "T", 1, 3, c.t);
  if (!read_matrix(doc, "K1", 3, 3, c.k1) || !read_matrix(doc, "K2", 3, 3, c.k2) || !read_vector(doc, "D1", 8, c.d1) ||
      !read_vector(doc, "D2", 8, c.d2) || !read_matrix(doc, "R", 3, 3, c.r) || !t_ok) {
    return Status::BadData;
  }
  long long w = 0, h = 0;
  if (!doc.integer("image_width", 1, 1 << 16, &w) || !doc.integer("image_height", 1, 1 << 16, &h)) return Status::BadData;
  c.image_width = static_cast<std::int32_t>(w);
  c.image_height = static_cast<std::int32_t>(h);
  if (doc.find("rms_px") != nullptr && !doc.number("rms_px", &c.rms_px)) return Status::BadData;
  if (!c.valid()) return Status::BadData;
  *out = c;
  return Status::Ok;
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
    fs << "format_version" << kCalibrationFormatVersion;
    fs << "K1" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.k1));
    fs << "D1" << cv::Mat(1, distortion_count(c.d1), CV_64F, const_cast<double*>(c.d1));
    fs << "K2" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.k2));
    fs << "D2" << cv::Mat(1, distortion_count(c.d2), CV_64F, const_cast<double*>(c.d2));
    fs << "R" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.r));
    fs << "T" << cv::Mat(3, 1, CV_64F, const_cast<double*>(c.t));
    fs << "image_width" << c.image_width << "image_height" << c.image_height;
    fs << "rms_px" << c.rms_px;
    fs.release();
  } catch (const cv::Exception&) {
    return Status::IoError;
  } catch (const std::exception&) {
    return Status::IoError;
  }
  return stamp_calibration_crc(path, &g_calibration_doc);
}

}  // namespace slipnav
