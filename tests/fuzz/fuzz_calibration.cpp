// libFuzzer target: the OpenCV FileStorage YAML stereo calibration, through both readers that take
// one (both over components/stereo CalibrationYaml): the flight loader (load_stereo_calibration,
// calibrate-stereo's output) and the stream reader's calibration.yaml (sim_io/stream
// read_calibration, with the extrinsics; what the flight program loads).
// Properties (a violation traps): no crash, UB, unbounded loop or escaping exception; a stream
// calibration refused carries a fault; an accepted flight calibration is valid(), saved and loaded
// again it gives back exactly the same numbers, and cv::FileStorage (the reference; in memory,
// where it does not hang) reads the same numbers from the same bytes. The raw input goes to the
// parser and the checksum check; the file readers get it with a correct checksum line put last
// (a mutated input almost never carries one, and the readers would stop there).
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "components/stereo/CalibrationYaml.hpp"
#include "components/stereo/StereoCalibration.hpp"
#include "platform/base/TextChecksum.hpp"
#include "sim_io/stream/StreamIo.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using slipnav::fuzz::check;

namespace {
bool same(const StereoCalibration& a, const StereoCalibration& b) {
  return std::memcmp(a.k1, b.k1, sizeof a.k1) == 0 && std::memcmp(a.d1, b.d1, sizeof a.d1) == 0 &&
         std::memcmp(a.k2, b.k2, sizeof a.k2) == 0 && std::memcmp(a.d2, b.d2, sizeof a.d2) == 0 &&
         std::memcmp(a.r, b.r, sizeof a.r) == 0 && std::memcmp(a.t, b.t, sizeof a.t) == 0 &&
         a.image_width == b.image_width && a.image_height == b.image_height;
}
// OpenCV's reading of a matrix, compared bit for bit with ours (a -0.0 is read as +0.0 by ours).
bool opencv_reads(const cv::FileStorage& fs, const char* key, const double* ours, int n) {
  cv::Mat m;
  fs[key] >> m;
  if (m.empty() || static_cast<int>(m.total()) < n) return false;
  m.convertTo(m, CV_64F);
  m = m.reshape(1, 1);
  for (int i = 0; i < n; ++i) {
    const double v = m.at<double>(0, i) + 0.0;
    if (std::memcmp(&v, &ours[i], sizeof v) != 0) return false;
  }
  return true;
}

void check_against_opencv(const std::uint8_t* data, std::size_t size, const StereoCalibration& cal) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    check(fs.isOpened());
    check(opencv_reads(fs, "K1", cal.k1, 9) && opencv_reads(fs, "K2", cal.k2, 9) && opencv_reads(fs, "R", cal.r, 9) &&
          opencv_reads(fs, "T", cal.t, 3));
    check(static_cast<int>(fs["image_width"]) == cal.image_width);
  } catch (const std::exception&) {
    check(false);  // a file ours accepts must be one OpenCV reads
  }
}
// The input with any final checksum line replaced by the one of its content (as the writers do).
std::string stamped(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  text.resize(text_crc(text.data(), text.size()).content_size);
  if (!text.empty() && text.back() != '\n') text += '\n';
  char line[kTextCrcLineChars + 1];
  const std::uint32_t crc = crc32_ieee(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  check(text_crc_line(crc, line, sizeof line) == kTextCrcLineChars);
  return text + line;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static CalYamlDoc doc;
  const Status shape = parse_calibration_yaml(reinterpret_cast<const char*>(data), size, &doc);
  check(shape == Status::Ok || (shape == Status::BadData && doc.why[0] != '\0'));
  const Status crc = check_calibration_crc(reinterpret_cast<const char*>(data), size, &doc);
  check(crc == Status::Ok || crc == Status::BadData || crc == Status::ChecksumMismatch);
  const std::string text = stamped(data, size);
  const std::string path = fuzz::scratch_dir() + "/calibration.yaml";
  check(fuzz::write_file(path, reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  StereoCalibration cal;
  if (load_stereo_calibration(path.c_str(), &cal) == Status::Ok) {
    check(cal.valid());
    check_against_opencv(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), cal);
    const std::string again = fuzz::scratch_dir() + "/calibration-again.yaml";
    check(save_stereo_calibration(again.c_str(), cal) == Status::Ok);
    StereoCalibration back;
    check(load_stereo_calibration(again.c_str(), &back) == Status::Ok);
    check(same(cal, back));
  }
  stream::StereoCalibration sc;
  std::vector<stream::StreamFault> faults;
  if (!stream::read_calibration(path, sc, faults)) check(!faults.empty());
  return 0;
}
