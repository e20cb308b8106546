#include "components/drivers/WheelEncoderDriver.hpp"

#include <cmath>

#include "components/drivers/DriverEvents.hpp"

namespace slipnav {

EventTable WheelEncoderDriver::event_table() const { return driver_event::events(); }

namespace ev = driver_event;
using rover_can::WheelStatus;

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;

bool usable(WheelStatus s) {
  return s == WheelStatus::Ok || s == WheelStatus::OverCurrent || s == WheelStatus::OverTemperature;
}
}  // namespace

WheelEncoderDriver::WheelEncoderDriver(const WheelEncoderConfig& config, const char* name)
    : Component(name), config_(config) {}

Status WheelEncoderDriver::on_init(const InitContext&) {
  const RoverModel& m = config_.model;
  if (m.ticks_per_rev == 0 || config_.timeout_ns <= 0 || config_.suspension_timeout_ns <= 0 ||
      config_.rate_window < 2 || config_.rate_window > kMaxRateWindow || !(config_.max_wheel_rate_rad_s > 0)) {
    return Status::InvalidArgument;
  }
  if (m.kind == RoverModel::Kind::RockerBogie6) {
    if (m.wheel_count != rover_can::kRb6Wheels) return Status::InvalidArgument;
    wheel_count_ = rover_can::kRb6Wheels;
    tick_modulus_ = static_cast<std::int64_t>(rover_can::kRb6TickModulus);
  } else {
    // The differential-drive controller reports one encoder per side (a 4-wheel skid-steer pairs them).
    if (m.wheel_count != 2 && m.wheel_count != 4) return Status::InvalidArgument;
    wheel_count_ = rover_can::kDdWheels;
    tick_modulus_ = std::int64_t{1} << 32;
  }
  ch_valid_ = add_channel("valid_wheels", "count");
  ch_lost_ = add_channel("lost_frames", "count");
  return Status::Ok;
}

Status WheelEncoderDriver::attach(CanRouter& router) {
  const RoverModel::Kind kind = config_.model.kind;
  const int n = kind == RoverModel::Kind::RockerBogie6 ? rover_can::kRb6Wheels : rover_can::kDdWheels;
  for (int w = 0; w < n; ++w) {
    const Status s = router.add_route(rover_can::wheel_encoder_id(kind, w), 0x7FF, *this);
    if (s != Status::Ok) return s;
  }
  if (kind == RoverModel::Kind::RockerBogie6) return router.add_route(rover_can::can_id::kSuspension, 0x7FF, *this);
  return Status::Ok;
}

Status WheelEncoderDriver::on_frame(const CanFrame& frame) {
  if (!initialized()) return Status::NotInitialized;
  if (!frame.extended && frame.id == rover_can::can_id::kSuspension &&
      config_.model.kind == RoverModel::Kind::RockerBogie6) {
    return suspension_frame(frame);
  }
  return wheel_frame(frame);
}

// Modular difference in [-modulus/2, modulus/2): a wrap of the free-running count is a small step.
std::int64_t WheelEncoderDriver::modular_delta(std::uint32_t now, std::uint32_t before) const {
  std::int64_t delta = (static_cast<std::int64_t>(now) - static_cast<std::int64_t>(before)) % tick_modulus_;
  if (delta < 0) delta += tick_modulus_;
  if (delta >= tick_modulus_ / 2) delta -= tick_modulus_;
  return delta;
}

// A tick step no faster than max_wheel_rate (with one frame period of slack for late stamps).
bool WheelEncoderDriver::plausible(std::int64_t delta, std::int64_t dt_ns) const {
  const double rev = static_cast<double>(delta < 0 ? -delta : delta) / static_cast<double>(config_.model.ticks_per_rev);
  return rev * kTwoPi <= config_.max_wheel_rate_rad_s * (static_cast<double>(dt_ns) * 1e-9 + 0.01);
}

