#include "components/flight/VoStage.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "components/flight/PoseSource.hpp"
#include "components/interfaces/GreyCopy.hpp"
#include "components/slip/Kinematics.hpp"

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {vo_event::kPairDropped, Severity::Warning, "vo.pair_dropped", {"stamp_ns"}},
    {vo_event::kVoFailed, Severity::Warning, "vo.failed", {"stamp_ns", "verdict", "inliers"}},
    {vo_event::kVoRejected, Severity::Warning, "vo.rejected", {"stamp_ns", "reject"}},
    {vo_event::kDeadReckoned, Severity::Info, "vo.dead_reckoned", {"stamp_ns", "sigma_mm"}},
    {vo_event::kNoWheels, Severity::Warning, "vo.no_wheels", {"stamp_ns"}},
};

// Units (~1000 instructions, as the engine's) of copying / converting n pixels.
std::uint32_t copy_units(std::size_t pixels) { return static_cast<std::uint32_t>(pixels * 4u / 1000u + 1u); }

// Work done is charged in full, even when it overdraws the cycle's budget.
void charge(WorkBudget& budget, std::uint32_t units) { budget.charge(units); }
}  // namespace

const char* to_string(PoseSourceMode m) {
  switch (m) {
    case PoseSourceMode::Stream: return "stream";
    case PoseSourceMode::Vo: return "vo";
    case PoseSourceMode::Wheel: return "wheel";
  }
  return "?";
}

bool parse_pose_source(const char* text, PoseSourceMode* out) {
  const PoseSourceMode modes[] = {PoseSourceMode::Stream, PoseSourceMode::Vo, PoseSourceMode::Wheel};
  for (PoseSourceMode m : modes) {
    if (text != nullptr && std::strcmp(text, to_string(m)) == 0) {
      *out = m;
      return true;
    }
  }
  return false;
}

EventTable VoStage::event_table() const { return slipnav::event_table(kEvents); }

void VoStage::connect(PoseSource& poses, PosedPairSink& sink) {
  poses_ = &poses;
  sink_ = &sink;
}

Status VoStage::on_init(const InitContext& ctx) {
  if (poses_ == nullptr || sink_ == nullptr || config_.width <= 0 || config_.height <= 0 ||
      (config_.channels != 1 && config_.channels != 3)) {
    return Status::InvalidArgument;
  }
  const std::size_t px = static_cast<std::size_t>(config_.width) * static_cast<std::size_t>(config_.height);
  const std::size_t bytes = px * static_cast<std::size_t>(config_.channels);
  for (Slot& s : slots_) {
    s.left = ctx.arena->take<std::uint8_t>(bytes);
    s.right = ctx.arena->take<std::uint8_t>(bytes);
    if (s.left == nullptr || s.right == nullptr) return Status::CapacityExceeded;
  }
  if (config_.mode == PoseSourceMode::Vo) {
    grey_[0] = ctx.arena->take<std::uint8_t>(px);
    grey_[1] = ctx.arena->take<std::uint8_t>(px);
    if (grey_[0] == nullptr || grey_[1] == nullptr) return Status::CapacityExceeded;
    if (config_.calibration != nullptr) {
      Status s = rectifier_.init(*ctx.arena, *config_.calibration);
      if (s != Status::Ok) return s;
      rect_[0] = ctx.arena->take<std::uint8_t>(px);
      rect_[1] = ctx.arena->take<std::uint8_t>(px);
      if (rect_[0] == nullptr || rect_[1] == nullptr) return Status::CapacityExceeded;
    }
    vo::VoConfig vc = config_.vo;
    vc.camera.width = config_.width;
    vc.camera.height = config_.height;
    const Status s = vo_.init(*ctx.arena, vc);
    if (s != Status::Ok) return s;
  }
  ch_sigma_ = add_channel("sigma_m", "m");
  ch_vo_ = add_channel("poses_vo", "count");
  ch_dr_ = add_channel("poses_dead_reckoned", "count");
  return Status::Ok;
}

