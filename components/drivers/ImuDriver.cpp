#include "components/drivers/ImuDriver.hpp"

#include <cmath>

#include "components/drivers/DriverEvents.hpp"

namespace slipnav {

EventTable ImuDriver::event_table() const { return driver_event::events(); }

namespace ev = driver_event;
using rover_can::ImuStatus;

namespace {
bool usable(ImuStatus s) { return s == ImuStatus::Ok || s == ImuStatus::OverTemperature; }
constexpr std::uint32_t kPartId[3] = {rover_can::can_id::kImuAccel, rover_can::can_id::kImuGyro,
                                      rover_can::can_id::kImuGravity};
}  // namespace

ImuDriver::ImuDriver(const ImuConfig& config, const char* name) : Component(name), config_(config) {}

Status ImuDriver::on_init(const InitContext&) {
  if (config_.timeout_ns <= 0 || !(config_.gravity_norm_tolerance > 0) || config_.gravity_norm_tolerance >= 1) {
    return Status::InvalidArgument;
  }
  ch_pitch_ = add_channel("pitch", "rad");
  ch_roll_ = add_channel("roll", "rad");
  return Status::Ok;
}

Status ImuDriver::attach(CanRouter& router) {
  for (std::uint32_t id : kPartId) {
    const Status s = router.add_route(id, 0x7FF, *this);
    if (s != Status::Ok) return s;
  }
  return Status::Ok;
}

Status ImuDriver::on_frame(const CanFrame& frame) {
  if (!initialized()) return Status::NotInitialized;
  Status s = Status::BadData;
  if (frame.id == rover_can::can_id::kImuAccel) {
    rover_can::ImuAccelMsg m;
    s = rover_can::decode_imu_accel(frame, m);
    if (s == Status::Ok) {
      s = accept(0, frame, m.counter, m.status);
      if (s == Status::Ok) {
        for (int i = 0; i < 3; ++i) parts_[0].v[i] = m.accel_mps2[i];
      }
    }
  } else if (frame.id == rover_can::can_id::kImuGyro) {
    rover_can::ImuGyroMsg m;
    s = rover_can::decode_imu_gyro(frame, m);
    if (s == Status::Ok) {
      s = accept(1, frame, m.counter, m.status);
      if (s == Status::Ok) {
        for (int i = 0; i < 3; ++i) parts_[1].v[i] = m.gyro_rad_s[i];
      }
    }
  } else if (frame.id == rover_can::can_id::kImuGravity) {
    rover_can::ImuGravityMsg m;
    s = rover_can::decode_imu_gravity(frame, m);
    if (s == Status::Ok) {
      s = accept(2, frame, m.counter, m.status);
      if (s == Status::Ok) {
        for (int i = 0; i < 3; ++i) parts_[2].v[i] = m.gravity_dir[i];
        parts_[2].temperature_c = m.temperature_c;
      }
    }
  }
  if (s == Status::BadData || s == Status::ChecksumMismatch) ++counters_.malformed;
  if (s == Status::Ok) try_complete();
  return s;
}

// Counter and time checks for one part; on Ok the part is claimed for `counter` (values follow).
Status ImuDriver::accept(int part, const CanFrame& frame, std::uint8_t counter, ImuStatus status) {
  Part& p = parts_[part];
  if (p.seen && frame.stamp_ns < p.stamp_ns) {
    ++counters_.time_backwards;
    emit(Severity::Warning, ev::kTimeBackwards, frame.id, frame.stamp_ns, p.stamp_ns);
    return Status::InvalidArgument;
  }
  if (p.seen && !stale_) {
    const std::uint8_t step = rover_can::counter_step(p.counter, counter);
    if (step == 0) {
      ++counters_.repeats;
      emit(Severity::Info, ev::kCounterRepeat, frame.id, counter);
      return Status::Stale;
    }
    if (step > 1) {
      counters_.lost += static_cast<std::uint64_t>(step - 1);
      emit(Severity::Warning, ev::kCounterJump, frame.id, (p.counter + 1) & 0x0F, counter, step - 1);
    }
  }
  // A frame of a newer sample abandons the sample being assembled.
  if (pending_ && counter != pending_counter_) {
    ++counters_.incomplete;
    emit(Severity::Info, ev::kImuIncomplete, pending_counter_);
    for (Part& q : parts_) q.have = false;
    pending_ = false;
  }
  pending_ = true;
  pending_counter_ = counter;
  p.seen = true;
  p.have = true;
  p.counter = counter;
  p.stamp_ns = frame.stamp_ns;
  p.status = status;
  ++counters_.frames;
  return Status::Ok;
}

void ImuDriver::try_complete() {
  for (const Part& p : parts_) {
    if (!p.have) return;
  }
  pending_ = false;
  for (Part& p : parts_) p.have = false;
  const double* g = parts_[2].v;
  const double norm = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  if (!(std::fabs(norm - 1.0) <= config_.gravity_norm_tolerance)) {
    ++counters_.implausible;
    emit(Severity::Warning, ev::kImuImplausible, pending_counter_, static_cast<std::int64_t>(norm * 1e6));
    sample_.valid = false;  // the previous sample is kept for inspection but no longer valid
    return;
  }
  // The worst of the three frames' statuses.
  ImuStatus st = ImuStatus::Ok;
  for (const Part& p : parts_) {
    if (!usable(p.status)) {
      st = p.status;
      break;
    }
    if (p.status != ImuStatus::Ok) st = p.status;
  }
  if (st != status_) {
    emit(usable(st) ? Severity::Warning : Severity::Error, ev::kDeviceStatus, kPartId[0],
         static_cast<std::int64_t>(st), static_cast<std::int64_t>(status_));
    status_ = st;
  }
  std::int64_t stamp = parts_[0].stamp_ns;
  for (const Part& p : parts_) stamp = p.stamp_ns > stamp ? p.stamp_ns : stamp;
  ImuSample s;
  s.stamp_ns = stamp;
  for (int i = 0; i < 3; ++i) {
    s.accel_mps2[i] = parts_[0].v[i];
    s.gyro_rad_s[i] = parts_[1].v[i];
    s.gravity_dir[i] = g[i] / norm;
  }
  const double* u = s.gravity_dir;
  s.pitch_rad = std::atan2(-u[0], std::sqrt(u[1] * u[1] + u[2] * u[2]));
  s.roll_rad = std::atan2(-u[1], -u[2]);
  s.temperature_c = parts_[2].temperature_c;
  s.valid = usable(st);
  if (stale_) {
    emit(Severity::Info, ev::kRecovered, kPartId[0], stamp - last_sample_ns_);
    stale_ = false;
  }
  sample_ = s;
  ever_ = true;
  last_sample_ns_ = stamp;
  ++counters_.samples;
}

void ImuDriver::on_step(const CycleContext& ctx) {
  if (ever_ && ctx.now_ns - last_sample_ns_ > config_.timeout_ns) {
    if (!stale_) {
      stale_ = true;
      ++counters_.stale_events;
      emit(Severity::Warning, ev::kStale, kPartId[0], ctx.now_ns - last_sample_ns_);
    }
    sample_.valid = false;
  }
  if (!ever_) sample_.valid = false;
  publish(ch_pitch_, sample_.pitch_rad);
  publish(ch_roll_, sample_.roll_rad);
  imu_topic_.publish(sample_, ctx.now_ns);
}

}  // namespace slipnav
