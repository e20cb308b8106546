#include "components/drivers/DriveCommandPublisher.hpp"

#include <cmath>

#include "components/drivers/DriverEvents.hpp"
#include "platform/rover_can/RoverLayouts.hpp"

namespace slipnav {

EventTable DriveCommandPublisher::event_table() const { return driver_event::events(); }

namespace ev = driver_event;
namespace L = rover_can::layout;

DriveCommandPublisher::DriveCommandPublisher(CanBus& bus, const DrivePublisherConfig& config, const char* name)
    : Component(name), bus_(bus), config_(config) {}

Status DriveCommandPublisher::on_init(const InitContext&) {
  if (config_.command_divider == 0 || config_.heartbeat_divider == 0 || config_.command_timeout_ns <= 0 ||
      config_.wheel_count < 1 || config_.wheel_count > kMaxWheels) {
    return Status::InvalidArgument;
  }
  return Status::Ok;
}

Status DriveCommandPublisher::set_command(const DriveCommand& cmd, std::uint16_t step_id) {
  if (!rover_can::in_range(L::kDriveCommand[L::drive_cmd::kForward], cmd.forward_mps) ||
      !rover_can::in_range(L::kDriveCommand[L::drive_cmd::kYawRate], cmd.yaw_rate_rad_s)) {
    ++stats_.rejected_commands;
    emit(Severity::Warning, ev::kCommandRejected, static_cast<std::int64_t>(Status::InvalidArgument));
    return Status::InvalidArgument;
  }
  wanted_ = cmd;
  step_id_ = step_id;
  return Status::Ok;
}

Status DriveCommandPublisher::set_wheel_speeds(const double* wheel_rad_s, int count) {
  if (wheel_rad_s == nullptr || count < 0 || count > kMaxWheels) return Status::InvalidArgument;
  for (int i = 0; i < count; ++i) {
    if (!rover_can::in_range(L::kDriveWheelCommand[0], wheel_rad_s[i])) {
      ++stats_.rejected_commands;
      return Status::InvalidArgument;
    }
  }
  for (int i = 0; i < kMaxWheels; ++i) wheel_rad_s_[i] = i < count ? wheel_rad_s[i] : 0.0;
  return Status::Ok;
}

void DriveCommandPublisher::send(const CanFrame& frame) {
  const Status s = bus_.send(frame);
  if (s != Status::Ok) {
    ++stats_.send_failures;
    emit(Severity::Warning, ev::kSendFailed, frame.id, static_cast<std::int64_t>(s),
         static_cast<std::int64_t>(stats_.send_failures));
  }
}

void DriveCommandPublisher::on_step(const CycleContext& ctx) {
  if (start_ns_ < 0) start_ns_ = ctx.now_ns;
  DriveCommand requested;
  if (requests_.update(requested)) (void)set_command(requested);  // refusals: counted, event
  CanFrame frame;
  frame.stamp_ns = ctx.now_ns;
  if (ctx.tick % config_.command_divider == 0) {
    const std::int64_t age = ctx.now_ns - wanted_.stamp_ns;
    // A command stamped slightly after the tick (decided during this cycle) is fresh too.
    const bool fresh = wanted_.valid && age >= -config_.command_timeout_ns && age <= config_.command_timeout_ns;
    if (wanted_.valid && !fresh && !timed_out_) {
      timed_out_ = true;
      ++stats_.timeouts;
      emit(Severity::Warning, ev::kCommandTimeout, age);
    }
    if (fresh) timed_out_ = false;
    rover_can::DriveCommandMsg m;
    m.mode = estop_ ? rover_can::DriveMode::EmergencyStop : (fresh ? rover_can::DriveMode::Drive : rover_can::DriveMode::Stop);
    const bool moving = m.mode == rover_can::DriveMode::Drive;
    m.forward_mps = moving ? wanted_.forward_mps : 0.0;
    m.yaw_rate_rad_s = moving ? wanted_.yaw_rate_rad_s : 0.0;
    m.step_id = step_id_;
    m.counter = cmd_counter_;
    if (rover_can::encode_drive_command(m, frame) == Status::Ok) {  // values were range-checked on entry
      send(frame);
      cmd_counter_ = static_cast<std::uint8_t>((cmd_counter_ + 1) & 0x0F);
      ++stats_.commands_sent;
      mode_ = m.mode;
      sent_.stamp_ns = ctx.now_ns;
      sent_.forward_mps = m.forward_mps;
      sent_.yaw_rate_rad_s = m.yaw_rate_rad_s;
      sent_.valid = moving;
    }
    if (config_.send_wheel_commands) {
      const int groups = config_.wheel_count > 3 ? 2 : 1;
      for (int g = 0; g < groups; ++g) {
        rover_can::DriveWheelCommandMsg w;
        w.group = static_cast<std::uint8_t>(g);
        for (int i = 0; i < 3; ++i) w.wheel_rad_s[i] = moving ? wheel_rad_s_[3 * g + i] : 0.0;
        w.counter = wheel_counter_[g];
        if (rover_can::encode_drive_wheel_command(w, frame) == Status::Ok) {
          send(frame);
          wheel_counter_[g] = static_cast<std::uint8_t>((wheel_counter_[g] + 1) & 0x0F);
          ++stats_.wheel_commands_sent;
        }
      }
    }
  }
  if (ctx.tick % config_.heartbeat_divider == 0) {
    rover_can::HeartbeatMsg hb;
    hb.node = rover_can::node::kFlightComputer;
    hb.state = node_state_;
    hb.uptime_s = static_cast<std::uint16_t>(((ctx.now_ns - start_ns_) / 1000000000) & 0xFFFF);
    hb.counter = hb_counter_;
    if (rover_can::encode_heartbeat(hb, frame) == Status::Ok) {
      send(frame);
      hb_counter_ = static_cast<std::uint8_t>((hb_counter_ + 1) & 0x0F);
      ++stats_.heartbeats_sent;
    }
  }
}

}  // namespace slipnav
