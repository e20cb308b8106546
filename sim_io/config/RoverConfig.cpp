#include "sim_io/config/RoverConfig.hpp"
#include "sim_io/config/YamlShape.hpp"

#include <cstdio>

#include "platform/base/TextChecksum.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>

namespace slipnav::config {

std::string RoverConfig::model_path(const std::string& name) const {
  if (name.empty()) return "";
  if (name[0] == '/' || models.dir.empty()) return name;
  return models.dir + "/" + name;
}

std::string ConfigError::message() const {
  std::string m = file.empty() ? std::string("config") : file;
  m += ": ";
  if (!key.empty()) m += "key '" + key + "': ";
  m += reason;
  return m;
}

namespace {

const char* type_name(const cv::FileNode& n) {
  if (n.isInt()) return "an integer";
  if (n.isReal()) return "a number";
  if (n.isString()) return "a string";
  if (n.isMap()) return "a map";
  if (n.isSeq()) return "a list";
  return "nothing";
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

// OpenCV's YAML reader keeps a trailing comment in an unquoted string ("can0   # the bus"); YAML
// says a '#' after whitespace starts a comment, so cut it there and trim.
std::string strip_comment(std::string s) {
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i] == '#' && (s[i - 1] == ' ' || s[i - 1] == '\t')) {
      s.resize(i);
      break;
    }
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.pop_back();
  return s;
}

// Reads keys from the parsed tree; remembers each key it was asked about so that anything else in
// the file is reported as unknown. The first problem wins and stops further reads.
class Reader {
 public:
  Reader(const cv::FileNode& root, ConfigError& error) : root_(root), error_(error) {}

  bool failed() const { return failed_; }

  void read_int(const std::string& key, int& value, int lo, int hi) {
    cv::FileNode n = find(key);
    if (n.empty() || failed_) return;
    if (!n.isInt()) return fail(key, std::string("expects an integer, got ") + type_name(n));
    const int v = static_cast<int>(n);
    if (v < lo || v > hi) {
      return fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    }
    value = v;
  }

  void read_double(const std::string& key, double& value, double lo, double hi, bool lo_open = false) {
    cv::FileNode n = find(key);
    if (n.empty() || failed_) return;
    if (!n.isInt() && !n.isReal()) return fail(key, std::string("expects a number, got ") + type_name(n));
    const double v = static_cast<double>(n);
    if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v <= lo)) {
      std::ostringstream os;
      os << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "], got " << v;
      return fail(key, os.str());
    }
    value = v;
  }

  void read_bytes(const std::string& key, std::uint64_t& value, double lo, double hi) {
    double v = static_cast<double>(value);
    read_double(key, v, lo, hi);
    if (failed_ || find(key).empty()) return;
    if (v != std::floor(v)) return fail(key, "expects a whole number of bytes");
    value = static_cast<std::uint64_t>(v);
  }

  void read_bool(const std::string& key, bool& value) {
    cv::FileNode n = find(key);
    if (n.empty() || failed_) return;
    if (n.isInt()) {
      const int v = static_cast<int>(n);
      if (v != 0 && v != 1) return fail(key, "expects true/false (or 1/0), got " + std::to_string(v));
      value = v == 1;
      return;
    }
    if (n.isString()) {
      const std::string s = strip_comment(static_cast<std::string>(n));
      if (s == "true" || s == "yes" || s == "on") {
        value = true;
        return;
      }
      if (s == "false" || s == "no" || s == "off") {
        value = false;
        return;
      }
      return fail(key, "expects true/false, got " + quote(s));
    }
    fail(key, std::string("expects true/false, got ") + type_name(n));
  }

  void read_string(const std::string& key, std::string& value) {
    cv::FileNode n = find(key);
    if (n.empty() || failed_) return;
    if (!n.isString()) return fail(key, std::string("expects a string, got ") + type_name(n));
    value = strip_comment(static_cast<std::string>(n));
  }

  void read_choice(const std::string& key, std::string& value, std::initializer_list<const char*> choices) {
    std::string v = value;
    read_string(key, v);
    if (failed_) return;
    std::string list;
    for (const char* c : choices) {
      if (v == c) {
        value = v;
        return;
      }
      list += list.empty() ? c : std::string(", ") + c;
    }
    fail(key, "must be one of " + list + ", got " + quote(v));
  }

  // After every read: anything in the file not asked about is unknown; duplicated keys refused.
  void check_unknown() {
    if (failed_) return;
    check_level(root_, "");
  }

  void fail(const std::string& key, const std::string& reason) {
    if (failed_) return;
    failed_ = true;
    error_.key = key;
    error_.reason = reason;
  }

 private:
  cv::FileNode find(const std::string& key) {
    known_.insert(key);
    const std::size_t dot = key.find('.');
    if (dot == std::string::npos) return root_[key];
    const std::string section = key.substr(0, dot);
    known_.insert(section);
    cv::FileNode s = root_[section];
    if (s.empty()) return cv::FileNode();
    if (!s.isMap()) {
      fail(section, std::string("expects a map of keys, got ") + type_name(s));
      return cv::FileNode();
    }
    return s[key.substr(dot + 1)];
  }

  void check_level(const cv::FileNode& node, const std::string& prefix) {
    std::set<std::string> seen;
    for (const std::string& k : node.keys()) {
      const std::string full = prefix.empty() ? k : prefix + "." + k;
      if (!seen.insert(k).second) return fail(full, "given more than once");
      if (known_.count(full) == 0) return fail(full, "unknown key (a typo? see docs/deploy.md for the keys)");
      const cv::FileNode child = node[k];
      if (prefix.empty() && child.isMap()) {
        check_level(child, full);
        if (failed_) return;
      }
    }
  }

  cv::FileNode root_;
  ConfigError& error_;
  std::set<std::string> known_;
  bool failed_ = false;
};

