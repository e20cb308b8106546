#include "sim_io/stream/StreamIo.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cinttypes>
#include <cstring>
#include <fstream>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "components/stereo/CalibrationYaml.hpp"
#include "sim_io/stream/Candump.hpp"
#include "sim_io/stream/MiniYaml.hpp"

namespace slipnav::stream {

std::string StreamFault::str() const {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  return s + ": " + message;
}

const char* rover_kind_name(RoverModel::Kind k) {
  return k == RoverModel::Kind::DifferentialDrive ? "differential_drive" : "rocker_bogie6";
}

bool parse_rover_kind(const std::string& s, RoverModel::Kind& out) {
  if (s == "differential_drive") {
    out = RoverModel::Kind::DifferentialDrive;
    return true;
  }
  if (s == "rocker_bogie6") {
    out = RoverModel::Kind::RockerBogie6;
    return true;
  }
  return false;
}

namespace {

bool file_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool make_dir(const std::string& path) {
  if (::mkdir(path.c_str(), 0755) == 0 || errno == EEXIST) return true;
  return false;
}

bool make_dirs_p(const std::string& path) {
  for (std::size_t i = 1; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!make_dir(path.substr(0, i))) return false;
    }
  }
  return true;
}

bool read_text(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

std::string base_name(const std::string& path) {
  const std::size_t s = path.find_last_of('/');
  return s == std::string::npos ? path : path.substr(s + 1);
}

void fault(std::vector<StreamFault>& faults, const std::string& path, int line, const std::string& msg,
           bool fatal = false) {
  faults.push_back(StreamFault{base_name(path), line, msg, fatal});
}

// Exact decimal seconds "123.456789012" → ns. False on anything else.
bool parse_seconds_ns(const std::string& s, std::int64_t& ns) {
  std::size_t i = 0;
  bool neg = false;
  if (i < s.size() && s[i] == '-') {
    neg = true;
    ++i;
  }
  std::int64_t sec = 0;
  int digits = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
    if (++digits > 12) return false;
    sec = sec * 10 + (s[i] - '0');
    ++i;
  }
  std::int64_t frac = 0;
  int fd = 0;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
      if (fd < 9) {
        frac = frac * 10 + (s[i] - '0');
        ++fd;
      }
      ++i;
    }
  }
  if (digits == 0 && fd == 0) return false;
  if (i != s.size()) return false;
  // Beyond ~292 years the nanosecond count overflows int64 (found by fuzz_stream).
  if (sec > 9000000000) return false;
  for (int k = fd; k < 9; ++k) frac *= 10;
  ns = sec * 1000000000 + frac;
  if (neg) ns = -ns;
  return true;
}

bool parse_i64(const std::string& s, std::int64_t& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || end == nullptr || *end != '\0') return false;
  v = x;
  return true;
}

bool parse_f64(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(s.c_str(), &end);
  if (errno != 0 || end == nullptr || *end != '\0') return false;
  v = x;
  return true;
}

std::string fmt_double(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string fmt_stamp(std::int64_t ns) {
  char b[48];
  std::int64_t s = ns / 1000000000, f = ns % 1000000000;
  if (f < 0) {
    f += 1000000000;
    s -= 1;
  }
  std::snprintf(b, sizeof b, "%" PRId64 ".%09" PRId64, s, f);
  return b;
}

}  // namespace

// ---------------------------------------------------------------- stream.yaml

