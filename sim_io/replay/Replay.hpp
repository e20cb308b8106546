#pragma once
// `slipnav replay STREAM --out DIR [--models DIR] [--freeze] [--save-models DIR] [--rate R]`:
// runs the flight topology (FlightSystem: the same components, scheduler and drivers as on the
// rover, CAN through the log-replay backend, on the simulated clock) over a recorded stream and
// writes summary.json, slip_predictions.csv, measured_steps.csv, events.log, telemetry.csv and the
// figures. The flight thread is armed in the counting allocator for every scheduler tick and every
// delivery; PNG decoding and file output run disarmed between ticks (the I/O side).
#include <cstdint>
#include <string>

#include "components/flight/VoStage.hpp"

namespace slipnav::replay {

struct ReplayOptions {
  std::string stream_dir;
  std::string out_dir;
  std::string models_dir;       // terrain.model (required) and slip.model (optional) are read here
  std::string save_models_dir;  // when set, the learned slip model is written there at the end
  bool learn = true;            // false: regressors frozen (held-out evaluation)
  bool figures = true;
  bool progress = true;         // progress bar when stdout is a terminal
  double rate = 0.0;            // 0: as fast as possible; 1: real time
  double max_duration_s = 0.0;  // > 0: stop after this much stream time
  // A measured step teaches the regressor of the class the map held for the cell only when that
  // class had at least this probability (the model file records it: keep it the same).
  float learn_min_class_p = 0.5f;
  // stream: pose.txt; vo: the rover's stereo VO (wheels + IMU when it fails), starting from
  // pose.txt's first pose; wheel: wheel odometry + IMU from there.
  PoseSourceMode pose_source = PoseSourceMode::Stream;
  // FlightConfig::max_step_slip_sigma_pct: VO-backed steps measured more loosely are not learned;
  // < 0: FlightConfig's own default (one default, not two that must agree).
  double max_step_slip_sigma_pct = -1.0;
};

struct ReplaySummary {
  std::uint64_t cycles = 0, deadline_overruns = 0, heap_allocations_after_init = 0;
  std::uint64_t images_received = 0, images_processed = 0, cells_classified = 0, patches_classified = 0;
  std::uint64_t steps_measured = 0, examples_learned = 0, predictions_logged = 0;
  double terrain_accuracy = -1, slip_x_rmse_pct = -1;
  double measured_slip_x_rmse_pct = -1;  // measured steps (learned-from) against the truth steps
  std::uint64_t steps_without_vo = 0;
  std::uint64_t steps_weak_vo = 0;  // VO-backed, but measured too loosely to learn from
  std::uint64_t slip_pairs = 0;  // predictions scored against the slip measured on arrival
  // slip_x_rmse_pct / slip_pairs score the flight's prediction (slopes along the heading the cell
  // was seen from); these the same evidence at the heading driven on arrival (frozen models only).
  double driven_slip_x_rmse_pct = -1;
  std::uint64_t driven_slip_pairs = 0;
  std::string output_digest;
};

int run_replay(const ReplayOptions& options, ReplaySummary* summary, std::string* err);

}  // namespace slipnav::replay
