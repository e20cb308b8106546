#include "components/flight/FlightSystem.hpp"

#include "components/flight/VoStage.hpp"

namespace slipnav {

namespace {
PerceptionConfig perception_config(const FlightConfig& c, const StereoPipelineConfig& stereo) {
  PerceptionConfig p;
  p.stereo = stereo;
  p.calibration = c.calibration;
  p.width = c.image_width;
  p.height = c.image_height;
  return p;
}
// The model prediction and the planner read: the configured replacement (auto_terrain) or the
// system's own regressor.
const SlipModel& active_slip_model(const FlightConfig& c, const SlipModel& own) {
  return c.slip_model != nullptr ? static_cast<const SlipModel&>(*c.slip_model) : own;
}
}  // namespace

StereoPipelineConfig FlightSystem::stereo_config(const FlightConfig& c) {
  StereoPipelineConfig s;
  s.sgm.max_width = c.image_width;
  s.sgm.max_height = c.image_height;
  s.sgm.max_disparities = c.num_disparities;
  s.num_disparities = c.num_disparities;
  s.reproject.stride = c.reproject_stride;
  s.camera_to_rover = c.rover_from_left;
  s.camera = c.camera;
  s.baseline_m = c.baseline_m;
  return s;
}

VoStageConfig FlightSystem::vo_config(const FlightConfig& c) {
  VoStageConfig v;
  v.mode = c.pose_source;
  v.vo.camera.fx = c.camera.fx;
  v.vo.camera.fy = c.camera.fy;
  v.vo.camera.cx = c.camera.cx;
  v.vo.camera.cy = c.camera.cy;
  v.vo.camera.baseline_m = c.baseline_m;
  v.rover = c.rover;
  v.rover_from_left = c.rover_from_left;
  v.calibration = c.calibration;
  v.width = c.image_width;
  v.height = c.image_height;
  v.channels = c.image_channels;
  return v;
}

PosePropagatorConfig FlightSystem::propagation_config(const FlightConfig& c) {
  PosePropagatorConfig p = c.navigation.propagation;
  p.rover = c.rover;
  return p;
}

const PoseHistory& FlightSystem::navigation_poses() const {
  return config_.navigation.propagate_pose ? static_cast<const PoseHistory&>(propagator_)
                                           : static_cast<const PoseHistory&>(poses_);
}

FlightSystem::FlightSystem(Clock& clock, CanBus& bus, PatchClassifier& classifier, const FlightConfig& config)
    : config_(config),
      clock_(clock),
      topology_(clock, events_, telemetry_),
      scheduler_(clock, config.tick_ns),
      router_(bus),
      wheels_(WheelEncoderConfig{config.rover}),
      imu_(),
      drive_(),
      poses_(),
      estimator_(config.estimator),
      regressor_(config.regressor),
      slip_model_(regressor_),
      learning_(associator_, config.slip_model != nullptr ? config.slip_model : &slip_model_, config.associator),
      ring_(config.ring),
      map_(config.map),
      index_(map_, ring_, classifier, config.index),
      perception_(ring_, map_, index_, imu_.imu_topic(), perception_config(config, stereo_config(config))),
      prediction_(map_, index_, poses_, active_slip_model(config, slip_model_), associator_, config.prediction),
      vo_(wheels_.wheel_topic(), imu_.imu_topic(), vo_config(config)),
      can_monitor_("can_bus", bus),
      drive_publisher_(bus),
      propagator_(poses_, wheels_.wheel_topic(), imu_.imu_topic(), propagation_config(config)),
      planner_(map_, prediction_, navigation_poses(),
               config.navigation.planner_model != nullptr ? *config.navigation.planner_model
                                                          : active_slip_model(config, slip_model_),
               config.navigation.planner),
      follower_(navigation_poses(), config.navigation.follower),
      slip_check_(navigation_poses(), config.navigation.slip_check) {
  slip_model_.set_frozen(!config.learning);
}

// The flight topology: one row per member, in init order (ids, event bases, telemetry columns).
// Within a rate group members run by `order`. health_ns: the longest silence the HealthMonitor
// accepts (0: not watched). A row whose component is null is left out (an optional member).
Status FlightSystem::build_topology() {
  struct Row {
    Component* component;
    Group group;
    std::uint8_t order;
    MemberBudget budget;
    std::int64_t health_ns;
  };
  // The 100 Hz chain and the 1 Hz members: a fixed cost a run (each measured under 700
  // instructions a run on average, docs/reliability.md); the router per frame it routed.
  const MemberBudget light{1000000, 0, 0, 1000};
  const MemberBudget router{1000000, 0, 1500, 2000};
  // The pose propagator: 1,045 instructions a run on average (callgrind, a 6 s sitl vo drive;
  // a reset replays up to a second of wheel states), charged 2 µs.
  const MemberBudget propagate{1000000, 0, 0, 2000};
  const bool nav = config_.navigation.enabled;
  const Row rows[] = {
      // component          group        order  budget (ns, units, ns/unit)  health
      {&router_,            kFast,       0,     router,                      100000000},
      {&wheels_,            kFast,       1,     light,                       0},
      {&imu_,               kFast,       2,     light,                       0},
      {&drive_,             kFast,       3,     light,                       0},
      {&poses_,             kFast,       4,     light,                       0},
      {&estimator_,         kFast,       5,     light,                       0},
      {&regressor_,         kSlow,       0,     light,                       0},
      {&learning_,          kFast,       6,     light,                       100000000},
      {&ring_,              kSlow,       1,     light,                       0},
      {&map_,               kSlopes,     0,     config_.map_slopes,          0},
      {&perception_,        kPerception, 0,     config_.perception,          1000000000},
      {&index_,             kIndex,      0,     config_.index_work,          0},
      {&prediction_,        kPredict,    0,     config_.predict,             1000000000},
      {&health_,            kSlow,       2,     light,                       0},
      {&can_monitor_,       kFast,       7,     light,                       100000000},
      {config_.command_drive ? &drive_publisher_ : nullptr, kFast, 8, light, 0},
      {nav ? &planner_ : nullptr, kPlan,   0,     config_.navigation.plan,     0},
      {nav ? &follower_ : nullptr, kFast,  9,     light,                       0},
      {config_.pose_source != PoseSourceMode::Stream ? &vo_ : nullptr, kVo, 0, config_.vo, 1000000000},
      // After the PoseSource (same order, later row), before the follower.
      {nav && config_.navigation.propagate_pose ? &propagator_ : nullptr, kFast, 4, propagate, 0},
      // After SlipLearning (same order, later row), before the follower.
      {slip_check_flies() ? &slip_check_ : nullptr, kFast, 6, light, 100000000},
  };
  for (const Row& r : rows) {
    if (r.component == nullptr) continue;
    const Status s = topology_.add(*r.component);
    if (s != Status::Ok) return s;
  }
  Status s = topology_.init_all(arena_bytes_);
  // Rate groups from the same rows: each group's members by their order column.
  for (int g = 0; g < kGroups && s == Status::Ok; ++g) {
    for (std::uint8_t order = 0; order < 16 && s == Status::Ok; ++order) {
      for (const Row& r : rows) {
        if (r.component == nullptr || r.group != g || r.order != order) continue;
        s = groups_[g].add(*r.component, r.budget.budget_ns, r.budget.work_units, r.budget.ns_per_unit,
                           r.budget.fixed_ns);
      }
    }
  }
  // A classifier charged by its estimate (the texton model flown alone: a near patch is most of
  // a run, docs/reliability.md) also gets the odd ticks no other 5/10 Hz group uses: 1, 11, 13
  // and 17 mod 20 (slopes 3, predict 7, plan 9 and 19, the index's own 5 and 15; VO even).
  constexpr std::uint32_t kFreeOddTicks = (1u << 1) | (1u << 11) | (1u << 13) | (1u << 17);
  if (s == Status::Ok && index_.classifier_estimates_cost()) s = groups_[kIndex].also_on(20, kFreeOddTicks);
  for (int g = 0; g < kGroups && s == Status::Ok; ++g) {
    if (g == kPlan && !nav) continue;  // the planner's group exists only when it flies
    if (g == kVo && config_.pose_source == PoseSourceMode::Stream) continue;  // no member
    s = scheduler_.add_group(groups_[g]);
  }
  for (const Row& r : rows) {
    if (s == Status::Ok && r.component != nullptr && r.health_ns > 0) s = health_.watch(*r.component, r.health_ns);
  }
  return s;
}

Status FlightSystem::init(std::size_t arena_bytes) {
  // Wiring: frames to the drivers, topics to their readers.
  Status s = wheels_.attach(router_);
  if (s == Status::Ok) s = imu_.attach(router_);
  if (s == Status::Ok) s = drive_.attach(router_);
  if (s != Status::Ok) return s;
  estimator_.connect(wheels_.wheel_topic(), imu_.imu_topic(), drive_.command_topic(), poses_);
  learning_.connect(estimator_.measurements());
  // Navigation commands the drive: without the publisher its commands would go nowhere.
  if (config_.navigation.enabled && !config_.command_drive) return Status::InvalidArgument;
  follower_.connect(planner_.path());
  if (slip_check_flies()) {
    learning_.set_backed_output(true);
    slip_check_.connect(learning_.backed_steps());
    follower_.connect_slip_check(slip_check_.state());
    planner_.connect_slip_check(slip_check_.hazards());
  }
  drive_publisher_.connect(config_.navigation.enabled ? follower_.commands() : drive_requests_);
  if (config_.pose_source != PoseSourceMode::Stream) {
    vo_.connect(poses_, *this);
    learning_.set_backing(&vo_, config_.max_step_slip_sigma_pct);
  }
  // A patch never splits across runs: the index's work budget must hold the largest one.
  const std::uint64_t largest_patch = static_cast<std::uint64_t>(config_.index.patch_max_px) *
                                          static_cast<std::uint64_t>(config_.index.patch_max_px) +
                                      config_.index.patch_fixed_cost_units;
  if (config_.index_work.work_units != 0 && largest_patch > config_.index_work.work_units) {
    return Status::InvalidArgument;
  }
  arena_bytes_ = arena_bytes;
  s = build_topology();
  scheduler_.set_event_log(&events_);
  return s;
}

Status FlightSystem::on_stereo_pair(std::int64_t stamp_ns, const ConstImageU8& left, const ConstImageU8& right) {
  if (config_.pose_source != PoseSourceMode::Stream) {
    vo_.offer(stamp_ns, left, right);  // posed by the VoStage, then on_posed_pair()
    return Status::Ok;
  }
  poses_.drain();
  Pose3 pose;
  if (!poses_.pose_at(stamp_ns, pose)) {
    ++pairs_without_pose_;
    events_.emit(clock_.now_ns(), Severity::Warning, poses_.id(), poses_.event_id(pose_event::kPairWithoutPose), stamp_ns);
    return Status::Stale;
  }
  return on_posed_pair(pose, left, right);
}

Status FlightSystem::on_posed_pair(const Pose3& rover_pose, const ConstImageU8& left, const ConstImageU8& right) {
  const std::int64_t stamp_ns = rover_pose.stamp_ns;
  ImageMeta meta;
  meta.stamp_ns = stamp_ns;
  meta.rover_pose = rover_pose;
  if (right.data == nullptr) {  // a dropped right image: no stereo, nothing for the map
    ++pairs_rejected_;
    events_.emit(clock_.now_ns(), Severity::Warning, ring_.id(), ring_.event_id(image_ring_event::kPairRejected), stamp_ns,
                 static_cast<std::int64_t>(Status::BadData));
    estimator_.frame_boundary(stamp_ns);
    return Status::BadData;
  }
  meta.camera_pose = meta.rover_pose.compose(config_.rover_from_left);
  meta.camera = config_.camera;
  meta.camera_id = 0;
  Status s = ring_.write(left, meta);
  if (s == Status::Ok) {
    meta.camera_id = 1;
    Pose3 right_in_left;  // rectified right camera: the left one shifted by the baseline along x
    right_in_left.t = Eigen::Vector3d(config_.baseline_m, 0.0, 0.0);
    meta.camera_pose = meta.camera_pose.compose(right_in_left);
    s = ring_.write(right, meta);
  }
  if (s != Status::Ok) {
    ++pairs_rejected_;
    events_.emit(clock_.now_ns(), Severity::Warning, ring_.id(), ring_.event_id(image_ring_event::kPairRejected), stamp_ns,
                 static_cast<std::int64_t>(s));
    return s;
  }
  estimator_.frame_boundary(stamp_ns);
  return Status::Ok;
}

}  // namespace slipnav
