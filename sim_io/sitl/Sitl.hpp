#pragma once
// `slipnav sitl`: software in the loop. The terrain simulator (SimRover, Renderer) and the flight
// topology (FlightSystem with navigation: planner, path follower, DriveCommandPublisher) run in
// lockstep on the simulated clock, 100 Hz:
//   simulator: wheel encoder + IMU frames of the tick onto the CAN bus (LoopbackCanBus), the true
//   pose to the pose input (pose source "stream": truth), a stereo pair rendered from the true
//   pose at the camera rate -> flight tick (armed in the counting allocator) -> the DRIVE_CMD
//   frames the flight software sent drive the simulated rover for the next 10 ms.
// Output directory: a normal recorded stream (stream.yaml, can.log with both directions,
// pose.txt, images, truth/: `slipnav replay` replays it), events.log, summary.json and path.png
// (the driven path over the terrain with the planned paths).
// Ends at the goal (planner GoalReached), when stuck (>= 80 % slip over >= 1 m of commanded
// travel, or moved less than 0.5 m in 30 s while commanded to move over 1 m), after 20 s
// without a path, or at the duration. Deterministic: same options, byte-identical outputs.
#include <cstdint>
#include <string>

namespace slipnav::sitl {

struct SitlOptions {
  std::string scenario = "sandy-slope";
  std::uint64_t seed = 1;
  std::string out_dir;
  bool has_goal = false;  // false: the scenario's goal
  double goal_x_m = 0, goal_y_m = 0;
  double duration_s = 0;  // 0: straight-line time to the goal at the rover's speed x 2 + 60 s
  std::string models_dir;       // terrain.model (required), slip.model (optional)
  std::string save_models_dir;  // the learned slip model is written here at the end (needs learn)
  std::string planner = "slip";  // geometric | slip | oracle (slip with the simulator's own curves)
  std::string pose_source = "stream";
  bool learn = false;            // learn slip online (else the models are frozen)
  bool planner_memory = false;   // the planner's cost-to-go memory (PlannerConfig::memory_side)
  bool no_answer_nearest = true;  // no-answer moves priced from the nearest answer (TraversalCostConfig)
  bool no_answer_unlearned_worst = false;  // never-learned classes priced by the worst learned class
  double unlearned_floor_cost = 0.0;       // ... at least this (TraversalCostConfig)
  // The slip check's limit (SlipCheckConfig::limit_pct; 0: off). < 0: the flight default with the
  // slip-aware and oracle planners, off with the geometric one (the baseline without slip
  // knowledge, and the protocol's training drives, which must reach high slip to learn it).
  double slip_check_pct = -1.0;
  double camera_hz = 2.0;
  bool write_images = true;      // false: stereo pairs are rendered and flown but not stored
};

struct SitlSummary {
  bool reached_goal = false;
  bool stuck = false;
  double time_s = 0, distance_m = 0, mean_slip_x_pct = 0, max_slip_x_pct = 0;
  std::uint64_t replans = 0, deadline_overruns = 0, heap_allocations_after_init = 0;
  std::string end_reason;
};

// 0 on a finished run (whatever its outcome); 1 on a failure (err says why); 2 on a refused
// configuration (err says why; nothing written).
int run_sitl(const SitlOptions& options, SitlSummary* summary, std::string* err);

}  // namespace slipnav::sitl