void VoStage::offer(std::int64_t stamp_ns, const ConstImageU8& left, const ConstImageU8& right) {
  ++offered_;
  const bool right_ok = right.data != nullptr;
  if (!left.valid() || left.width != config_.width || left.height != config_.height ||
      left.channels != config_.channels ||
      (right_ok && (!right.valid() || right.width != left.width || right.height != left.height ||
                    right.channels != left.channels))) {
    // The VO would refuse it too (size_mismatch); without the pair nothing can be posed.
    ++bad_;
    emit(Severity::Warning, vo_event::kVoRejected, stamp_ns, static_cast<std::int64_t>(vo::Reject::SizeMismatch));
    return;
  }
  // A free slot, else the older waiting one (never the one in work) is replaced.
  int target = -1;
  for (int i = 0; i < 2 && target < 0; ++i) {
    if (i != current_ && !slots_[i].ready) target = i;
  }
  if (target < 0) {
    for (int i = 0; i < 2; ++i) {
      if (i == current_) continue;
      if (target < 0 || slots_[i].order < slots_[target].order) target = i;
    }
    ++dropped_;
    emit(Severity::Warning, vo_event::kPairDropped, slots_[target].stamp_ns);
  }
  Slot& s = slots_[target];
  const std::size_t row = static_cast<std::size_t>(left.width) * static_cast<std::size_t>(left.channels);
  for (std::int32_t y = 0; y < left.height; ++y) {
    std::memcpy(s.left + static_cast<std::size_t>(y) * row, left.row(y), row);
    if (right_ok) std::memcpy(s.right + static_cast<std::size_t>(y) * row, right.row(y), row);
  }
  s.stamp_ns = stamp_ns;
  s.has_right = right_ok;
  s.ready = true;
  s.order = ++order_;
}

ConstImageU8 VoStage::view(const std::uint8_t* px, bool right) const {
  if (right && current_ >= 0 && !slots_[current_].has_right) return ConstImageU8{};
  return ConstImageU8(px, config_.width, config_.height, config_.width * config_.channels, config_.channels);
}

void VoStage::take_inputs() {
  const WheelState& w = wheels_.get();
  if (w.stamp_ns > last_wheel_ns_) {
    last_wheel_ns_ = w.stamp_ns;
    wheel_history_.push(w);
  }
}

bool VoStage::wheels_at(std::int64_t stamp_ns, WheelState& out) const {
  const std::size_t n = wheel_history_.size();
  if (n > 0 && wheel_history_.newest().stamp_ns == stamp_ns) {
    out = wheel_history_.newest();
    return true;
  }
  for (std::size_t i = n; i-- > 1;) {
    const WheelState& b = wheel_history_[i];
    const WheelState& a = wheel_history_[i - 1];
    if (a.stamp_ns > stamp_ns || b.stamp_ns < stamp_ns) continue;
    out = interpolate_wheels(a, b, stamp_ns);
    return true;
  }
  return false;
}

// Starts the oldest waiting pair: grey (rectified) copies and the engine's input checks.
bool VoStage::start_next(WorkBudget& budget) {
  int pick = -1;
  for (int i = 0; i < 2; ++i) {
    if (slots_[i].ready && (pick < 0 || slots_[i].order < slots_[pick].order)) pick = i;
  }
  if (pick < 0) return false;
  current_ = pick;
  slots_[pick].ready = false;
  vo_running_ = false;
  vo_done_ = false;
  if (config_.mode != PoseSourceMode::Vo) return true;
  const std::size_t px = static_cast<std::size_t>(config_.width) * static_cast<std::size_t>(config_.height);
  charge(budget, 2u * copy_units(px));
  const Slot& s = slots_[pick];
  (void)grey_copy(view(s.left, false), grey_[0]);
  const bool has_right = s.has_right && grey_copy(view(s.right, false), grey_[1]);
  ConstImageU8 l(grey_[0], config_.width, config_.height, config_.width, 1);
  ConstImageU8 r = has_right ? ConstImageU8(grey_[1], config_.width, config_.height, config_.width, 1) : ConstImageU8{};
  if (config_.calibration != nullptr) {
    ImageU8 out_l, out_r;
    out_l.data = rect_[0];
    out_r.data = rect_[1];
    for (ImageU8* o : {&out_l, &out_r}) {
      o->width = o->stride = config_.width;
      o->height = config_.height;
      o->channels = 1;
    }
    charge(budget, 2u * copy_units(px) * 4u);
    const bool ok = rectifier_.rectify(0, l, out_l) == Status::Ok &&
                    (!has_right || rectifier_.rectify(1, r, out_r) == Status::Ok);
    l = ok ? ConstImageU8(out_l) : ConstImageU8{};
    if (has_right) r = ConstImageU8(out_r);
  }
  vo_running_ = vo_.begin(l, r, s.stamp_ns) == vo::FrameStatus::Ok;
  vo_done_ = !vo_running_;  // refused: the answer (Rejected) is there already
  return true;
}

