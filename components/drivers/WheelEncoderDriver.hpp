#pragma once
// WheelEncoderDriver: wheel-encoder frames -> unwrapped wheel angles and angular velocities
// (WheelState), for both rover models: the six rocker-bogie wheel nodes (0x200+i, 24-bit ticks)
// or the differential-drive controller (0x210+i, 32-bit ticks); plus the rocker/bogie angles
// (0x220) on the rocker-bogie rover.
// Inputs: frames from CanRouter (on_frame, synchronous), the cycle time (step).
// Per wheel: the tick count is unwrapped with modular arithmetic (a wrap of the counter is a small
// step, not a jump), angle = unwrapped ticks * 2 pi / ticks_per_rev, starting from the first
// frame's count. Rate = tick difference over the last rate_window frames divided by their stamp
// difference (the node's own SPEED signal until two frames are in), see reported_speed_rad_s().
// Rolling counter: +1 accepted; a jump of k counts k-1 lost frames (event) and the frame is used
// (ticks are absolute, no motion is lost); a repeat is discarded (event). Bad checksum, wrong
// length or out-of-range values are rejected by the codec (BadData/ChecksumMismatch, counted).
// A tick step beyond max_wheel_rate is an encoder glitch: the frame is rejected; if the next
// frame agrees with the old baseline it was a one-off, if it agrees with the rejected frame the
// count really jumped and the wheel continues from there (the one interval is lost). Until that
// next frame the wheel is reported invalid. Staleness: in step(), a wheel with no accepted frame for
// timeout_ns (or a fault status) is flagged valid=false - the last angle is kept but never
// reported as valid - with an event on each transition.
// Outputs: state() (WheelState), per-wheel counters. No heap; O(1) per frame.
#include <cstdint>

#include "components/drivers/CanRouter.hpp"
#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/RoverState.hpp"
#include "platform/base/RingBuffer.hpp"
#include "platform/rover_can/RoverMessages.hpp"

namespace slipnav {

struct WheelEncoderConfig {
  RoverModel model;
  std::int64_t timeout_ns = 50000000;             // 5 periods of the 100 Hz encoder frames
  std::int64_t suspension_timeout_ns = 100000000;  // 5 periods of the 50 Hz suspension frame
  int rate_window = 5;                            // frames (<= kMaxRateWindow) for the tick-derived rate
  double max_wheel_rate_rad_s = 40.0;             // tick steps faster than this are glitches
};

struct WheelCounters {
  std::uint64_t frames = 0;       // accepted
  std::uint64_t lost = 0;         // from rolling-counter jumps
  std::uint64_t repeats = 0;
  std::uint64_t malformed = 0;    // wrong length / checksum / range
  std::uint64_t glitches = 0;     // implausible tick steps
  std::uint64_t time_backwards = 0;
  std::uint64_t stale_events = 0;
};

class WheelEncoderDriver final : public Component, public CanFrameSink {
 public:
  static constexpr int kMaxRateWindow = 16;
  explicit WheelEncoderDriver(const WheelEncoderConfig& config, const char* name = "wheel_encoders");

  // Adds this driver's routes (its model's wheel ids, and the suspension frame) to the router.
  Status attach(CanRouter& router);
  Status on_frame(const CanFrame& frame) override;

  const WheelState& state() const { return state_; }
  // The wheel state after each step (frames of the cycle decoded, staleness applied).
  const Topic<WheelState>& wheel_topic() const { return wheel_topic_; }
  const WheelCounters& counters(int wheel) const { return wheels_[clamp_wheel(wheel)].counters; }
  double reported_speed_rad_s(int wheel) const { return wheels_[clamp_wheel(wheel)].reported_speed; }
  double motor_current_a(int wheel) const { return wheels_[clamp_wheel(wheel)].current; }
  rover_can::WheelStatus device_status(int wheel) const { return wheels_[clamp_wheel(wheel)].status; }
  std::uint64_t suspension_frames() const { return suspension_frames_; }
  int wheel_count() const { return wheel_count_; }
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct Sample {
    std::int64_t stamp_ns = 0;
    std::int64_t ticks = 0;  // unwrapped
  };
  struct Wheel {
    bool have = false;        // a baseline exists
    bool ever = false;        // at least one frame accepted
    bool stale = false;       // flagged stale (edge detection)
    bool suspect = false;     // the last frame was an implausible step (rejected)
    std::uint32_t suspect_raw = 0;
    std::int64_t suspect_ns = 0;
    std::uint32_t last_raw = 0;
    std::uint8_t counter = 0;
    std::int64_t unwrapped = 0;
    std::int64_t last_ns = 0;
    double reported_speed = 0;
    double current = 0;
    rover_can::WheelStatus status = rover_can::WheelStatus::Ok;
    RingBuffer<Sample, kMaxRateWindow> window;
    WheelCounters counters;
  };
  static int clamp_wheel(int w) { return w < 0 ? 0 : (w >= kMaxWheels ? kMaxWheels - 1 : w); }
  Status wheel_frame(const CanFrame& frame);
  std::int64_t modular_delta(std::uint32_t now, std::uint32_t before) const;
  bool plausible(std::int64_t delta, std::int64_t dt_ns) const;
  Status suspension_frame(const CanFrame& frame);

  WheelEncoderConfig config_;
  int wheel_count_ = 0;
  std::int64_t tick_modulus_ = 0;  // 2^24 or 2^32
  Wheel wheels_[kMaxWheels];
  Topic<WheelState> wheel_topic_;
  WheelState state_;
  bool susp_have_ = false;
  bool susp_stale_ = false;
  std::uint8_t susp_counter_ = 0;
  std::int64_t susp_last_ns_ = 0;
  std::uint64_t suspension_frames_ = 0;
  ChannelId ch_valid_ = kInvalidChannel;
  ChannelId ch_lost_ = kInvalidChannel;
};

}  // namespace slipnav
