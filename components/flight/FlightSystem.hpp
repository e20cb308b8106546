#pragma once
// FlightSystem: the flight topology of slipnav, the same on the rover and in replay.
//
// The topology is one table (FlightSystem.cpp, the rows in build_topology()): for every component
// its rate group, its order in the group, its time budget, its work budget and its health watch.
// init() adds the components to the Topology in table order (which gives them their ids, event
// bases and init order: the map before the index and the predictor, which size from it), builds
// the rate groups from the same rows and wires the components' topics. docs/architecture.md shows
// the table.
//
// The camera side (a camera driver thread on the rover, the stream player in replay) calls
// on_stereo_pair(); poses from VO / pose.txt go through pose_input().push(). On the simulated clock
// a member's cost is its work units times a per-unit cost calibrated from instruction counts
// (docs/architecture.md), so overruns are deterministic.
// Outputs leave through record channels (prediction_records(), measured_steps()); the other
// accessors are for ground-side summaries and figures.
// Memory: all components are members; init() reserves one arena, initialises in order and seals.
#include <cstdint>

#include "components/can_monitor/CanBusMonitor.hpp"
#include "components/drivers/CanRouter.hpp"
#include "components/drivers/DriveCommandPublisher.hpp"
#include "components/drivers/ImuDriver.hpp"
#include "components/drivers/WheelEncoderDriver.hpp"
#include "components/flight/DriveCommandMonitor.hpp"
#include "components/flight/OnlineSlipModel.hpp"
#include "components/flight/PathFollower.hpp"
#include "components/flight/PerceptionStage.hpp"
#include "components/flight/PlannerStage.hpp"
#include "components/flight/PosePropagator.hpp"
#include "components/flight/PoseSource.hpp"
#include "components/flight/RegressorSlipModel.hpp"
#include "components/flight/SlipCheck.hpp"
#include "components/flight/SlipLearning.hpp"
#include "components/flight/SlipPredictionStage.hpp"
#include "components/flight/VoStage.hpp"
#include "components/framework/Health.hpp"
#include "components/framework/Scheduler.hpp"
#include "components/framework/Topology.hpp"
#include "components/image_ring/ImageRing.hpp"
#include "components/map/ElevationMap.hpp"
#include "components/patch_index/MapCellIndex.hpp"
#include "components/slip/SlipEstimator.hpp"
#include "components/slip/TrainingAssociator.hpp"

