#pragma once
// RoverConfig: the onboard configuration, one YAML file read once at init (OpenCV FileStorage;
// never on the periodic path). Every key has a default (the values below); a file needs only the
// keys it changes. The loader refuses a bad file before anything starts, with one message naming
// the key and why: a parse error, an unknown key (a typo must not silently become a default), a
// key given twice, a value of the wrong type or out of range, a missing model file.
//
// The documented default file is toolchain/rover.yaml (installed as /etc/slipnav/rover.yaml);
// docs/deploy.md lists every key. Before OpenCV's YAML reader sees the text, its shape is checked
// (YamlShape.hpp: "key: value" lines and nested maps, nothing else; OpenCV's parser can hang on
// malformed text); a refusal names the file's line. OpenCV's reader wants a "%YAML:1.0" first
// line; a file without one is read as if it had it (OpenCV's own parse-error line numbers then
// count that added line).
//
// Adding a key: a field here with its default, one read_*() line in RoverConfig.cpp (which also
// makes it a known key), a line in toolchain/rover.yaml and docs/deploy.md.
#include <cstdint>
#include <limits>
#include <string>

namespace slipnav::config {

struct CanConfig {
  std::string backend = "socketcan";  // socketcan | log (replay a candump log) | loopback
  std::string interface = "can0";     // SocketCAN interface (backend socketcan), < 16 characters
  std::string log_path;               // candump -l file (backend log)
};

struct CameraConfig {
  std::string source = "none";  // none | image_dir | aravis | v4l2 (refused: not in this build)
  std::string image_dir;        // a recorded stream's image directory (source image_dir)
  std::string device = "/dev/video0";  // V4L2 device (source v4l2)
  double rate_hz = 2.0;         // expected frame rate (0 < rate_hz <= 100)
  int channels = 3;             // 1 (grey) or 3 (BGR); the image size comes from the calibration
  // image_dir playback: first_can_frame maps the stream's time onto the run's clock at the first
  // CAN frame received (the stream's can.log played by canplayer); none maps it at the run's start.
  std::string sync = "first_can_frame";
  // source aravis: two GigE Vision cameras (platform/camera/AravisStereoCamera.hpp).
  std::string left_id;                 // Aravis device id, serial or address of the left camera
  std::string right_id;                // ... of the right camera
  std::string pixel_format = "Mono8";  // Mono8 (grey only) | BayerRG8 | RGB8
  double frame_rate_hz = 10.0;         // the cameras' AcquisitionFrameRate, (0, 100]
  double pair_tolerance_ms = 5.0;      // left/right stamps further apart never pair, (0, 1000]
};

struct RoverGeometryConfig {
  std::string kind = "rocker_bogie6";  // rocker_bogie6 | differential_drive
  int wheel_count = 6;                 // 6 (rocker-bogie); 2 or 4 (differential drive)
  double wheel_radius_m = 0.10;
  double track_width_m = 0.50;
  double wheelbase_m = 0.60;
  int ticks_per_rev = 4096;
};

struct RealtimeConfig {
  int fifo_priority = 50;    // SCHED_FIFO priority 1..99 of the flight thread; 0 = normal scheduling
  bool lock_memory = true;   // mlockall(MCL_CURRENT | MCL_FUTURE)
  int cpu = -1;              // pin the flight thread to this CPU; -1 = no affinity
};

struct RecordConfig {
  bool enabled = true;
  std::string out_dir = "/var/lib/slipnav/record";  // a run writes <out_dir>/<run_name>/
  std::string run_name;                // empty: "run-<monotonic seconds>"
  double telemetry_period_s = 1.0;     // telemetry.csv snapshot and events.log drain period
};

struct ModelsConfig {
  std::string dir = "/usr/share/slipnav/models";  // relative model names are resolved here
  std::string terrain;             // terrain classifier model file; empty = not used
  std::string slip;                // slip regressor model file; empty = not used
  std::string stereo_calibration;  // stereo calibration file; empty = not used
  bool learn_online = true;        // false: the slip regressors are frozen (no online learning)
};

struct PoseConfig {
  std::string source = "vo";  // vo (stereo VO, wheels + IMU when it fails) | wheel | stream (image_dir pose.txt)
};

// Onboard navigation (FlightConfig::navigation): the planner plans to the goal and the path follower
// sends its commands on the bus (DRIVE_CMD, DriveCommandPublisher). Off by default: with it off the
// rover's own drive controller commands the wheels, as before.
struct NavigationKeys {
  bool enabled = false;
  double goal_x_m = std::numeric_limits<double>::quiet_NaN();  // world frame; NaN: not given
  double goal_y_m = std::numeric_limits<double>::quiet_NaN();  // required when enabled
  double max_speed_mps = 0.2;   // = PathFollowerConfig's default, (0, 5]
  double slip_check_pct = 40.0;  // = SlipCheckConfig::limit_pct's default; 0: no slip check, [0, 100]
  bool has_goal() const { return goal_x_m == goal_x_m && goal_y_m == goal_y_m; }  // neither NaN
};

struct RoverConfig {
  int config_version = 1;           // must be 1
  std::string source_path;          // the file this was read from (empty for defaults)
  int tick_hz = 100;                // scheduler master tick, 1..1000 Hz
  double duration_s = 0.0;          // 0 = run until SIGINT/SIGTERM
  std::uint64_t arena_bytes = 64ull << 20;  // init arena, 4 KiB .. 2 GiB
  double health_max_silence_s = 0.5;        // a component silent this long is flagged stale
  RoverGeometryConfig rover;
  CanConfig can;
  CameraConfig camera;
  RealtimeConfig realtime;
  RecordConfig record;
  ModelsConfig models;
  PoseConfig pose;
  NavigationKeys navigation;

  // A model file's full path: name as is when absolute, else models.dir/name; "" when name is "".
  std::string model_path(const std::string& name) const;
};

struct ConfigError {
  std::string key;     // dotted key ("can.interface"); "" for file-level problems
  std::string reason;  // why it was refused
  std::string message() const;  // "<file>: key 'can.interface': <reason>"
  std::string file;
};

// Reads and validates `path`: its checksum line first (platform/base/TextChecksum.hpp: the last
// line "# crc32: <8 hex>" over every byte before it; a file without one, or edited since, is
// refused), then the content (empty content: all defaults). On success fills `out` and returns
// true; on failure fills `error` (out is left in an unspecified but valid state) and returns false.
// Never throws.
bool load_rover_config(const std::string& path, RoverConfig& out, ConfigError& error);
// `slipnav run --config FILE --stamp`: rewrites the file ending with the checksum line of its content
// (replacing one that ends it). It does not judge the content: the caller loads the file afterwards
// for the verdict (a refused key still refuses the file, now for its own reason).
bool stamp_rover_config(const std::string& path, ConfigError& error);
// Same, from YAML text in memory (tests); `name` labels messages.
bool parse_rover_config(const std::string& yaml, const std::string& name, RoverConfig& out, ConfigError& error);
// Checks the cross-key rules and the model files of an already filled config (the loaders call it).
bool validate_rover_config(const RoverConfig& config, ConfigError& error);

}  // namespace slipnav::config
