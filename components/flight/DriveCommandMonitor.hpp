#pragma once
// DriveCommandMonitor: decodes the drive commands seen on the bus (DRIVE_CMD 0x100) into the
// DriveCommand the slip estimator normalises by. On the rover the flight computer sends them
// itself (DriveCommandPublisher); in replay they come from the recorded bus. Malformed frames are
// rejected by the codec (counted by the router); a repeated rolling counter is discarded. A
// command older than timeout_ns is reported invalid (the rover stops without a fresh command).
#include <cstdint>

#include "components/drivers/CanRouter.hpp"
#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/RoverState.hpp"

namespace slipnav {

class DriveCommandMonitor final : public Component, public CanFrameSink {
 public:
  explicit DriveCommandMonitor(std::int64_t timeout_ns = 250000000) : Component("drive_monitor"), timeout_ns_(timeout_ns) {}
  Status attach(CanRouter& router);
  Status on_frame(const CanFrame& frame) override;
  const DriveCommand& command() const { return command_; }
  // The command after each step (the cycle's frames decoded, the timeout applied).
  const Topic<DriveCommand>& command_topic() const { return command_topic_; }
  std::uint64_t commands() const { return commands_; }
  std::uint64_t repeats() const { return repeats_; }
  std::uint64_t timeouts() const { return timeouts_; }
  std::size_t object_bytes() const override { return sizeof(*this); }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  std::int64_t timeout_ns_;
  DriveCommand command_{};
  Topic<DriveCommand> command_topic_;
  bool seen_ = false;
  std::uint8_t counter_ = 0;
  std::uint64_t commands_ = 0, repeats_ = 0, timeouts_ = 0;
  ChannelId ch_forward_ = kInvalidChannel;
};

}  // namespace slipnav