namespace slipnav {

struct MemberBudget {
  std::int64_t budget_ns;
  std::uint32_t work_units;  // per run (0 = unlimited)
  std::int64_t ns_per_unit;  // simulated cost of one unit spent
  std::int64_t fixed_ns = 0;  // simulated cost of a run, whatever it did
};

// Onboard navigation (issue 16): the planner and the path follower fly when enabled; their
// commands go to the DriveCommandPublisher, so command_drive must be on too (else init refuses).
struct NavigationConfig {
  bool enabled = false;
  PlannerConfig planner{};
  PathFollowerConfig follower{};
  // 10 Hz group (ticks 9 and 19 mod 20, clear of the 5/10 Hz stages): a unit is one cell for
  // geometry, one move heading's slip prediction (3 axes over the classes) or one A* expansion.
  MemberBudget plan{4000000, 3000, 1000};
  // Ground experiments only (sitl --planner oracle): the slip curves the planner asks instead of
  // the learned model (nullptr: the learned model, as on the rover).
  const SlipModel* planner_model = nullptr;
  // The planner and the follower read the pose propagated by the wheels and the IMU's yaw rate
  // between the PoseSource's poses (PosePropagator; its rover model is FlightConfig::rover);
  // false: the PoseSource's newest pose as it is.
  bool propagate_pose = true;
  PosePropagatorConfig propagation{};
  // The slip check (SlipCheck: stop, mark the slipped cells lethal, back out, replan; give up
  // after max_trips). limit_pct 0: not flown.
  SlipCheckConfig slip_check{};
};

struct FlightConfig {
  RoverModel rover{};
  std::int32_t image_width = 320;
  std::int32_t image_height = 240;
  std::int32_t image_channels = 3;
  PinholeCamera camera{};          // rectified left camera
  double baseline_m = 0.25;
  Pose3 rover_from_left{};         // camera-to-rover extrinsics of the (rectified) left camera
  const StereoCalibration* calibration = nullptr;  // nullptr: images arrive rectified
  std::int32_t num_disparities = 48;
  std::int32_t reproject_stride = 2;
  ElevationMapConfig map{};
  MapCellIndexConfig index{};
  ImageRingConfig ring{};
  SlipEstimatorConfig estimator{};
  TrainingAssociatorConfig associator{};
  SlipPredictionConfig prediction{};
  SlipRegressorConfig regressor{};  // model_path: loaded at init when set
  bool learning = true;             // false: the regressors are frozen (held-out evaluation)
  // A VO-backed step whose own uncertainty (the VO covariance over the step, as a share of the
  // commanded distance) exceeds this is not learned from; <= 0: every backed step. Off by default:
  // a 4 % limit refuses the worst-measured 7 % of steps but flips the demo's fragile closed loop
  // (docs/vo.md "Weak steps").
  double max_step_slip_sigma_pct = 0.0;
  // Another slip model in place of the LWPR regressor (e.g. terrain learned from automatic
  // supervision, components/auto_terrain); it must outlive the system. nullptr: the regressor.
  OnlineSlipModel* slip_model = nullptr;
  std::int64_t tick_ns = 10000000;  // 100 Hz master tick
  // Simulated costs per work unit at 1 instruction per ns (a ~1 GIPS ARM core), calibrated from
  // callgrind over a replay (toolchain/resource-figures.sh, docs/resources.md "cost model check":
  // instructions of all a member's runs / the units it used): stereo ≈ 165 k a unit (SGM rows;
  // rectify and reproject units are cheaper), slope fit ≈ 0.9 k a cell, patch ≈ 2.1 k a pixel
  // (bilinear cut + texton features; 2.2 k charged) plus the per-patch k-NN (index.patch_fixed_cost_units),
  // slip prediction ≈ 0.7 k a cell (up to 6 LWPR predictions; 2 k charged). Every tick's members
  // must fit in the 10 ms tick: perception ≤ 4 ms + the one 5/10 Hz stage due (≤ 5 ms) + the
  // 100 Hz chain. init() refuses an index budget smaller than its largest patch.
  MemberBudget perception{5000000, 24, 165000};  // a 320×240 / 48-disparity frame ≈ 35 ticks
  MemberBudget map_slopes{3000000, 900, 1000};
  MemberBudget index_work{5000000, 2270, 2200};  // ≈ 3 average patches a run, 10 Hz
  MemberBudget predict{6000000, 300, 2000};
  // Where the rover's pose comes from: its stereo VO (wheel odometry + IMU when VO fails), wheel
  // odometry + IMU alone, or the stream (pose.txt pushed through pose_input()).
  PoseSourceMode pose_source = PoseSourceMode::Stream;
  // VO: ~13.4 k units a 320x240 frame (1 unit ≈ 1.4 k instructions on average, up to 1.65 k in
  // a run: timing.vo_member_cycle_instructions), charged at the worst 1.7 k, in its own group on
  // the even ticks (the index, slopes, prediction and planner run on odd ones): 6 runs = 0.12 s a
  // frame. 2400 units hold the largest single item (the Gauss-Newton refinement), so no run is
  // charged less than it did.
  MemberBudget vo{4500000, 2400, 1700};
  // Drive commands requested on drive_requests() are sent on the bus (DRIVE_CMD) by a
  // DriveCommandPublisher member. Off in replay and until a planner flies (the recorded / the
  // drive controller's own commands are on the bus then).
  bool command_drive = false;
  NavigationConfig navigation{};
};

class FlightSystem final : private PosedPairSink {
 public:
  FlightSystem(Clock& clock, CanBus& bus, PatchClassifier& classifier, const FlightConfig& config);
  FlightSystem(const FlightSystem&) = delete;
  FlightSystem& operator=(const FlightSystem&) = delete;

  // Wires, initialises every component (arena_bytes, once) and builds the rate groups.
  Status init(std::size_t arena_bytes);
  // Camera side: one stereo pair at stamp_ns. Writes both images into the ring with the pose at
  // that stamp; a pair without a pose yet is dropped (counted).
  // pose.source vo / wheel: the pair waits in the VoStage until its pose is known.
  Status on_stereo_pair(std::int64_t stamp_ns, const ConstImageU8& left, const ConstImageU8& right);
  // pose.source vo / wheel: the rover's pose at the start (else the site frame's origin).
  void set_start_pose(const Pose3& pose) { vo_.set_start_pose(pose); }