void VoStage::level_with_imu(Pose3& pose) const {
  const ImuSample& imu = imu_.get();
  if (!imu.valid || pose.stamp_ns - imu.stamp_ns > config_.imu_max_age_ns ||
      imu.stamp_ns - pose.stamp_ns > config_.imu_max_age_ns || !std::isfinite(imu.roll_rad) ||
      !std::isfinite(imu.pitch_rad)) {
    return;  // keep the attitude the VO (or the last pose) gives
  }
  // Rover x forward, z up: pitch > 0 nose up is a negative rotation about y.
  pose.q = Eigen::AngleAxisd(pose.yaw_rad(), Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(-imu.pitch_rad, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(imu.roll_rad, Eigen::Vector3d::UnitX());
}

Pose3 VoStage::dead_reckon(const WheelState& wheels, bool have_wheels) const {
  Pose3 p = last_pose_;
  PlanarMotion m;
  if (have_wheels && last_wheels_ok_ &&
      predict_wheel_motion(config_.rover, last_wheels_, wheels, true, m) == Status::Ok) {
    // The planar motion in the levelled frame of the last pose (heading only).
    const double yaw = last_pose_.yaw_rad();
    const double c = std::cos(yaw), s = std::sin(yaw);
    p.t.x() += c * m.dx_m - s * m.dy_m;
    p.t.y() += s * m.dx_m + c * m.dy_m;
    p.q = Eigen::AngleAxisd(m.dyaw_rad, Eigen::Vector3d::UnitZ()) * last_pose_.q;
  }
  return p;
}

void VoStage::finish(WorkBudget& budget) {
  const Slot& s = slots_[current_];
  WheelState w;
  const bool have_wheels = wheels_at(s.stamp_ns, w);
  const vo::VoOutput* out = config_.mode == PoseSourceMode::Vo ? &vo_.output() : nullptr;
  Pose3 pose;
  bool from_vo = false;
  double moved_m = 0.0;
  if (!have_last_) {
    pose = have_start_ ? start_ : Pose3{};
  } else {
    pose = dead_reckon(w, have_wheels);
    moved_m = (pose.t - last_pose_.t).norm();
  }
  pose.stamp_ns = s.stamp_ns;
  if (out != nullptr && out->pose_valid()) {
    from_vo = true;
    if (!have_segment_ || out->segment != segment_ || out->status == vo::FrameStatus::FirstFrame) {
      // A new VO segment begins at the pose the rover has now (start or dead reckoned).
      segment_ = out->segment;
      have_segment_ = true;
      chain_var_m2_ = 0.0;
      anchor_rover_ = pose;
      anchor_r_cam_ = out->r_world_cam;
      anchor_t_cam_ = out->t_world_cam;
    } else {
      // world <- rover = anchor * (rover <- cam) * (cam_anchor <- cam_now) * (cam <- rover).
      const Eigen::Matrix3d r_rc = config_.rover_from_left.q.toRotationMatrix();
      const Eigen::Vector3d& t_rc = config_.rover_from_left.t;
      const Eigen::Matrix3d r_rel = anchor_r_cam_.transpose() * out->r_world_cam;
      const Eigen::Vector3d t_rel = anchor_r_cam_.transpose() * (out->t_world_cam - anchor_t_cam_);
      // (rover <- cam) * rel * (cam <- rover): rotation r_rc r_rel r_rc^T, translation
      // r_rc (t_rel - r_rel r_rc^T t_rc) + t_rc.
      const Eigen::Matrix3d r_mot = r_rc * r_rel * r_rc.transpose();
      const Eigen::Vector3d t_mot = r_rc * (t_rel - r_rel * (r_rc.transpose() * t_rc)) + t_rc;
      const Eigen::Matrix3d r_anchor = anchor_rover_.q.toRotationMatrix();
      const Eigen::Vector3d t_new = r_anchor * t_mot + anchor_rover_.t;
      const Eigen::Quaterniond q_new(r_anchor * r_mot);
      if (have_last_) moved_m = (t_new - last_pose_.t).norm();
      pose.t = t_new;
      pose.q = q_new.normalized();
    }
  } else if (out != nullptr) {
    if (out->status == vo::FrameStatus::Rejected) {
      emit(Severity::Warning, vo_event::kVoRejected, s.stamp_ns, static_cast<std::int64_t>(out->reject));
    } else {
      emit(Severity::Warning, vo_event::kVoFailed, s.stamp_ns, static_cast<std::int64_t>(out->verdict), out->inliers);
    }
  }
  if (have_last_ && !have_wheels && !from_vo) emit(Severity::Warning, vo_event::kNoWheels, s.stamp_ns);
  level_with_imu(pose);
  sigma_m_ += moved_m * (from_vo ? config_.vo_sigma_per_m : config_.dead_reckon_sigma_per_m);
  if (from_vo) {
    ++poses_vo_;
  } else {
    ++poses_dr_;
    if (have_last_) emit(Severity::Info, vo_event::kDeadReckoned, s.stamp_ns, static_cast<std::int64_t>(sigma_m_ * 1000.0));
  }
  Frame f;
  f.stamp_ns = s.stamp_ns;
  f.vo = from_vo;
  f.segment = segment_;
  if (from_vo) place_in_chain(*out, f);
  frames_.push(f);
  last_pose_ = pose;
  last_wheels_ = w;
  last_wheels_ok_ = have_wheels;
  have_last_ = true;
  (void)poses_->push(pose);  // a full queue is counted by the PoseSource
  (void)pose_records_.publish(pose);  // a full channel is counted there
  poses_->drain();           // the pose must be in the history before the pair is written
  charge(budget, copy_units(static_cast<std::size_t>(config_.width) * static_cast<std::size_t>(config_.height) *
                            static_cast<std::size_t>(config_.channels)));
  (void)sink_->on_posed_pair(pose, view(s.left, false), view(s.right, true));  // refusals counted there
  current_ = -1;
  publish(ch_sigma_, sigma_m_);
  publish(ch_vo_, static_cast<double>(poses_vo_));
  publish(ch_dr_, static_cast<double>(poses_dr_));
}

void VoStage::on_step(const CycleContext& ctx) {
  take_inputs();
  WorkBudget unlimited(0);
  WorkBudget& budget = ctx.budget != nullptr ? *ctx.budget : unlimited;
  // Bounded: at most two frames finish a cycle.
  for (int k = 0; k < 2; ++k) {
    if (current_ < 0 && !start_next(budget)) return;
    if (vo_running_ && !vo_done_) {
      if (!vo_.run_slice(budget)) return;
      vo_done_ = true;
    }
    // The pose needs the wheel state at the stamp (dead reckoning), unless that is too late.
    const std::int64_t stamp = slots_[current_].stamp_ns;
    if (last_wheel_ns_ < stamp && ctx.now_ns - stamp < config_.wheel_wait_ns) return;
    finish(budget);
  }
}

void VoStage::place_in_chain(const vo::VoOutput& out, Frame& f) {
  // A new segment's first frame is its origin; a keyframe's motion against the previous keyframe
  // becomes a link of the chain (the frames after it are measured against it).
  if (out.status == vo::FrameStatus::FirstFrame) return;
  const double var_m2 = out.covariance.block<3, 3>(3, 3).trace();
  if (!std::isfinite(var_m2) || var_m2 < 0.0) {
    f.own_var_m2 = std::numeric_limits<double>::infinity();  // the loosest step: any limit refuses it
    return;
  }
  if (out.keyframe) {
    chain_var_m2_ += var_m2;
    f.chain_var_m2 = chain_var_m2_;
  } else {
    f.chain_var_m2 = chain_var_m2_;
    f.own_var_m2 = var_m2;
  }
}

bool VoStage::find_backed(std::int64_t start_ns, std::int64_t end_ns, const Frame** a, const Frame** b) const {
  *a = nullptr;
  *b = nullptr;
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    if (frames_[i].stamp_ns == start_ns) *a = &frames_[i];
    if (frames_[i].stamp_ns == end_ns) *b = &frames_[i];
  }
  return *a != nullptr && *b != nullptr && (*a)->vo && (*b)->vo && (*a)->segment == (*b)->segment;
}

double VoStage::step_sigma_m(std::int64_t start_ns, std::int64_t end_ns) const {
  const Frame* a = nullptr;
  const Frame* b = nullptr;
  if (!find_backed(start_ns, end_ns, &a, &b)) return -1.0;
  const double var_m2 = a->own_var_m2 + b->own_var_m2 + std::fabs(b->chain_var_m2 - a->chain_var_m2);
  return std::sqrt(var_m2);
}

}  // namespace slipnav