Status WheelEncoderDriver::wheel_frame(const CanFrame& frame) {
  rover_can::WheelEncoderMsg msg;
  const Status s = rover_can::decode_wheel_encoder(frame, msg);
  if (s != Status::Ok) {
    // Attribute the fault to the wheel the id names, when it names one of ours.
    for (int w = 0; w < wheel_count_; ++w) {
      if (rover_can::wheel_encoder_id(config_.model.kind, w) == frame.id) ++wheels_[w].counters.malformed;
    }
    return s;
  }
  if (msg.kind != config_.model.kind || msg.wheel >= wheel_count_) return Status::Unsupported;
  Wheel& wh = wheels_[msg.wheel];
  const std::int64_t t = frame.stamp_ns;

  if (wh.ever && t < wh.last_ns) {
    ++wh.counters.time_backwards;
    emit(Severity::Warning, ev::kTimeBackwards, frame.id, t, wh.last_ns);
    return Status::InvalidArgument;
  }
  if (wh.have && !wh.stale) {
    const std::uint8_t step = rover_can::counter_step(wh.counter, msg.counter);
    if (step == 0) {
      ++wh.counters.repeats;
      emit(Severity::Info, ev::kCounterRepeat, frame.id, msg.counter);
      return Status::Stale;  // a repeated frame: discarded, never reused
    }
    if (step > 1) {
      wh.counters.lost += static_cast<std::uint64_t>(step - 1);
      emit(Severity::Warning, ev::kCounterJump, frame.id, (wh.counter + 1) & 0x0F, msg.counter, step - 1);
    }
  }

  if (wh.have) {
    std::int64_t delta = modular_delta(msg.ticks, wh.last_raw);
    if (!plausible(delta, t - wh.last_ns)) {
      const std::int64_t from_suspect = modular_delta(msg.ticks, wh.suspect_raw);
      if (wh.suspect && plausible(from_suspect, t - wh.suspect_ns)) {
        delta = from_suspect;  // the count really jumped at the suspect frame: continue from there
        wh.window.clear();
      } else {
        // One implausible step: reject it, keep the baseline; the next frame decides whether it was
        // a one-off (consistent with the baseline) or a real jump of the count (consistent with it).
        ++wh.counters.glitches;
        emit(Severity::Warning, ev::kTickJump, frame.id, delta, t - wh.last_ns);
        wh.suspect = true;
        wh.suspect_raw = msg.ticks;
        wh.suspect_ns = t;
        wh.counter = msg.counter;
        state_.valid[msg.wheel] = false;  // until a frame resolves the doubt
        return Status::BadData;
      }
    }
    wh.suspect = false;
    wh.unwrapped += delta;
  } else if (!wh.ever) {
    wh.unwrapped = static_cast<std::int64_t>(msg.ticks);  // angle starts at the first frame's count
  }
  if (wh.stale) {
    emit(Severity::Info, ev::kRecovered, frame.id, t - wh.last_ns);
    wh.stale = false;
    wh.window.clear();
  }
  wh.have = true;
  wh.ever = true;
  wh.last_raw = msg.ticks;
  wh.counter = msg.counter;
  wh.last_ns = t;
  wh.reported_speed = msg.speed_rad_s;
  wh.current = msg.motor_current_a;
  if (msg.status != wh.status) {
    emit(usable(msg.status) ? Severity::Warning : Severity::Error, ev::kDeviceStatus, frame.id,
         static_cast<std::int64_t>(msg.status), static_cast<std::int64_t>(wh.status));
    wh.status = msg.status;
  }
  wh.window.push(Sample{t, wh.unwrapped});
  ++wh.counters.frames;

  const double rad_per_tick = kTwoPi / static_cast<double>(config_.model.ticks_per_rev);
  state_.angle_rad[msg.wheel] = static_cast<double>(wh.unwrapped) * rad_per_tick;
  const std::size_t n = wh.window.size();
  const std::size_t span = n < static_cast<std::size_t>(config_.rate_window) ? n : static_cast<std::size_t>(config_.rate_window);
  if (span >= 2) {
    const Sample& a = wh.window[n - span];
    const Sample& b = wh.window[n - 1];
    const std::int64_t dt = b.stamp_ns - a.stamp_ns;
    state_.rate_rad_s[msg.wheel] =
        dt > 0 ? static_cast<double>(b.ticks - a.ticks) * rad_per_tick / (static_cast<double>(dt) * 1e-9)
               : msg.speed_rad_s;
  } else {
    state_.rate_rad_s[msg.wheel] = msg.speed_rad_s;
  }
  state_.valid[msg.wheel] = usable(wh.status);
  if (t > state_.stamp_ns) state_.stamp_ns = t;
  return Status::Ok;
}