bool write_stream_yaml(const std::string& path, const StreamMeta& m) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "# slipnav recorded stream (docs/formats.md)\n");
  std::fprintf(f, "format_version: %d\n", m.format_version);
  std::fprintf(f, "source: %s\n", m.source.c_str());
  if (!m.scenario.empty()) std::fprintf(f, "scenario: %s\n", m.scenario.c_str());
  std::fprintf(f, "seed: %" PRIu64 "\n", m.seed);
  std::fprintf(f, "start_ns: %" PRId64 "\n", m.start_ns);
  std::fprintf(f, "duration_ns: %" PRId64 "\n", m.duration_ns);
  std::fprintf(f, "pose_source: %s\n", m.pose_source.c_str());
  std::fprintf(f, "rover:\n");
  std::fprintf(f, "  kind: %s\n", rover_kind_name(m.rover.kind));
  std::fprintf(f, "  wheel_count: %d\n", m.rover.wheel_count);
  std::fprintf(f, "  wheel_radius_m: %s\n", fmt_double(m.rover.wheel_radius_m).c_str());
  std::fprintf(f, "  track_width_m: %s\n", fmt_double(m.rover.track_width_m).c_str());
  std::fprintf(f, "  wheelbase_m: %s\n", fmt_double(m.rover.wheelbase_m).c_str());
  std::fprintf(f, "  ticks_per_rev: %u\n", m.rover.ticks_per_rev);
  std::fprintf(f, "sensors:\n");
  std::fprintf(f, "  can:\n    interface: %s\n    file: can.log\n", m.can_interface.c_str());
  std::fprintf(f, "  encoders:\n    rate_hz: %s\n", fmt_double(m.encoders.rate_hz).c_str());
  std::fprintf(f, "  imu:\n    rate_hz: %s\n", fmt_double(m.imu.rate_hz).c_str());
  std::fprintf(f, "  stereo:\n    rate_hz: %s\n    width: %d\n    height: %d\n    channels: %d\n",
               fmt_double(m.camera.rate_hz).c_str(), m.camera.width, m.camera.height, m.camera.channels);
  std::fprintf(f, "    index: images.csv\n    calibration: calibration.yaml\n");
  if (m.has_goal) {
    std::fprintf(f, "goal:\n  x_m: %s\n  y_m: %s\n", fmt_double(m.goal_x_m).c_str(), fmt_double(m.goal_y_m).c_str());
  }
  std::fprintf(f, "truth:\n  present: %s\n", m.has_truth ? "true" : "false");
  if (!m.class_names.empty()) {
    std::fprintf(f, "  classes: [");
    for (std::size_t i = 0; i < m.class_names.size(); ++i) {
      std::fprintf(f, "%s%s", i ? ", " : "", m.class_names[i].c_str());
    }
    std::fprintf(f, "]\n");
  }
  const bool good = std::ferror(f) == 0;
  return std::fclose(f) == 0 && good;
}

bool read_stream_yaml(const std::string& path, StreamMeta& m, std::vector<StreamFault>& faults) {
  std::string text;
  if (!read_text(path, text)) {
    fault(faults, path, 0, "missing or unreadable (required)", true);
    return false;
  }
  MiniYaml y;
  std::vector<std::pair<int, std::string>> errors;
  y.parse(text, errors);
  for (const auto& e : errors) fault(faults, path, e.first, e.second);
  bool good = true;
  auto get_i64 = [&](const char* key, std::int64_t& v, bool required) {
    const YamlValue* val = y.find(key);
    if (val == nullptr) {
      if (required) {
        fault(faults, path, 0, std::string("missing key '") + key + "'", true);
        good = false;
      }
      return;
    }
    if (!parse_i64(val->text, v)) {
      fault(faults, path, val->line, std::string("'") + key + "' is not an integer: '" + val->text + "'", required);
      if (required) good = false;
    }
  };
  auto get_f64 = [&](const char* key, double& v) {
    const YamlValue* val = y.find(key);
    if (val == nullptr) return;
    if (!parse_f64(val->text, v)) {
      fault(faults, path, val->line, std::string("'") + key + "' is not a number: '" + val->text + "'");
    }
  };
  auto get_str = [&](const char* key, std::string& v) {
    const YamlValue* val = y.find(key);
    if (val != nullptr) v = val->text;
  };
  std::int64_t version = 0;
  get_i64("format_version", version, true);
  if (good && version != kStreamFormatVersion) {
    fault(faults, path, y.find("format_version")->line,
          "format version " + std::to_string(version) + " is not supported (this reader reads version " +
              std::to_string(kStreamFormatVersion) + ")",
          true);
    return false;
  }
  if (!good) return false;
  m.format_version = static_cast<int>(version);
  get_str("source", m.source);
  get_str("scenario", m.scenario);
  std::int64_t v = 0;
  if (y.has("seed")) {
    get_i64("seed", v, false);
    m.seed = static_cast<std::uint64_t>(v);
  }
  get_i64("start_ns", m.start_ns, false);
  get_i64("duration_ns", m.duration_ns, false);
  get_str("pose_source", m.pose_source);
  if (const YamlValue* k = y.find("rover.kind")) {
    if (!parse_rover_kind(k->text, m.rover.kind)) fault(faults, path, k->line, "unknown rover kind '" + k->text + "'");
  }
  v = m.rover.wheel_count;
  get_i64("rover.wheel_count", v, false);
  if (v < 1 || v > kMaxWheels) {
    fault(faults, path, y.find("rover.wheel_count")->line, "wheel_count out of range 1.." + std::to_string(kMaxWheels));
  } else {
    m.rover.wheel_count = static_cast<std::int32_t>(v);
  }
  get_f64("rover.wheel_radius_m", m.rover.wheel_radius_m);
  get_f64("rover.track_width_m", m.rover.track_width_m);
  get_f64("rover.wheelbase_m", m.rover.wheelbase_m);
  v = m.rover.ticks_per_rev;
  get_i64("rover.ticks_per_rev", v, false);
  m.rover.ticks_per_rev = static_cast<std::uint32_t>(v);
  get_str("sensors.can.interface", m.can_interface);
  get_f64("sensors.encoders.rate_hz", m.encoders.rate_hz);
  get_f64("sensors.imu.rate_hz", m.imu.rate_hz);
  get_f64("sensors.stereo.rate_hz", m.camera.rate_hz);
  v = m.camera.width;
  get_i64("sensors.stereo.width", v, false);
  m.camera.width = static_cast<std::int32_t>(v);
  v = m.camera.height;
  get_i64("sensors.stereo.height", v, false);
  m.camera.height = static_cast<std::int32_t>(v);
  v = m.camera.channels;
  get_i64("sensors.stereo.channels", v, false);
  m.camera.channels = static_cast<std::int32_t>(v);
  if (m.camera.width <= 0 || m.camera.height <= 0 || (m.camera.channels != 1 && m.camera.channels != 3)) {
    fault(faults, path, 0, "bad stereo image size/channels", true);
    return false;
  }
  if (y.has("goal.x_m") && y.has("goal.y_m")) {
    m.has_goal = true;
    get_f64("goal.x_m", m.goal_x_m);
    get_f64("goal.y_m", m.goal_y_m);
  }
  std::string truth;
  get_str("truth.present", truth);
  m.has_truth = truth == "true";
  if (const YamlValue* c = y.find("truth.classes")) {
    if (!parse_yaml_list(c->text, m.class_names)) fault(faults, path, c->line, "truth.classes is not a [list]");
  }
  return true;
}

