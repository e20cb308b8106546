#pragma once
// PoseSource: the rover's pose in the world from visual odometry (on the rover) or the stream's
// pose.txt (replay), for the slip estimator's step boundaries and the image metadata.
// I/O side: push() hands poses over through an SpscQueue (drops counted when full).
// Flight side: drain() (also run by step()) moves them into a time-ordered history; a pose whose
// stamp is not after the newest is rejected and counted (time going backwards never corrupts the
// history). pose_at(t) interpolates between the bracketing poses (linear position, slerp
// attitude) and refuses times outside the history or across gaps longer than max_gap_ns.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/SpscQueue.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/Pose.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "platform/base/RingBuffer.hpp"

namespace slipnav {

namespace pose_event {
constexpr std::uint8_t kOutOfOrder = 0x01;   // args: stamp_ns, newest_ns (or a non-finite pose)
constexpr std::uint8_t kPairWithoutPose = 0x02;  // args: stamp_ns (a stereo pair before any pose for it)
}  // namespace pose_event

class PoseSource final : public Component, public PoseHistory {
 public:
  static constexpr std::size_t kHistory = 512;
  static constexpr std::size_t kQueue = 256;

  explicit PoseSource(std::int64_t max_gap_ns = 1000000000) : Component("pose_source"), max_gap_ns_(max_gap_ns) {}
  // I/O side (one producer).
  bool push(const Pose3& pose) { return queue_.try_push(pose); }
  // Flight side.
  void drain();
  bool pose_at(std::int64_t stamp_ns, Pose3& out) const override;
  bool has_pose() const override { return !history_.empty(); }
  const Pose3& latest() const override { return history_.newest(); }
  // The newest accepted pose, published each step once there is one.
  const Topic<Pose3>& pose_topic() const { return pose_topic_; }
  std::uint64_t accepted() const { return accepted_; }
  std::uint64_t rejected_out_of_order() const { return rejected_; }
  std::uint64_t dropped() const { return queue_.dropped(); }
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  std::int64_t max_gap_ns_;
  SpscQueue<Pose3, kQueue> queue_;
  RingBuffer<Pose3, kHistory> history_;
  Topic<Pose3> pose_topic_;
  std::uint64_t accepted_ = 0, rejected_ = 0;
  ChannelId ch_x_ = kInvalidChannel, ch_y_ = kInvalidChannel, ch_yaw_ = kInvalidChannel;
};

}  // namespace slipnav
