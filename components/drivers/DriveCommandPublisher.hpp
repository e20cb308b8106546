#pragma once
// DriveCommandPublisher: sends the commanded body motion (DRIVE_CMD 0x100, forward m/s and yaw
// rate: slip is normalised by it), optionally the commanded wheel speeds (0x101/0x102), and the
// flight computer's heartbeat (0x701), each with its own rolling counter.
// Inputs: the DriveCommand topic it is connected to (a planner publishes the motion it wants;
// each new value is taken as by set_command() at the start of the step), or set_command() directly
// (any time before the step that sends it); the cycle tick (commands every command_divider ticks, heartbeats every heartbeat_divider ticks).
// Safety: a command older than command_timeout_ns is replaced by STOP (zero motion) with an event;
// the DriveCommand reported by state() is what was last put on the bus (valid = false while
// stopped for lack of a command), so consumers normalise slip by what the rover was really told.
// Bus refusals (CapacityExceeded / IoError) are counted and reported; the next period retries.
// No heap.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/RoverState.hpp"
#include "platform/can/CanBus.hpp"
#include "platform/rover_can/RoverMessages.hpp"

namespace slipnav {

struct DrivePublisherConfig {
  std::uint32_t command_divider = 5;     // 100 Hz / 5 = 20 Hz (rover.dbc cycle time 50 ms)
  std::uint32_t heartbeat_divider = 10;  // 10 Hz
  std::int64_t command_timeout_ns = 250000000;
  bool send_wheel_commands = false;
  int wheel_count = 6;                   // wheel commands sent (groups A and B as needed)
};

struct DrivePublisherStats {
  std::uint64_t commands_sent = 0;
  std::uint64_t wheel_commands_sent = 0;
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t timeouts = 0;          // transitions to STOP for lack of a fresh command
  std::uint64_t rejected_commands = 0;
};

class DriveCommandPublisher final : public Component {
 public:
  DriveCommandPublisher(CanBus& bus, const DrivePublisherConfig& config = DrivePublisherConfig{},
                        const char* name = "drive_command");

  // The motion to command (cmd.stamp_ns = when it was decided; it expires command_timeout_ns later).
  // InvalidArgument (counted, event) for values outside rover.dbc's ranges; the previous command stays.
  Status set_command(const DriveCommand& cmd, std::uint16_t step_id = 0);
  Status set_wheel_speeds(const double* wheel_rad_s, int count);
  // Wiring (the topology): the requested motion. Each value published there is commanded.
  void connect(const Topic<DriveCommand>& requests) { requests_.subscribe(requests); }
  void set_emergency_stop(bool on) { estop_ = on; }
  void set_node_state(rover_can::NodeState state) { node_state_ = state; }

  const DriveCommand& state() const { return sent_; }
  rover_can::DriveMode mode() const { return mode_; }
  const DrivePublisherStats& stats() const { return stats_; }
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  void send(const CanFrame& frame);

  CanBus& bus_;
  DrivePublisherConfig config_;
  DriveCommand wanted_;
  Subscription<DriveCommand> requests_;
  std::uint16_t step_id_ = 0;
  double wheel_rad_s_[kMaxWheels] = {};
  bool estop_ = false;
  bool timed_out_ = false;
  rover_can::NodeState node_state_ = rover_can::NodeState::Operational;
  rover_can::DriveMode mode_ = rover_can::DriveMode::Stop;
  std::uint8_t cmd_counter_ = 0;
  std::uint8_t wheel_counter_[2] = {0, 0};
  std::uint8_t hb_counter_ = 0;
  std::int64_t start_ns_ = -1;
  DriveCommand sent_;
  DrivePublisherStats stats_;
};

}  // namespace slipnav
