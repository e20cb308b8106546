#pragma once
// The recorded-stream format (docs/formats.md, format version kStreamFormatVersion): a directory with
//   stream.yaml       format version, rover model and geometry, sensors, start time, scenario
//   can.log           candump -L lines: wheel encoders, IMU, drive commands (rover DBC codecs)
//   images.csv        stamp_ns,left,right  (paths relative to the stream directory)
//   images/left/*.png images/right/*.png
//   calibration.yaml  OpenCV FileStorage: K1 D1 K2 D2 R T image size, camera-to-rover extrinsics
//   pose.txt          TUM trajectory "t tx ty tz qx qy qz qw" (rover pose in world)
//   truth/            optional ground truth (simulator): terrain, class map, slopes, per-step slip
// Ground side (desktop / I/O thread): these types use std::string and std::vector.
#include <cstdint>
#include <string>
#include <vector>

#include "components/interfaces/Pose.hpp"
#include "components/interfaces/RoverState.hpp"

namespace slipnav::stream {

constexpr int kStreamFormatVersion = 1;

// One problem found in a stream: which file, which line (1-based, 0 = whole file), what.
struct StreamFault {
  std::string file;
  int line = 0;
  std::string message;
  bool fatal = false;  // the stream cannot be used at all (e.g. stream.yaml missing)
  std::string str() const;  // "<file>:<line>: <message>"
};

struct CameraSensor {
  double rate_hz = 2.0;
  std::int32_t width = 320;
  std::int32_t height = 240;
  std::int32_t channels = 3;  // PNGs are 8-bit grey (1) or BGR (3)
};

struct ImuSensor {
  double rate_hz = 50.0;
};

struct EncoderSensor {
  double rate_hz = 50.0;
};

struct StreamMeta {
  int format_version = kStreamFormatVersion;
  std::string source = "unknown";        // "simulator", "rover", ...
  std::string scenario;                  // simulator scenario name (empty otherwise)
  std::uint64_t seed = 0;
  std::int64_t start_ns = 0;             // stamp of the first sample (all stamps are absolute ns)
  std::int64_t duration_ns = 0;
  std::string pose_source = "ground_truth";  // "ground_truth" | "visual_odometry" | "vo_like_drift"
  RoverModel rover;
  std::string can_interface = "can0";
  CameraSensor camera;
  ImuSensor imu;
  EncoderSensor encoders;
  bool has_goal = false;                 // planner scenarios: goal position in world (m)
  double goal_x_m = 0, goal_y_m = 0;
  bool has_truth = false;
  std::vector<std::string> class_names;  // terrain classes of truth/ (index = class id)
};

// Rectified stereo calibration (pinhole; distortion kept for generality, zero for the simulator).
struct StereoCalibration {
  std::int32_t width = 0, height = 0;
  double K1[9] = {}, D1[5] = {}, K2[9] = {}, D2[5] = {};
  double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // OpenCV stereoCalibrate convention: x2 = R x1 + T
  double T[3] = {0, 0, 0};
  Pose3 rover_from_left;   // camera-to-rover extrinsics: p_rover = q * p_cam + t
  Pose3 rover_from_right;
  double baseline_m() const { return T[0] < 0 ? -T[0] : T[0]; }
};

struct ImageEntry {
  std::int64_t stamp_ns = 0;
  std::string left;   // relative to the stream directory
  std::string right;
  int line = 0;       // line in images.csv
};

// Paths of the files inside a stream directory.
inline std::string stream_file(const std::string& dir, const char* name) { return dir + "/" + name; }

const char* rover_kind_name(RoverModel::Kind k);
bool parse_rover_kind(const std::string& s, RoverModel::Kind& out);

}  // namespace slipnav::stream
