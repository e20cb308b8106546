#pragma once
// CanRouter: the 100 Hz CAN receive component. Each cycle it polls one CanBus for the frames
// available by the cycle time (CanBus::receive with deadline = now, so log replay is
// deterministic), up to a per-cycle frame budget (config and the cycle's WorkBudget, one unit per
// frame; what is left waits for the next cycle), and hands each frame synchronously to the sink
// routed for its id (first matching route). The drivers decode inside that call, so the topology
// steps CanRouter first and the drivers after it in the same rate group.
// Counts: frames, routed, unknown ids, malformed (a sink returned BadData/ChecksumMismatch),
// rejected (any other non-Ok, e.g. a repeated counter), error frames, budget-limited cycles. It
// also monitors the heartbeats (0x700 + node) of the nodes registered with watch_node().
// Events: at most kMaxEventsPerCycle per kind per cycle (counters stay exact).
// Frames without a time stamp (stamp_ns == 0) are stamped with the cycle time.
// Limits: kMaxRoutes routes, kMaxNodes watched nodes; routes and nodes are set before init.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "platform/can/CanBus.hpp"
#include "platform/rover_can/RoverMessages.hpp"

namespace slipnav {

// What a driver implements to receive frames from the router.
class CanFrameSink {
 public:
  virtual ~CanFrameSink() = default;
  // Ok: accepted. BadData / ChecksumMismatch: malformed. Anything else: rejected (not used).
  virtual Status on_frame(const CanFrame& frame) = 0;
};

struct CanRouterConfig {
  std::uint32_t frames_per_cycle = 64;        // classic CAN at 1 Mbit/s carries <= ~80 frames per 10 ms
  std::int64_t heartbeat_timeout_ns = 350000000;  // 3.5 heartbeat periods (10 Hz)
};

struct CanRouterStats {
  std::uint64_t frames = 0;
  std::uint64_t routed = 0;
  std::uint64_t accepted = 0;
  std::uint64_t unknown_id = 0;
  std::uint64_t malformed = 0;
  std::uint64_t rejected = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t remote_frames = 0;
  std::uint64_t budget_limited_cycles = 0;
  std::uint64_t receive_errors = 0;
  std::uint64_t heartbeats = 0;
  std::uint64_t heartbeat_losses = 0;
};

class CanRouter final : public Component {
 public:
  static constexpr std::size_t kMaxRoutes = 32;
  static constexpr std::size_t kMaxNodes = 16;
  static constexpr int kMaxEventsPerCycle = 4;

  CanRouter(CanBus& bus, const CanRouterConfig& config = CanRouterConfig{}, const char* name = "can_router");

  // Routes standard-id frames with (id & mask) == (route_id & mask) to sink. Before init only.
  Status add_route(std::uint32_t id, std::uint32_t mask, CanFrameSink& sink);
  // Watches the heartbeat of a node (rover_can::node ids). Before init only.
  Status watch_node(std::uint8_t node);

  const CanRouterStats& stats() const { return stats_; }
  // Heartbeat state of a watched node: alive (a valid heartbeat within the timeout) and its state.
  bool node_alive(std::uint8_t node) const;
  rover_can::NodeState node_state(std::uint8_t node) const;
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct Route {
    std::uint32_t id;
    std::uint32_t mask;
    CanFrameSink* sink;
  };
  struct Node {
    std::uint8_t node = 0;
    bool seen = false;
    bool alive = false;
    std::uint8_t counter = 0;
    rover_can::NodeState state = rover_can::NodeState::Boot;
    std::int64_t last_ns = 0;
  };
  void route(const CanFrame& frame, int& unknown_events, int& bad_events, std::uint32_t& unknown_this_cycle,
             std::uint32_t& first_unknown);
  bool heartbeat(const CanFrame& frame, int& bad_events);
  void check_heartbeats(std::int64_t now_ns);

  CanBus& bus_;
  CanRouterConfig config_;
  Route routes_[kMaxRoutes] = {};
  std::size_t route_count_ = 0;
  Node nodes_[kMaxNodes] = {};
  std::size_t node_count_ = 0;
  CanRouterStats stats_;
  ChannelId ch_frames_ = kInvalidChannel;
  ChannelId ch_unknown_ = kInvalidChannel;
  ChannelId ch_malformed_ = kInvalidChannel;
};

}  // namespace slipnav