Status WheelEncoderDriver::suspension_frame(const CanFrame& frame) {
  rover_can::SuspensionMsg msg;
  const Status s = rover_can::decode_suspension(frame, msg);
  if (s != Status::Ok) return s;
  if (susp_have_ && frame.stamp_ns < susp_last_ns_) {
    emit(Severity::Warning, ev::kTimeBackwards, frame.id, frame.stamp_ns, susp_last_ns_);
    return Status::InvalidArgument;
  }
  if (susp_have_ && !susp_stale_) {
    const std::uint8_t step = rover_can::counter_step(susp_counter_, msg.counter);
    if (step == 0) {
      emit(Severity::Info, ev::kCounterRepeat, frame.id, msg.counter);
      return Status::Stale;
    }
    if (step > 1) emit(Severity::Warning, ev::kCounterJump, frame.id, (susp_counter_ + 1) & 0x0F, msg.counter, step - 1);
  }
  if (susp_stale_) {
    emit(Severity::Info, ev::kRecovered, frame.id, frame.stamp_ns - susp_last_ns_);
    susp_stale_ = false;
  }
  susp_have_ = true;
  susp_counter_ = msg.counter;
  susp_last_ns_ = frame.stamp_ns;
  ++suspension_frames_;
  state_.rocker_rad = msg.rocker_rad;
  state_.bogie_left_rad = msg.bogie_left_rad;
  state_.bogie_right_rad = msg.bogie_right_rad;
  state_.suspension_valid = msg.status == rover_can::SuspensionStatus::Ok;
  return Status::Ok;
}

void WheelEncoderDriver::on_step(const CycleContext& ctx) {
  int valid = 0;
  std::uint64_t lost = 0;
  for (int w = 0; w < wheel_count_; ++w) {
    Wheel& wh = wheels_[w];
    lost += wh.counters.lost;
    const std::int64_t age = ctx.now_ns - wh.last_ns;
    if (!wh.ever) {
      state_.valid[w] = false;
      continue;
    }
    if (age > config_.timeout_ns) {
      if (!wh.stale) {
        wh.stale = true;
        ++wh.counters.stale_events;
        emit(Severity::Warning, ev::kStale, rover_can::wheel_encoder_id(config_.model.kind, w), age);
      }
      state_.valid[w] = false;
      state_.rate_rad_s[w] = 0;
    } else {
      state_.valid[w] = usable(wh.status) && !wh.suspect;
    }
    if (state_.valid[w]) ++valid;
  }
  for (int w = wheel_count_; w < kMaxWheels; ++w) state_.valid[w] = false;
  if (config_.model.kind == RoverModel::Kind::RockerBogie6) {
    if (susp_have_ && ctx.now_ns - susp_last_ns_ > config_.suspension_timeout_ns) {
      if (!susp_stale_) {
        susp_stale_ = true;
        emit(Severity::Warning, ev::kStale, rover_can::can_id::kSuspension, ctx.now_ns - susp_last_ns_);
      }
      state_.suspension_valid = false;
    }
    if (!susp_have_) state_.suspension_valid = false;
  } else {
    state_.suspension_valid = false;
  }
  publish(ch_valid_, valid);
  publish(ch_lost_, static_cast<double>(lost));
  wheel_topic_.publish(state_, ctx.now_ns);
}

}  // namespace slipnav
