#pragma once
// FlightSetup: what `slipnav replay` and `slipnav run` both do before the flight topology starts —
// load the terrain classifier model into its own arena, and fill a FlightConfig from a stereo
// calibration, a rover model and the image channel count. Init-time only (may allocate).
#include <cstdint>
#include <string>
#include <vector>

#include "components/flight/FlightSystem.hpp"
#include "components/terrain/TerrainCascade.hpp"
#include "components/terrain/TerrainClassifier.hpp"
#include "platform/base/InitArena.hpp"
#include "sim_io/stream/StreamFormat.hpp"

namespace slipnav::setup {

// Reserves `arena` for the worst model the default capacities allow, loads `path` into `classifier`
// (version and CRC checked by the classifier) and seals the arena. On failure `why` says what.
bool load_terrain_classifier(const std::string& path, InitArena& arena, terrain::TerrainClassifier& classifier,
                             std::string& why);

// The terrain model the topology flies: a plain texton model (SNTX) or a cascade (SNTC, thesis
// chapter 5) whose last stage is the texton model. texton(): the texton model (class names,
// features); flown(): what the map-cell index calls.
struct FlightTerrain {
  InitArena arena;
  terrain::TerrainClassifier plain;
  terrain::CascadeClassifier cascade;
  bool is_cascade = false;
  terrain::TerrainClassifier& texton() { return is_cascade ? cascade.final_stage() : plain; }
  PatchClassifier& flown() { return is_cascade ? static_cast<PatchClassifier&>(cascade) : plain; }
  const char* kind() const { return is_cascade ? "cascade" : "texton"; }
};
// Loads `path` (either kind, told by its magic) as load_terrain_classifier does.
bool load_flight_terrain(const std::string& path, FlightTerrain& terrain, std::string& why);

// The FlightConfig for a rover of `rover` geometry seeing through `calibration` (image size from it)
// with `channels`-channel images, classified by `classifier`. When the calibration is not already
// rectified (distortion or rotation), `rectify_storage` receives the calibration the stereo
// pipeline rectifies with and fc.calibration points at it: keep it alive as long as the system.
void configure_flight(FlightConfig& fc, const RoverModel& rover, const stream::StereoCalibration& calibration,
                      std::int32_t channels, const terrain::TerrainClassifier& classifier,
                      StereoCalibration& rectify_storage);

// "flight topology init failed in COMPONENT: STATUS" (+ the slip model's own error when it was the
// regressor): the ground tools' message for a FlightSystem::init() that did not return Ok.
std::string init_failure_message(FlightSystem& system, Status status);

// The output files both write (ground side; std::string). slip_predictions.csv: the columns up to
// `known` are shared (replay appends its truth columns); a row's fields end without a newline.
struct PredictionFields {
  std::int64_t stamp_ns = 0;
  double cell_x_m = 0, cell_y_m = 0, range_m = 0;
  const float* p = nullptr;  // class_count() probabilities
  std::int32_t best_class = kNoClass;
  double pitch_deg = 0, roll_deg = 0;
  bool known = false;
  double slip_x_pct = 0, slip_yaw_pct = 0, sigma_x_pct = 0;
};
std::string prediction_csv_header(const terrain::TerrainClassifier& classifier);
void append_prediction_fields(std::string& out, const PredictionFields& f, const terrain::TerrainClassifier& classifier);
// measured_steps.csv: the header line and one line per step (with newlines).
const char* measured_steps_csv_header();
void append_measured_step(std::string& out, const MeasuredStep& m, const terrain::TerrainClassifier& classifier);

// The ground side's drain of the flight topology's record channels, the same for replay and run:
// drain() moves the pending prediction records and measured steps into buffers reserved at
// construction (no allocation while draining); the caller writes them and calls clear(). A full
// buffer leaves the rest in the channel for the next drain (and drain() returns false).
class OutputDrain {
 public:
  OutputDrain(std::size_t max_records, std::size_t max_steps, std::size_t max_poses = 1024);
  bool drain(FlightSystem& system);
  const std::vector<PredictionRecord>& records() const { return records_; }
  const std::vector<MeasuredStep>& steps() const { return steps_; }
  // The VoStage's poses (pose.source vo | wheel), oldest first.
  const std::vector<Pose3>& vo_poses() const { return vo_poses_; }
  void clear();

 private:
  std::vector<PredictionRecord> records_;
  std::vector<MeasuredStep> steps_;
  std::vector<Pose3> vo_poses_;
};

}  // namespace slipnav::setup