bool is_dir(const std::string& p) {
  struct stat st{};
  return stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool is_readable_file(const std::string& p) {
  struct stat st{};
  return stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(p.c_str(), R_OK) == 0;
}

void read_all(Reader& r, RoverConfig& c) {
  r.read_int("config_version", c.config_version, 1, 1);
  r.read_int("tick_hz", c.tick_hz, 1, 1000);
  r.read_double("duration_s", c.duration_s, 0.0, 1e9);
  r.read_bytes("arena_bytes", c.arena_bytes, 4096.0, 2147483648.0);
  r.read_double("health_max_silence_s", c.health_max_silence_s, 0.0, 3600.0, true);

  r.read_choice("rover.kind", c.rover.kind, {"rocker_bogie6", "differential_drive"});
  r.read_int("rover.wheel_count", c.rover.wheel_count, 1, 6);
  r.read_double("rover.wheel_radius_m", c.rover.wheel_radius_m, 0.0, 10.0, true);
  r.read_double("rover.track_width_m", c.rover.track_width_m, 0.0, 20.0, true);
  r.read_double("rover.wheelbase_m", c.rover.wheelbase_m, 0.0, 20.0, true);
  r.read_int("rover.ticks_per_rev", c.rover.ticks_per_rev, 1, 1 << 24);

  r.read_choice("can.backend", c.can.backend, {"socketcan", "log", "loopback"});
  r.read_string("can.interface", c.can.interface);
  r.read_string("can.log_path", c.can.log_path);

  r.read_choice("camera.source", c.camera.source, {"none", "image_dir", "aravis", "v4l2"});
  r.read_string("camera.image_dir", c.camera.image_dir);
  r.read_string("camera.device", c.camera.device);
  r.read_double("camera.rate_hz", c.camera.rate_hz, 0.0, 100.0, true);
  r.read_int("camera.channels", c.camera.channels, 1, 3);
  r.read_choice("camera.sync", c.camera.sync, {"first_can_frame", "none"});
  r.read_string("camera.left_id", c.camera.left_id);
  r.read_string("camera.right_id", c.camera.right_id);
  r.read_choice("camera.pixel_format", c.camera.pixel_format, {"Mono8", "BayerRG8", "RGB8"});
  r.read_double("camera.frame_rate_hz", c.camera.frame_rate_hz, 0.0, 100.0, true);
  r.read_double("camera.pair_tolerance_ms", c.camera.pair_tolerance_ms, 0.0, 1000.0, true);

  r.read_int("realtime.fifo_priority", c.realtime.fifo_priority, 0, 99);
  r.read_bool("realtime.lock_memory", c.realtime.lock_memory);
  r.read_int("realtime.cpu", c.realtime.cpu, -1, 1023);

  r.read_bool("record.enabled", c.record.enabled);
  r.read_string("record.out_dir", c.record.out_dir);
  r.read_string("record.run_name", c.record.run_name);
  r.read_double("record.telemetry_period_s", c.record.telemetry_period_s, 0.0, 3600.0, true);

  r.read_string("models.dir", c.models.dir);
  r.read_string("models.terrain", c.models.terrain);
  r.read_string("models.slip", c.models.slip);
  r.read_string("models.stereo_calibration", c.models.stereo_calibration);
  r.read_bool("models.learn_online", c.models.learn_online);
  r.read_choice("pose.source", c.pose.source, {"vo", "wheel", "stream"});

  r.read_bool("navigation.enabled", c.navigation.enabled);
  r.read_double("navigation.goal_x_m", c.navigation.goal_x_m, -1e6, 1e6);
  r.read_double("navigation.goal_y_m", c.navigation.goal_y_m, -1e6, 1e6);
  r.read_double("navigation.max_speed_mps", c.navigation.max_speed_mps, 0.0, 5.0, true);
  r.read_double("navigation.slip_check_pct", c.navigation.slip_check_pct, 0.0, 100.0);
  r.check_unknown();
}

// The navigation keys' cross rules (the reader checked each value's range; a config filled in code,
// as by `slipnav run --out`, is checked here again).
bool validate_navigation(const NavigationKeys& n, ConfigError& error) {
  auto fail = [&](const char* key, const std::string& reason) {
    error.key = key;
    error.reason = reason;
    return false;
  };
  const bool x_given = n.goal_x_m == n.goal_x_m, y_given = n.goal_y_m == n.goal_y_m;  // not NaN
  if (x_given && (!std::isfinite(n.goal_x_m) || std::fabs(n.goal_x_m) > 1e6)) {
    return fail("navigation.goal_x_m", "must be a finite number of metres in [-1e6, 1e6]");
  }
  if (y_given && (!std::isfinite(n.goal_y_m) || std::fabs(n.goal_y_m) > 1e6)) {
    return fail("navigation.goal_y_m", "must be a finite number of metres in [-1e6, 1e6]");
  }
  if (x_given != y_given) {
    return fail(x_given ? "navigation.goal_y_m" : "navigation.goal_x_m", "the goal needs both goal_x_m and goal_y_m");
  }
  if (n.enabled && !x_given) return fail("navigation.goal_x_m", "required when navigation.enabled (the goal, world frame)");
  if (!(n.max_speed_mps > 0.0 && n.max_speed_mps <= 5.0)) return fail("navigation.max_speed_mps", "must be in (0, 5]");
  if (!(n.slip_check_pct >= 0.0 && n.slip_check_pct <= 100.0)) {
    return fail("navigation.slip_check_pct", "must be in [0, 100] (0: no slip check)");
  }
  return true;
}

}  // namespace

