#pragma once
// PerceptionStage: turns each stereo pair in the ImageRing into map evidence (5 Hz group).
//   ring announcements → pair (left camera 0 + right camera 1, same stamp) → grey copies into
//   fixed buffers (the ring slots are pinned only for the copy) → StereoPipeline (rectify, SGM,
//   reproject into the levelled rover frame), sliced across cycles by the work budget →
//   ElevationMap (recentred on the rover, points mapped by the rover's yaw and position, fused in
//   slices of insert_points_per_tick) →
//   the terrain index's ViewSink port (add_view(left image)): the cells it sees now know where to cut their patch.
// Inputs: ImageRing (images with rover/camera poses), the IMU topic (gravity direction for levelling).
// A pair arriving while a frame is in work waits (one pending pair; an older pending pair is
// dropped and counted). Missing or stale gravity: levelled with the pose's attitude instead
// (degraded flag + event), never with a guess of level ground.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/image_ring/ImageRing.hpp"
#include "components/interfaces/RoverState.hpp"
#include "components/map/ElevationMap.hpp"
#include "components/interfaces/TerrainIndex.hpp"
#include "components/stereo/StereoPipeline.hpp"

namespace slipnav {

struct PerceptionConfig {
  StereoPipelineConfig stereo{};
  const StereoCalibration* calibration = nullptr;  // nullptr: images are rectified already
  std::int32_t width = 320;
  std::int32_t height = 240;
  // Points from pixels whose 7x7 neighbourhood has a grey-level standard deviation below this are
  // not trusted: on textureless areas (sky, shadow, saturated soil) the matcher's census costs
  // compare sensor noise and its disparities are random even after the uniqueness and
  // left-right checks. 0 disables the filter.
  float min_texture_std = 4.0f;
  // Map fusion of a finished frame is sliced too: at most this many points a tick, each charged
  // insert_ns_per_point on the simulated clock (≈ 190 instructions a point, timing probe).
  std::uint32_t insert_points_per_tick = 10000;
  std::int64_t insert_ns_per_point = 190;
};

namespace perception_event {
constexpr std::uint8_t kPairDropped = 0x01;    // args: stamp_ns
constexpr std::uint8_t kDegradedLevel = 0x02;  // args: stamp_ns
constexpr std::uint8_t kFrameFailed = 0x03;    // args: stamp_ns, status
}  // namespace perception_event

class PerceptionStage final : public Component {
 public:
  PerceptionStage(ImageRing& ring, ElevationMap& map, ViewSink& index, const Topic<ImuSample>& imu,
                  const PerceptionConfig& config)
      : Component("perception"), ring_(ring), map_(map), index_(index), imu_(imu), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

  std::uint64_t frames_started() const { return started_; }
  std::uint64_t frames_completed() const { return completed_; }
  std::uint64_t pairs_dropped() const { return dropped_; }
  std::uint64_t degraded_levelling() const { return degraded_; }
  std::uint64_t points_inserted() const { return points_; }
  std::uint64_t points_textureless() const { return points_textureless_; }
  std::int64_t last_frame_stamp_ns() const { return last_stamp_ns_; }
  const StereoPipeline& stereo() const { return stereo_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct Pair {
    ImageHandle left, right;
    std::int64_t stamp_ns = 0;
    bool ready = false;
  };
  void collect_announcements();
  bool start_frame(const Pair& pair);
  void finish_frame();
  void insert_slice();
  bool to_grey(const ImageView& view, std::uint8_t* dst);
  void build_texture_integrals();
  bool textured(std::int32_t u, std::int32_t v) const;

  ImageRing& ring_;
  ElevationMap& map_;
  ViewSink& index_;
  Subscription<ImuSample> imu_;
  PerceptionConfig config_;
  StereoPipeline stereo_;
  std::uint8_t* grey_[2] = {nullptr, nullptr};
  MapPoint* points_buf_ = nullptr;
  std::uint32_t* integral_ = nullptr;     // (w+1) x (h+1) sums of grey
  std::uint64_t* integral_sq_ = nullptr;  // and of grey squared
  std::uint64_t points_textureless_ = 0;
  std::size_t points_capacity_ = 0;
  ImageHandle pending_left_;
  std::int64_t pending_left_stamp_ = 0;
  Pair next_;
  Pair current_;
  ImageMeta current_meta_{};
  bool busy_ = false;
  bool inserting_ = false;
  std::size_t insert_n_ = 0, insert_next_ = 0;
  std::uint64_t started_ = 0, completed_ = 0, dropped_ = 0, degraded_ = 0, points_ = 0;
  std::int64_t last_stamp_ns_ = -1;
  ChannelId ch_frames_ = kInvalidChannel, ch_points_ = kInvalidChannel;
};

}  // namespace slipnav