// ---------------------------------------------------------------- calibration.yaml

bool write_calibration(const std::string& path, const StereoCalibration& c) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return false;
    fs << "format_version" << kCalibrationFormatVersion;
    fs << "image_width" << c.width << "image_height" << c.height;
    fs << "K1" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.K1)) << "D1"
       << cv::Mat(1, 5, CV_64F, const_cast<double*>(c.D1));
    fs << "K2" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.K2)) << "D2"
       << cv::Mat(1, 5, CV_64F, const_cast<double*>(c.D2));
    fs << "R" << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.R)) << "T"
       << cv::Mat(3, 1, CV_64F, const_cast<double*>(c.T));
    auto pose_mat = [](const Pose3& p) {
      cv::Mat m = cv::Mat::eye(4, 4, CV_64F);
      const Eigen::Matrix3d r = p.q.toRotationMatrix();
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) m.at<double>(i, j) = r(i, j);
        m.at<double>(i, 3) = p.t[i];
      }
      return m;
    };
    fs.writeComment("camera-to-rover extrinsics: p_rover = T_rover_cam * p_cam (4x4)");
    fs << "T_rover_left" << pose_mat(c.rover_from_left) << "T_rover_right" << pose_mat(c.rover_from_right);
    fs.release();
    auto doc = std::make_unique<CalYamlDoc>();
    return ok(stamp_calibration_crc(path.c_str(), doc.get()));
  } catch (const cv::Exception&) {
    return false;
  }
}

