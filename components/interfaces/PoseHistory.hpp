#pragma once
// PoseHistory: what a reader may ask of the rover's pose history (the PoseSource implements it):
// the newest pose and the pose interpolated at a past stamp. Readers hold this interface, the
// topology connects it, so no component depends on the concrete PoseSource.
#include <cstdint>

#include "components/interfaces/Pose.hpp"

namespace slipnav {

class PoseHistory {
 public:
  virtual ~PoseHistory() = default;
  virtual bool has_pose() const = 0;
  virtual const Pose3& latest() const = 0;  // only when has_pose()
  // The pose at stamp_ns, interpolated between the bracketing poses; false outside the history
  // or across a gap.
  virtual bool pose_at(std::int64_t stamp_ns, Pose3& out) const = 0;
};

// PoseBacking: whether the motion between two pose stamps was measured (visual odometry) rather
// than dead reckoned from the wheels, so that slip measured over it may be learned from.
class PoseBacking {
 public:
  virtual ~PoseBacking() = default;
  // The measurement's own 1-sigma translation uncertainty over the step (metres); < 0 when the
  // step is not backed.
  virtual double step_sigma_m(std::int64_t start_ns, std::int64_t end_ns) const = 0;
  bool backed(std::int64_t start_ns, std::int64_t end_ns) const { return step_sigma_m(start_ns, end_ns) >= 0.0; }
};

}  // namespace slipnav
