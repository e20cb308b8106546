#pragma once
// The terrain simulator behind `slipnav simulate`: builds a scenario's terrain, drives the rover
// along its waypoints with a kinematic model (six-wheel rocker-bogie skid-steer, or differential
// drive) on a 100 Hz physics tick, applies per-class slip (SlipModel.hpp) as a function of pitch
// along the heading and roll across it plus slowly varying noise, and writes a recorded stream
// (sim_io/stream): CAN frames through the rover codecs (wheel encoders 100 Hz, IMU 100 Hz, drive
// commands 20 Hz), stereo PNGs at camera_hz, the true pose (pose.txt) and truth/.
// Deterministic: same configuration and seed → byte-identical stream. Ground tool: heap allowed.
#include <cstdint>
#include <string>

#include "components/interfaces/RoverState.hpp"
#include "sim_io/sim/Renderer.hpp"
#include "sim_io/sim/Terrain.hpp"
#include "sim_io/stream/StreamFormat.hpp"

namespace slipnav::sim {

struct SimConfig {
  std::string scenario = "mars-yard";
  std::uint64_t seed = 1;
  double duration_s = 60.0;
  std::string out_dir;
  std::string textures_dir;          // empty: procedural textures
  StereoRig rig;
  double camera_hz = 2.0;            // stereo pairs per second (one slip step per pair)
  RoverModel rover;                  // kind RockerBogie6 (default) or DifferentialDrive
  double speed_mps = 0;              // 0: the scenario's default
  double vo_drift_pct = 0;           // > 0: pose.txt gets VO-like random-walk drift (percent of distance)
  bool render_images = true;         // false: images.csv/PNGs are skipped (fast kinematics-only runs)
  int png_compression = 1;
  std::int64_t start_ns = 1767225600LL * 1000000000LL;  // 2026-01-01T00:00:00Z
};

struct SimResult {
  std::size_t images = 0;
  std::size_t can_frames = 0;
  std::size_t steps = 0;
  double distance_m = 0;
  double mean_slip_x_pct = 0;
  double max_slip_x_pct = 0;
  double render_s = 0;   // wall seconds spent rendering (diagnostics only; never in the stream)
  double mean_march_steps = 0;
  std::string error;
};

bool simulate(const SimConfig& config, SimResult& result);

// The truth/ directory of a stream (terrain.yaml, height and class maps, classes.csv, slopes.csv,
// waypoints.csv; docs/formats.md) and the header of truth/steps.csv (rows: SimRover).
bool write_truth_terrain(const std::string& dir, const Scenario& scenario, const std::vector<ClassTexture>& textures);
const char* steps_csv_header();
// The (rectified, ideal) stereo calibration of the simulated rig, as calibration.yaml holds it.
stream::StereoCalibration rig_calibration(const StereoRig& rig);

// Builds the textures (photos when textures_dir is set, falling back per class to procedural).
std::vector<ClassTexture> make_textures(const Scenario& scenario, const std::string& textures_dir, std::uint64_t seed,
                                        std::string* log);

}  // namespace slipnav::sim
