#include "components/flight/DriveCommandMonitor.hpp"

#include "platform/rover_can/RoverMessages.hpp"

namespace slipnav {

Status DriveCommandMonitor::attach(CanRouter& router) {
  return router.add_route(rover_can::can_id::kDriveCommand, 0x7FF, *this);
}

Status DriveCommandMonitor::on_init(const InitContext&) {
  ch_forward_ = add_channel("forward_mps", "m/s");
  return Status::Ok;
}

Status DriveCommandMonitor::on_frame(const CanFrame& frame) {
  rover_can::DriveCommandMsg msg;
  const Status s = rover_can::decode_drive_command(frame, msg);
  if (s != Status::Ok) return s;
  if (seen_ && msg.counter == counter_) {
    ++repeats_;
    return Status::InvalidArgument;  // a repeat: rejected, not used
  }
  seen_ = true;
  counter_ = msg.counter;
  command_.stamp_ns = frame.stamp_ns;
  const bool moving = msg.mode != rover_can::DriveMode::Stop;
  command_.forward_mps = moving ? msg.forward_mps : 0.0;
  command_.yaw_rate_rad_s = moving ? msg.yaw_rate_rad_s : 0.0;
  command_.valid = true;
  ++commands_;
  publish(ch_forward_, command_.forward_mps);
  return Status::Ok;
}

void DriveCommandMonitor::on_step(const CycleContext& ctx) {
  if (command_.valid && ctx.now_ns - command_.stamp_ns > timeout_ns_) {
    command_.valid = false;
    command_.forward_mps = 0.0;
    command_.yaw_rate_rad_s = 0.0;
    ++timeouts_;
  }
  command_topic_.publish(command_, ctx.now_ns);
}

}  // namespace slipnav
