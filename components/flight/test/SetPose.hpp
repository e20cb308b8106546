#pragma once
// Tests: a PoseHistory whose only pose is the one the test sets (pose at any stamp: that pose).
#include "components/interfaces/PoseHistory.hpp"

namespace slipnav::testing_support {

class SetPose final : public PoseHistory {
 public:
  bool has_pose() const override { return true; }
  const Pose3& latest() const override { return pose; }
  bool pose_at(std::int64_t, Pose3& out) const override {
    out = pose;
    return true;
  }
  Pose3 pose;
};

}  // namespace slipnav::testing_support
