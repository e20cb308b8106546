#pragma once
// TestCanBus: a minimal in-memory CanBus for the driver tests and benchmarks (test support, not
// flight code, though it allocates nothing): frames queued with inject() are received in order
// once the deadline reaches their stamp; sent frames are kept in a fixed log. send() can be made
// to fail to exercise the publishers' error paths.
#include <cstddef>

#include "platform/can/CanBus.hpp"

namespace slipnav {

class TestCanBus final : public CanBus {
 public:
  static constexpr std::size_t kCapacity = 4096;

  bool inject(const CanFrame& f) {
    if (rx_count_ == kCapacity) return false;
    rx_[(rx_head_ + rx_count_) % kCapacity] = f;
    ++rx_count_;
    return true;
  }
  Status send(const CanFrame& frame) override {
    if (fail_sends_ || tx_count_ == kCapacity) {
      ++stats_.tx_dropped;
      return Status::CapacityExceeded;
    }
    tx_[tx_count_++] = frame;
    ++stats_.tx_frames;
    return Status::Ok;
  }
  Status receive(CanFrame& out, std::int64_t deadline_ns) override {
    if (rx_count_ == 0 || rx_[rx_head_].stamp_ns > deadline_ns) return Status::Empty;
    out = rx_[rx_head_];
    rx_head_ = (rx_head_ + 1) % kCapacity;
    --rx_count_;
    ++stats_.rx_frames;
    return Status::Ok;
  }
  Status set_filters(const CanFilter*, std::size_t count) override {
    return count > kMaxFilters ? Status::InvalidArgument : Status::Ok;
  }
  CanBusState state() const override { return CanBusState::ErrorActive; }
  const CanBusStats& stats() const override { return stats_; }

  std::size_t pending() const { return rx_count_; }
  std::size_t sent_count() const { return tx_count_; }
  const CanFrame& sent(std::size_t i) const { return tx_[i]; }
  void clear_sent() { tx_count_ = 0; }
  void set_fail_sends(bool fail) { fail_sends_ = fail; }

 private:
  CanFrame rx_[kCapacity];
  std::size_t rx_head_ = 0;
  std::size_t rx_count_ = 0;
  CanFrame tx_[kCapacity];
  std::size_t tx_count_ = 0;
  bool fail_sends_ = false;
  CanBusStats stats_;
};

}  // namespace slipnav