// Read with the strict CalibrationYaml reader, never cv::FileStorage: OpenCV's parser spins forever
// on some malformed files (fuzz_calibration), and the flight program reads this file at start-up.
bool read_calibration(const std::string& path, StereoCalibration& c, std::vector<StreamFault>& faults) {
  if (!file_exists(path)) {
    fault(faults, path, 0, "missing (stereo images cannot be used without it)");
    return false;
  }
  auto doc = std::make_unique<CalYamlDoc>();
  const Status read = read_calibration_yaml(path.c_str(), doc.get());
  if (!ok(read)) {
    fault(faults, path, 0, std::string("refused (") + to_string(read) + "): " + doc->why);
    return false;
  }
  bool good = true;
  auto mat = [&](const char* key, double* dst, int rows, int cols) {
    if (doc->matrix(key, rows, cols, dst)) return true;
    fault(faults, path, 0, std::string("missing or mis-sized matrix '") + key + "' (expected " +
                               std::to_string(rows) + "x" + std::to_string(cols) + ")");
    good = false;
    return false;
  };
  auto pose = [&](const char* key, Pose3& p) {
    double m[16];
    if (!mat(key, m, 4, 4)) return;
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r(i, j) = m[i * 4 + j];
      p.t[i] = m[i * 4 + 3];
    }
    p.q = Eigen::Quaterniond(r).normalized();
  };
  long long w = 0, h = 0;
  if (!doc->integer("image_width", 1, 1 << 16, &w) || !doc->integer("image_height", 1, 1 << 16, &h)) {
    fault(faults, path, 0, "missing or bad image_width/image_height");
    good = false;
  }
  c.width = static_cast<std::int32_t>(w);
  c.height = static_cast<std::int32_t>(h);
  // Every matrix is looked at (not && short-circuited) so that each bad one is reported.
  const bool matrices[] = {mat("K1", c.K1, 3, 3), mat("D1", c.D1, 1, 5), mat("K2", c.K2, 3, 3),
                           mat("D2", c.D2, 1, 5), mat("R", c.R, 3, 3),   mat("T", c.T, 3, 1)};
  for (const bool m : matrices) good = good && m;
  pose("T_rover_left", c.rover_from_left);
  pose("T_rover_right", c.rover_from_right);
  return good;
}

// ---------------------------------------------------------------- can.log

void read_can_log(const std::string& path, std::vector<CanFrame>& frames, std::vector<StreamFault>& faults) {
  std::ifstream in(path);
  if (!in) {
    fault(faults, path, 0, "missing or unreadable (no CAN data will be replayed)");
    return;
  }
  std::string line;
  int lineno = 0;
  std::int64_t last = INT64_MIN;
  int reported = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    CanFrame f;
    const char* why = "malformed";
    const Status s = parse_candump_line(line.c_str(), f, &why);
    if (s == Status::Empty) continue;
    if (!ok(s)) {
      if (reported++ < 100) {
        fault(faults, path, lineno,
              std::string("not a candump -L line (") + why + "): '" + line.substr(0, 60) + "' (skipped)");
      }
      continue;
    }
    if (f.stamp_ns < last) {
      if (reported++ < 100) {
        fault(faults, path, lineno,
              "time stamp " + fmt_stamp(f.stamp_ns) + " is before the previous line's " + fmt_stamp(last) +
                  " (frame skipped)");
      }
      continue;
    }
    last = f.stamp_ns;
    frames.push_back(f);
  }
}

// ---------------------------------------------------------------- images.csv

void read_images_csv(const std::string& dir, std::vector<ImageEntry>& images, std::vector<StreamFault>& faults,
                     bool check_files) {
  const std::string path = stream_file(dir, "images.csv");
  std::ifstream in(path);
  if (!in) {
    fault(faults, path, 0, "missing or unreadable (no images will be replayed)");
    return;
  }
  std::string line;
  int lineno = 0;
  std::int64_t last = INT64_MIN;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (lineno == 1 && line.rfind("stamp_ns", 0) == 0) continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cols.push_back(c);
    std::int64_t stamp = 0;
    if (cols.size() != 3 || !parse_i64(cols[0], stamp) || cols[1].empty() || cols[2].empty()) {
      fault(faults, path, lineno, "expected 'stamp_ns,left,right', got '" + line.substr(0, 80) + "' (skipped)");
      continue;
    }
    if (stamp <= last) {
      fault(faults, path, lineno,
            "time stamp " + std::to_string(stamp) + " is not after the previous " + std::to_string(last) +
                " (pair skipped)");
      continue;
    }
    if (check_files) {
      bool missing = false;
      for (int k = 1; k <= 2; ++k) {
        if (!file_exists(dir + "/" + cols[k])) {
          fault(faults, path, lineno, "image file '" + cols[k] + "' does not exist (pair skipped)");
          missing = true;
        }
      }
      if (missing) continue;
    }
    last = stamp;
    images.push_back(ImageEntry{stamp, cols[1], cols[2], lineno});
  }
}

// ---------------------------------------------------------------- pose.txt

std::string format_tum_line(const Pose3& p) {
  char b[256];
  const Eigen::Quaterniond q = p.q.normalized();
  std::snprintf(b, sizeof b, "%s %.6f %.6f %.6f %.9f %.9f %.9f %.9f", fmt_stamp(p.stamp_ns).c_str(), p.t.x(),
                p.t.y(), p.t.z(), q.x(), q.y(), q.z(), q.w());
  return b;
}

