#pragma once
// LoopbackCanBus: an in-memory CAN bus for unit tests, with deterministic fault injection.
//   - inject(frame): a frame arrives from the wire (another node). It passes the fault injector
//     (drop, corrupt one bit, duplicate, reorder with the previous queued frame, delay + jitter),
//     the acceptance filters and the fixed receive queue (overflow counted as rx_dropped), and is
//     received at stamp_ns + delay: receive(out, deadline_ns) returns it once deadline_ns reaches
//     that time. Received frames carry their delivery time as stamp_ns.
//   - send(frame): stamped with the clock (if one was given), kept in a fixed transmit log the test
//     reads with pop_sent(), injected into a connected peer bus and, with echo on, into this bus.
//     A full transmit log is the ENOBUFS case: CapacityExceeded and tx_dropped.
//   - bus-off / error-passive / recovery: inject_error_frame() with the linux/can/error.h classes
//     (force_bus_off(), recover() for short) drive the state exactly as the SocketCAN backend does.
// Randomness is a seeded xorshift generator: the same seed gives the same faults. No heap at all.
#include <cstddef>
#include <cstdint>

#include "platform/can/CanBus.hpp"
#include "platform/can/CanBusCommon.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav {

struct LoopbackFaults {
  std::uint32_t drop_ppm = 0;       // probabilities per million injected frames
  std::uint32_t corrupt_ppm = 0;    // one payload bit flipped (an ID bit when the frame has no data)
  std::uint32_t duplicate_ppm = 0;  // delivered twice
  std::uint32_t reorder_ppm = 0;    // overtakes the previous frame still queued
  std::int64_t delay_ns = 0;        // added to every frame's delivery time
  std::int64_t jitter_ns = 0;       // plus a uniform draw in [0, jitter_ns]
  std::uint64_t seed = 0x5EED;
};

struct LoopbackFaultStats {
  std::uint64_t dropped = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t lost_bus_off = 0;  // frames that arrived while the bus was off
};

class LoopbackCanBus final : public CanBus {
 public:
  static constexpr std::size_t kRxCapacity = 256;
  static constexpr std::size_t kTxCapacity = 256;

  explicit LoopbackCanBus(Clock* clock = nullptr) : clock_(clock) {}

  void set_faults(const LoopbackFaults& faults);
  const LoopbackFaults& faults() const { return faults_; }
  const LoopbackFaultStats& fault_stats() const { return fault_stats_; }
  // Frames sent here are injected into peer (connect both ways for a two-node bus). nullptr cuts it.
  void connect(LoopbackCanBus* peer) { peer_ = peer; }
  // Sent frames are also received by this bus (SocketCAN's default local loopback).
  void set_echo(bool echo) { echo_ = echo; }
  // Limits the transmit log below kTxCapacity (1..kTxCapacity), to provoke ENOBUFS-like refusals.
  Status set_tx_limit(std::size_t frames);
  // Error frames reach receive() too (as with CAN_RAW_ERR_FILTER); off by default.
  void set_deliver_error_frames(bool deliver) { deliver_error_frames_ = deliver; }

  Status inject(const CanFrame& frame);
  bool pop_sent(CanFrame& out);
  std::size_t sent_pending() const { return tx_count_; }
  std::size_t rx_pending() const { return rx_count_; }

  void inject_error_frame(std::uint32_t error_class, std::uint8_t controller_status, std::int64_t stamp_ns);
  void force_bus_off(std::int64_t stamp_ns) { inject_error_frame(can_err::kBusOff, 0, stamp_ns); }
  void recover(std::int64_t stamp_ns) { inject_error_frame(can_err::kRestarted, 0, stamp_ns); }

  Status send(const CanFrame& frame) override;
  Status receive(CanFrame& out, std::int64_t deadline_ns) override;
  Status set_filters(const CanFilter* filters, std::size_t count) override { return filters_.set(filters, count); }
  CanBusState state() const override { return tracker_.state(); }
  const CanBusStats& stats() const override { return stats_; }
  bool poll_event(CanBusEvent& out) override { return events_.pop(out); }
  std::uint64_t events_overwritten() const { return events_.overwritten(); }

 private:
  struct Entry {
    CanFrame frame;
    std::int64_t deliver_ns = 0;
  };
  std::uint64_t next_random();
  bool chance(std::uint32_t ppm);
  bool enqueue(const CanFrame& frame, std::int64_t deliver_ns, bool reorder);
  Entry& rx_at(std::size_t i) { return rx_[(rx_head_ + i) % kRxCapacity]; }

  Clock* clock_;
  LoopbackCanBus* peer_ = nullptr;
  bool echo_ = false;
  bool deliver_error_frames_ = false;
  LoopbackFaults faults_;
  LoopbackFaultStats fault_stats_;
  std::uint64_t rng_ = 0x5EED;
  CanFilterSet filters_;
  CanStateTracker tracker_;
  CanBusStats stats_;
  CanBusEventQueue events_;
  Entry rx_[kRxCapacity];
  std::size_t rx_head_ = 0;
  std::size_t rx_count_ = 0;
  CanFrame tx_[kTxCapacity];
  std::size_t tx_head_ = 0;
  std::size_t tx_count_ = 0;
  std::size_t tx_limit_ = kTxCapacity;
};

}  // namespace slipnav