bool validate_rover_config(const RoverConfig& c, ConfigError& error) {
  auto fail = [&](const char* key, const std::string& reason) {
    error.key = key;
    error.reason = reason;
    return false;
  };
  if (c.config_version != 1) return fail("config_version", "must be 1");
  if (c.tick_hz < 1 || c.tick_hz > 1000) return fail("tick_hz", "must be in [1, 1000]");
  if (1000000000 % c.tick_hz != 0) {
    return fail("tick_hz", "must divide one second into whole nanoseconds (e.g. 10, 50, 100, 200, 500)");
  }
  if (c.health_max_silence_s * c.tick_hz < 2.0) {
    return fail("health_max_silence_s", "must cover at least two master ticks");
  }
  if (c.rover.kind == "rocker_bogie6" && c.rover.wheel_count != 6) {
    return fail("rover.wheel_count", "must be 6 for a rocker_bogie6 rover");
  }
  if (c.rover.kind == "differential_drive" && c.rover.wheel_count != 2 && c.rover.wheel_count != 4) {
    return fail("rover.wheel_count", "must be 2 or 4 for a differential_drive rover");
  }
  if (c.camera.channels != 1 && c.camera.channels != 3) return fail("camera.channels", "must be 1 or 3");
  if (c.can.backend == "socketcan") {
    if (c.can.interface.empty()) return fail("can.interface", "must name a SocketCAN interface (e.g. can0)");
    if (c.can.interface.size() >= 16) return fail("can.interface", "longer than 15 characters (IFNAMSIZ)");
  }
  if (c.can.backend == "log") {
    if (c.can.log_path.empty()) return fail("can.log_path", "required when can.backend is log");
    if (!is_readable_file(c.can.log_path)) return fail("can.log_path", "cannot read " + quote(c.can.log_path));
  }
  if (c.camera.source == "image_dir") {
    if (c.camera.image_dir.empty()) return fail("camera.image_dir", "required when camera.source is image_dir");
    if (!is_dir(c.camera.image_dir)) return fail("camera.image_dir", "no such directory " + quote(c.camera.image_dir));
  }
  if (c.camera.source == "aravis") {
    if (c.camera.left_id.empty()) return fail("camera.left_id", "required when camera.source is aravis");
    if (c.camera.right_id.empty()) return fail("camera.right_id", "required when camera.source is aravis");
    if (c.camera.left_id == c.camera.right_id) return fail("camera.right_id", "names the same camera as camera.left_id");
    if (c.camera.pixel_format == "Mono8" && c.camera.channels != 1) {
      return fail("camera.pixel_format", "Mono8 gives grey images: set camera.channels 1, or a colour format");
    }
    if (c.camera.pair_tolerance_ms * 2e-3 * c.camera.frame_rate_hz >= 1.0) {
      return fail("camera.pair_tolerance_ms", "must be under half a frame period (1 / (2 camera.frame_rate_hz))");
    }
  }
  if (c.camera.source == "v4l2" && c.camera.device.empty()) {
    return fail("camera.device", "required when camera.source is v4l2");
  }
  if (c.pose.source == "stream" && c.camera.source != "image_dir") {
    return fail("pose.source", "stream needs camera.source image_dir (its pose.txt); use vo or wheel");
  }
  if (!validate_navigation(c.navigation, error)) return false;
  if (c.record.enabled && c.record.out_dir.empty()) return fail("record.out_dir", "required when record.enabled");
  if (c.record.run_name.find('/') != std::string::npos) return fail("record.run_name", "must not contain '/'");
  const struct {
    const char* key;
    const std::string& name;
  } models[] = {{"models.terrain", c.models.terrain},
                {"models.slip", c.models.slip},
                {"models.stereo_calibration", c.models.stereo_calibration}};
  for (const auto& m : models) {
    if (m.name.empty()) continue;
    const std::string p = c.model_path(m.name);
    if (!is_readable_file(p)) return fail(m.key, "model file " + quote(p) + " not found or not readable");
  }
  return true;
}