void read_pose_tum(const std::string& path, std::vector<Pose3>& poses, std::vector<StreamFault>& faults) {
  std::ifstream in(path);
  if (!in) {
    fault(faults, path, 0, "missing or unreadable (no pose source)");
    return;
  }
  std::string line;
  int lineno = 0;
  std::int64_t last = INT64_MIN;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string tok[8];
    std::string extra;
    int n = 0;
    while (n < 8 && (ss >> tok[n])) ++n;
    Pose3 p;
    double v[7];
    bool good = n == 8 && !(ss >> extra) && parse_seconds_ns(tok[0], p.stamp_ns);
    for (int k = 0; good && k < 7; ++k) good = parse_f64(tok[k + 1], v[k]);
    if (!good) {
      fault(faults, path, lineno, "expected 't tx ty tz qx qy qz qw', got '" + line.substr(0, 80) + "' (skipped)");
      continue;
    }
    const double qn = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
    if (!(qn > 0.9 && qn < 1.1)) {
      fault(faults, path, lineno, "quaternion is not unit length (skipped)");
      continue;
    }
    if (p.stamp_ns <= last) {
      fault(faults, path, lineno, "time stamp " + tok[0] + " is not after the previous line's (skipped)");
      continue;
    }
    last = p.stamp_ns;
    p.t = Eigen::Vector3d(v[0], v[1], v[2]);
    p.q = Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized();
    poses.push_back(p);
  }
}

bool read_stream(const std::string& dir, StreamData& d, const ReadOptions& options) {
  d = StreamData{};
  d.dir = dir;
  d.usable = read_stream_yaml(stream_file(dir, "stream.yaml"), d.meta, d.faults);
  if (!d.usable) return false;
  d.has_calibration = read_calibration(stream_file(dir, "calibration.yaml"), d.calibration, d.faults);
  if (d.has_calibration &&
      (d.calibration.width != d.meta.camera.width || d.calibration.height != d.meta.camera.height)) {
    fault(d.faults, stream_file(dir, "calibration.yaml"), 0, "image size differs from stream.yaml's stereo size");
  }
  read_can_log(stream_file(dir, "can.log"), d.can, d.faults);
  read_images_csv(dir, d.images, d.faults, options.check_image_files);
  read_pose_tum(stream_file(dir, "pose.txt"), d.poses, d.faults);
  if (options.decode_images) {
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(d.meta.camera.width) * d.meta.camera.height *
                                  d.meta.camera.channels);
    ImageU8 img{buf.data(), d.meta.camera.width, d.meta.camera.height, d.meta.camera.width * d.meta.camera.channels,
                d.meta.camera.channels};
    std::vector<ImageEntry> kept;
    for (const ImageEntry& e : d.images) {
      std::string err;
      bool good = true;
      for (const std::string* f : {&e.left, &e.right}) {
        if (!ok(decode_png_into(dir + "/" + *f, img, &err))) {
          fault(d.faults, stream_file(dir, "images.csv"), e.line, *f + ": " + err + " (pair skipped)");
          good = false;
        }
      }
      if (good) kept.push_back(e);
    }
    d.images.swap(kept);
  }
  return true;
}

// ---------------------------------------------------------------- recorder

bool StreamRecorder::open(const std::string& dir, const StreamMeta& meta, const StereoCalibration& calib,
                          std::string* error) {
  if (open_) {
    if (error) *error = "recorder already open";
    return false;
  }
  dir_ = dir;
  meta_ = meta;
  if (!make_dirs_p(dir + "/images/left") || !make_dirs_p(dir + "/images/right")) {
    if (error) *error = "cannot create " + dir + ": " + std::strerror(errno);
    return false;
  }
  if (!write_stream_yaml(stream_file(dir, "stream.yaml"), meta_) ||
      !write_calibration(stream_file(dir, "calibration.yaml"), calib)) {
    if (error) *error = "cannot write stream.yaml / calibration.yaml in " + dir;
    return false;
  }
  if (!external_can_log_) can_ = std::fopen(stream_file(dir, "can.log").c_str(), "w");
  images_ = std::fopen(stream_file(dir, "images.csv").c_str(), "w");
  const bool pose_ok = external_pose_file_ || pose_.open(stream_file(dir, "pose.txt"), meta_.pose_source);
  if ((can_ == nullptr && !external_can_log_) || images_ == nullptr || !pose_ok) {
    if (error) *error = "cannot create files in " + dir + ": " + std::strerror(errno);
    return false;
  }
  std::fprintf(images_, "stamp_ns,left,right\n");
  open_ = true;
  ok_ = true;
  image_count_ = 0;
  can_count_ = 0;
  last_stamp_ns_ = meta_.start_ns;
  return true;
}

