#include "components/flight/PoseSource.hpp"

#include <cmath>

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {pose_event::kOutOfOrder, Severity::Warning, "pose.out_of_order", {"stamp_ns", "newest_ns"}},
    {pose_event::kPairWithoutPose, Severity::Warning, "pose.pair_without_pose", {"stamp_ns"}},
};
}  // namespace

EventTable PoseSource::event_table() const { return slipnav::event_table(kEvents); }

Status PoseSource::on_init(const InitContext&) {
  ch_x_ = add_channel("x_m", "m");
  ch_y_ = add_channel("y_m", "m");
  ch_yaw_ = add_channel("yaw_rad", "rad");
  return Status::Ok;
}

void PoseSource::drain() {
  Pose3 p;
  // Bounded by the queue's capacity.
  for (std::size_t i = 0; i < kQueue && queue_.try_pop(p); ++i) {
    const bool finite = std::isfinite(p.t.x()) && std::isfinite(p.t.y()) && std::isfinite(p.t.z()) &&
                        std::isfinite(p.q.w()) && p.q.norm() > 0.5;
    if (!finite || (!history_.empty() && p.stamp_ns <= history_.newest().stamp_ns)) {
      ++rejected_;
      emit(Severity::Warning, pose_event::kOutOfOrder, p.stamp_ns,
           history_.empty() ? 0 : history_.newest().stamp_ns);
      continue;
    }
    p.q.normalize();
    history_.push(p);
    ++accepted_;
  }
}

void PoseSource::on_step(const CycleContext&) {
  drain();
  if (!history_.empty()) {
    const Pose3& p = history_.newest();
    if (p.stamp_ns != pose_topic_.stamp_ns()) pose_topic_.publish(p, p.stamp_ns);
    publish(ch_x_, p.t.x());
    publish(ch_y_, p.t.y());
    publish(ch_yaw_, p.yaw_rad());
  }
}

bool PoseSource::pose_at(std::int64_t stamp_ns, Pose3& out) const {
  const std::size_t n = history_.size();
  if (n == 0) return false;
  if (stamp_ns < history_[0].stamp_ns || stamp_ns > history_.newest().stamp_ns) return false;
  // Binary search for the first pose at or after stamp (history is strictly increasing).
  std::size_t lo = 0, hi = n - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (history_[mid].stamp_ns < stamp_ns) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  const Pose3& b = history_[lo];
  if (b.stamp_ns == stamp_ns || lo == 0) {
    out = b;
    return b.stamp_ns == stamp_ns;
  }
  const Pose3& a = history_[lo - 1];
  if (b.stamp_ns - a.stamp_ns > max_gap_ns_) return false;
  const double s = static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  out.stamp_ns = stamp_ns;
  out.t = a.t + s * (b.t - a.t);
  out.q = a.q.slerp(s, b.q);
  return true;
}

}  // namespace slipnav