namespace {
// Removes YAML comments (a '#' at the start of a line or after a blank, outside quotes): OpenCV's
// reader keeps parsing inside a comment after a value, so "can0  # bus: primary" would read as a map.
std::string strip_comments(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  char quote = 0;
  bool in_comment = false;
  char prev = '\n';
  for (const char c : text) {
    if (c == '\n') {
      in_comment = false;
      quote = 0;
      out += c;
      prev = c;
      continue;
    }
    if (in_comment) continue;
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#' && (prev == ' ' || prev == '\t' || prev == '\n')) {
      in_comment = true;
      continue;
    }
    out += c;
    prev = c;
  }
  return out;
}
}  // namespace

bool parse_rover_config(const std::string& yaml, const std::string& name, RoverConfig& out, ConfigError& error) {
  error = ConfigError{};
  error.file = name;
  out = RoverConfig{};
  out.source_path = name;
  std::string text = strip_comments(yaml);
  std::string why;
  if (!yaml_has_config_shape(text, why)) {
    error.reason = why;
    return false;
  }
  if (text.rfind("%YAML", 0) != 0) text = "%YAML:1.0\n" + text;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) {
      error.reason = "not a YAML file";
      return false;
    }
    const cv::FileNode root = fs.root();
    if (!root.empty() && !root.isMap()) {
      error.reason = "the top level must be a map of keys";
      return false;
    }
    Reader reader(root, error);
    read_all(reader, out);
    if (reader.failed()) return false;
  } catch (const cv::Exception& e) {
    error.reason = std::string("YAML parse error: ") + e.err;
    return false;
  } catch (const std::exception& e) {
    // OpenCV's parser lets std::length_error escape on some malformed files (found by fuzz_rover_config,
    // as by fuzz_calibration for the calibration readers).
    error.reason = std::string("YAML parse error: ") + e.what();
    return false;
  }
  return validate_rover_config(out, error);
}