bool StreamRecorder::record_can(const CanFrame& frame) {
  if (!open_ || can_ == nullptr) return false;
  char line[kCandumpLineMax + 16];
  const std::size_t n = format_candump_line(frame, meta_.can_interface.c_str(), line, sizeof line);
  if (n == 0) return false;
  std::fputs(line, can_);
  std::fputc('\n', can_);
  ++can_count_;
  if (frame.stamp_ns > last_stamp_ns_) last_stamp_ns_ = frame.stamp_ns;
  return true;
}

bool StreamRecorder::record_images(std::int64_t stamp_ns, const ConstImageU8& left, const ConstImageU8& right) {
  if (!open_ || !left.valid() || !right.valid()) return false;
  char name[64];
  std::snprintf(name, sizeof name, "%06zu.png", image_count_);
  const std::string l = std::string("images/left/") + name;
  const std::string r = std::string("images/right/") + name;
  const std::vector<int> params{cv::IMWRITE_PNG_COMPRESSION, png_compression_};
  try {
    const int type = left.channels == 1 ? CV_8UC1 : CV_8UC3;
    const cv::Mat lm(left.height, left.width, type, const_cast<std::uint8_t*>(left.data),
                     static_cast<std::size_t>(left.stride));
    const cv::Mat rm(right.height, right.width, right.channels == 1 ? CV_8UC1 : CV_8UC3,
                     const_cast<std::uint8_t*>(right.data), static_cast<std::size_t>(right.stride));
    if (!cv::imwrite(dir_ + "/" + l, lm, params) || !cv::imwrite(dir_ + "/" + r, rm, params)) {
      ok_ = false;
      return false;
    }
  } catch (const cv::Exception&) {
    ok_ = false;
    return false;
  }
  std::fprintf(images_, "%" PRId64 ",%s,%s\n", stamp_ns, l.c_str(), r.c_str());
  std::fflush(images_);  // a pair on disk is listed at once: a crash loses no recorded image
  ++image_count_;
  if (stamp_ns > last_stamp_ns_) last_stamp_ns_ = stamp_ns;
  return true;
}

bool StreamRecorder::record_pose(const Pose3& pose) {
  if (!open_ || !pose_.write(pose)) return false;
  if (pose.stamp_ns > last_stamp_ns_) last_stamp_ns_ = pose.stamp_ns;
  return true;
}

bool PoseWriter::open(const std::string& path, const std::string& pose_source) {
  if (file_ != nullptr) return false;
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) return false;
  written_ = 0;
  ok_ = std::fprintf(file_, "# TUM trajectory, rover pose in world (source: %s)\n# t tx ty tz qx qy qz qw\n",
                     pose_source.c_str()) > 0;
  return ok_;
}

bool PoseWriter::write(const Pose3& pose) {
  if (file_ == nullptr) return false;
  const bool good = std::fprintf(file_, "%s\n", format_tum_line(pose).c_str()) > 0 && std::fflush(file_) == 0;
  ok_ = ok_ && good;
  if (good) ++written_;
  return good;
}

bool PoseWriter::close() {
  if (file_ == nullptr) return ok_;
  const bool good = std::ferror(file_) == 0 && ok_;
  ok_ = std::fclose(file_) == 0 && good;
  file_ = nullptr;
  return ok_;
}

bool StreamRecorder::close() {
  if (!open_) return ok_;
  open_ = false;
  bool good = ok_;
  good = pose_.close() && good;
  for (std::FILE** f : {&can_, &images_}) {
    if (*f != nullptr) {
      good = std::ferror(*f) == 0 && good;
      good = std::fclose(*f) == 0 && good;
      *f = nullptr;
    }
  }
  if (meta_.duration_ns == 0) meta_.duration_ns = last_stamp_ns_ - meta_.start_ns;
  good = write_stream_yaml(stream_file(dir_, "stream.yaml"), meta_) && good;
  ok_ = good;
  return good;
}

}  // namespace slipnav::stream