  Scheduler& scheduler() { return scheduler_; }
  Topology& topology() { return topology_; }
  EventLog& events() { return events_; }
  TelemetryTable& telemetry() { return telemetry_; }
  // Inputs.
  PoseSource& pose_input() { return poses_; }
  Topic<DriveCommand>& drive_requests() { return drive_requests_; }
  // Outputs (record channels: nothing is lost silently, overflow is counted).
  SlipPredictionStage::RecordOut& prediction_records() { return prediction_.records(); }
  SlipLearning::StepChannel& measured_steps() { return learning_.measured_steps(); }
  VoStage::PoseRecords& vo_pose_records() { return vo_.pose_records(); }
  // Ground-side views, for summaries, figures and saving the learned model.
  const PoseHistory& poses() const { return poses_; }
  const SlipLearning& learning() const { return learning_; }
  const SlipPredictionStage& prediction() const { return prediction_; }
  const PlannerStage& planner() const { return planner_; }
  const PathFollower& follower() const { return follower_; }
  const SlipCheck& slip_check() const { return slip_check_; }
  bool slip_check_flies() const { return config_.navigation.enabled && config_.navigation.slip_check.limit_pct > 0.0; }
  const PosePropagator& propagator() const { return propagator_; }
  const DriveCommandPublisher& drive_publisher() const { return drive_publisher_; }
  const DriveCommandMonitor& drive_monitor() const { return drive_; }
  SlipRegressor& regressor() { return regressor_; }
  const PerceptionStage& perception() const { return perception_; }
  const VoStage& vo() const { return vo_; }
  PoseSourceMode pose_source() const { return config_.pose_source; }
  const ElevationMap& map() const { return map_; }
  const MapCellIndex& index() const { return index_; }
  ImageRing& ring() { return ring_; }
  const CanBusMonitor& can_monitor() const { return can_monitor_; }
  std::uint64_t pairs_without_pose() const { return pairs_without_pose_; }
  std::uint64_t pairs_rejected() const { return pairs_rejected_; }

 private:
  static StereoPipelineConfig stereo_config(const FlightConfig& c);
  static VoStageConfig vo_config(const FlightConfig& c);
  static PosePropagatorConfig propagation_config(const FlightConfig& c);
  // What the planner and the follower read: the propagated pose, or the PoseSource's.
  const PoseHistory& navigation_poses() const;
  Status on_posed_pair(const Pose3& rover_pose, const ConstImageU8& left, const ConstImageU8& right) override;
  Status build_topology();

  FlightConfig config_;
  Clock& clock_;
  EventLog events_;
  TelemetryTable telemetry_;
  Topology topology_;
  Scheduler scheduler_;
  CanRouter router_;
  WheelEncoderDriver wheels_;
  ImuDriver imu_;
  DriveCommandMonitor drive_;
  PoseSource poses_;
  SlipEstimator estimator_;
  TrainingAssociator associator_;
  SlipRegressor regressor_;
  RegressorSlipModel slip_model_;
  SlipLearning learning_;
  ImageRing ring_;
  ElevationMap map_;
  MapCellIndex index_;
  PerceptionStage perception_;
  SlipPredictionStage prediction_;
  VoStage vo_;
  HealthMonitor health_;
  CanBusMonitor can_monitor_;
  DriveCommandPublisher drive_publisher_;
  Topic<DriveCommand> drive_requests_;
  PosePropagator propagator_;
  PlannerStage planner_;
  PathFollower follower_;
  SlipCheck slip_check_;
  // The rate groups; the table's group column names them, the scheduler runs them in this order.
  enum Group : std::uint8_t { kFast = 0, kVo, kPerception, kSlopes, kIndex, kPredict, kSlow, kPlan, kGroups };
  RateGroup groups_[kGroups] = {
      {"100Hz", 1, 0},       {"50Hz-vo", 2, 0},  // even ticks
      {"perception", 1, 0}, {"5Hz-map", 20, 3},
      {"10Hz-index", 10, 5},  // ticks 5 and 15 mod 20 (+ 1, 11, 13, 17: a classifier charged by estimate)
      {"5Hz-predict", 20, 7}, {"1Hz", 100, 50},
      {"10Hz-plan", 10, 9},  // ticks 9 and 19 mod 20 (navigation only)
  };
  std::size_t arena_bytes_ = 0;
  std::uint64_t pairs_without_pose_ = 0;
  std::uint64_t pairs_rejected_ = 0;
};

}  // namespace slipnav
