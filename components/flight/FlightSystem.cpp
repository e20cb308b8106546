#include "components/flight/FlightSystem.hpp"

namespace slipnav {

namespace event_code {
constexpr std::uint16_t kPairWithoutPose = 0x0E21;  // args: stamp_ns
constexpr std::uint16_t kPairRejected = 0x0E22;     // args: stamp_ns, status
}  // namespace event_code

namespace {
PerceptionConfig perception_config(const FlightConfig& c, const StereoPipelineConfig& stereo) {
  PerceptionConfig p;
  p.stereo = stereo;
  p.calibration = c.calibration;
  p.width = c.image_width;
  p.height = c.image_height;
  return p;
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
      learning_(estimator_, associator_, wheels_, imu_, drive_, poses_, &slip_model_, config.associator),
      ring_(config.ring),
      map_(config.map),
      index_(map_, ring_, classifier, config.index),
      perception_(ring_, map_, index_, imu_, perception_config(config, stereo_config(config))),
      prediction_(map_, index_, poses_, slip_model_, associator_, config.prediction) {
  slip_model_.set_frozen(!config.learning);
}

Status FlightSystem::init(std::size_t arena_bytes) {
  Status s = wheels_.attach(router_);
  if (s == Status::Ok) s = imu_.attach(router_);
  if (s == Status::Ok) s = drive_.attach(router_);
  if (s != Status::Ok) return s;
  // Init order matters: the map before the index and the predictor (they size from it).
  Component* order[] = {&router_, &wheels_, &imu_,        &drive_,      &poses_,  &estimator_, &regressor_, &learning_,
                        &ring_,   &map_,    &perception_, &index_,      &prediction_, &health_};
  for (Component* c : order) {
    s = topology_.add(*c);
    if (s != Status::Ok) return s;
  }
  // A patch never splits across runs: the index's work budget must hold the largest one.
  const std::uint64_t largest_patch = static_cast<std::uint64_t>(config_.index.patch_max_px) *
                                          static_cast<std::uint64_t>(config_.index.patch_max_px) +
                                      config_.index.patch_fixed_cost_units;
  if (config_.index_work.work_units != 0 && largest_patch > config_.index_work.work_units) {
    return Status::InvalidArgument;
  }
  s = topology_.init_all(arena_bytes);
  if (s != Status::Ok) return s;

  auto add = [](RateGroup& g, Component& c, const MemberBudget& b) { return g.add(c, b.budget_ns, b.work_units, b.ns_per_unit); };
  const MemberBudget light{1000000, 0, 0};
  Component* fast_members[] = {&router_, &wheels_, &imu_, &drive_, &poses_, &estimator_, &learning_};
  if (s == Status::Ok) s = add(slow_, regressor_, light);
  for (Component* c : fast_members) {
    s = add(fast_, *c, light);
    if (s != Status::Ok) return s;
  }
  if (s == Status::Ok) s = add(perception_group_, perception_, config_.perception);
  if (s == Status::Ok) s = add(slopes_group_, map_, config_.map_slopes);
  if (s == Status::Ok) s = add(index_group_, index_, config_.index_work);
  if (s == Status::Ok) s = add(predict_group_, prediction_, config_.predict);
  if (s == Status::Ok) s = add(slow_, ring_, light);
  if (s == Status::Ok) s = add(slow_, health_, light);
  if (s != Status::Ok) return s;
  RateGroup* groups[] = {&fast_, &perception_group_, &slopes_group_, &index_group_, &predict_group_, &slow_};
  for (RateGroup* g : groups) {
    s = scheduler_.add_group(*g);
    if (s != Status::Ok) return s;
  }
  scheduler_.set_event_log(&events_);
  // Health: the 100 Hz chain must run every tick; the 5 Hz stages at least every second.
  s = health_.watch(router_, 100000000);
  if (s == Status::Ok) s = health_.watch(learning_, 100000000);
  if (s == Status::Ok) s = health_.watch(perception_, 1000000000);
  if (s == Status::Ok) s = health_.watch(prediction_, 1000000000);
  return s;
}

Status FlightSystem::on_stereo_pair(std::int64_t stamp_ns, const ConstImageU8& left, const ConstImageU8& right) {
  poses_.drain();
  ImageMeta meta;
  meta.stamp_ns = stamp_ns;
  if (!poses_.pose_at(stamp_ns, meta.rover_pose)) {
    ++pairs_without_pose_;
    events_.emit(clock_.now_ns(), Severity::Warning, poses_.id(), event_code::kPairWithoutPose, stamp_ns);
    return Status::Stale;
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
    events_.emit(clock_.now_ns(), Severity::Warning, ring_.id(), event_code::kPairRejected, stamp_ns,
                 static_cast<std::int64_t>(s));
    return s;
  }
  learning_.frame_boundary(stamp_ns);
  return Status::Ok;
}

}  // namespace slipnav