namespace {
// The file's text; false with error set (its file named) when it cannot be read.
bool read_config_file(const std::string& path, std::string& text, ConfigError& error) {
  error = ConfigError{};
  error.file = path;
  std::ifstream in(path, std::ios::binary);
  std::ostringstream all;
  if (in) all << in.rdbuf();
  text = all.str();
  if (!in || in.bad()) {
    error.reason = "cannot open the file";
    return false;
  }
  return true;
}

// The file's checksum line (platform/base/TextChecksum.hpp) must match; text keeps the content.
bool checked_content(std::string& text, ConfigError& error) {
  const TextCrc crc = text_crc(text.data(), text.size());
  char why[160];
  if (!crc.present) {
    error.reason = "the last line is not '# crc32: <8 hex digits>' (after editing: slipnav run --config FILE --stamp)";
    return false;
  }
  if (!crc.matches()) {
    const int n = std::snprintf(why, sizeof why,
                                "checksum %08x in the file, %08x of its content (after editing: slipnav run --config FILE --stamp)",
                                static_cast<unsigned>(crc.stored), static_cast<unsigned>(crc.content));
    error.reason = n > 0 ? why : "checksum mismatch";
    return false;
  }
  text.resize(crc.content_size);
  return true;
}

bool parse_content(const std::string& text, const std::string& path, RoverConfig& out, ConfigError& error) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    // An empty content means "all defaults"; still validated.
    out = RoverConfig{};
    out.source_path = path;
    return validate_rover_config(out, error);
  }
  return parse_rover_config(text, path, out, error);
}
}  // namespace

bool load_rover_config(const std::string& path, RoverConfig& out, ConfigError& error) {
  std::string text;
  if (!read_config_file(path, text, error)) return false;
  if (!checked_content(text, error)) return false;
  return parse_content(text, path, out, error);
}

bool stamp_rover_config(const std::string& path, ConfigError& error) {
  std::string text;
  if (!read_config_file(path, text, error)) return false;
  const std::size_t size = text.size();
  text.resize(size + 1 + kTextCrcLineChars + 1);
  text.resize(stamp_text(&text[0], size, text.size()));
  if (text.empty()) {
    error.reason = "cannot stamp the file";
    return false;
  }
  std::ofstream outf(path, std::ios::binary | std::ios::trunc);
  outf << text;
  outf.close();
  if (!outf) {
    error.reason = "cannot write the file";
    return false;
  }
  return true;
}

}  // namespace slipnav::config
