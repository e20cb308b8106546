#pragma once
// ImuDriver: the three IMU frames of one sample (0x300 acceleration, 0x301 angular rate, 0x302
// gravity direction + temperature, all with the same rolling counter) -> ImuSample in SI units,
// with roll and pitch from the gravity direction (used to level the elevation map):
//   pitch = atan2(-g_x, sqrt(g_y^2 + g_z^2))   (nose up > 0)
//   roll  = atan2(-g_y, -g_z)                  (left side up > 0, right-handed about x forward)
// A sample is published when its three frames have arrived; a newer counter on any frame before
// the others arrive abandons the older sample (counted, event). Checks: codec range checks
// (BadData), checksum, per-frame rolling counter (lost frames counted, repeats discarded),
// |gravity| within gravity_norm_tolerance of 1 (else the sample is rejected and the previous one
// flagged invalid until a good sample arrives), device status
// (Saturated / NotAligned / SelfTestFail make the sample invalid), time going backwards.
// Staleness: in step(), no complete sample for timeout_ns -> sample().valid = false (event).
// No heap; O(1) per frame.
#include <cstdint>

#include "components/drivers/CanRouter.hpp"
#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/RoverState.hpp"
#include "platform/rover_can/RoverMessages.hpp"

namespace slipnav {

struct ImuConfig {
  std::int64_t timeout_ns = 50000000;    // 5 sample periods at 100 Hz
  double gravity_norm_tolerance = 0.05;  // | |g| - 1 | above this: implausible
};

struct ImuCounters {
  std::uint64_t samples = 0;      // complete samples published
  std::uint64_t frames = 0;       // accepted frames
  std::uint64_t lost = 0;         // frames lost according to the rolling counters
  std::uint64_t repeats = 0;
  std::uint64_t malformed = 0;
  std::uint64_t incomplete = 0;   // samples abandoned before all three frames arrived
  std::uint64_t implausible = 0;  // gravity norm out of tolerance
  std::uint64_t time_backwards = 0;
  std::uint64_t stale_events = 0;
};

class ImuDriver final : public Component, public CanFrameSink {
 public:
  explicit ImuDriver(const ImuConfig& config = ImuConfig{}, const char* name = "imu");
  Status attach(CanRouter& router);
  Status on_frame(const CanFrame& frame) override;

  const ImuSample& sample() const { return sample_; }
  // The sample after each step (complete samples of the cycle, staleness applied).
  const Topic<ImuSample>& imu_topic() const { return imu_topic_; }
  const ImuCounters& counters() const { return counters_; }
  rover_can::ImuStatus device_status() const { return status_; }
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct Part {
    bool have = false;      // holds data for `counter`
    bool seen = false;      // any frame of this id so far (for counter continuity)
    std::uint8_t counter = 0;
    std::int64_t stamp_ns = 0;
    double v[3] = {0, 0, 0};
    double temperature_c = 0;
    rover_can::ImuStatus status = rover_can::ImuStatus::Ok;
  };
  Status accept(int part, const CanFrame& frame, std::uint8_t counter, rover_can::ImuStatus status);
  void try_complete();

  ImuConfig config_;
  Part parts_[3];
  bool pending_ = false;           // a sample is being assembled
  std::uint8_t pending_counter_ = 0;
  bool ever_ = false;
  bool stale_ = false;
  std::int64_t last_sample_ns_ = 0;
  rover_can::ImuStatus status_ = rover_can::ImuStatus::Ok;
  ImuSample sample_;
  Topic<ImuSample> imu_topic_;
  ImuCounters counters_;
  ChannelId ch_pitch_ = kInvalidChannel;
  ChannelId ch_roll_ = kInvalidChannel;
};

}  // namespace slipnav
