#include "platform/can/LoopbackCanBus.hpp"

namespace slipnav {

void LoopbackCanBus::set_faults(const LoopbackFaults& faults) {
  faults_ = faults;
  rng_ = faults.seed == 0 ? 0x9E3779B97F4A7C15ull : faults.seed;
}

Status LoopbackCanBus::set_tx_limit(std::size_t frames) {
  if (frames == 0 || frames > kTxCapacity) return Status::InvalidArgument;
  tx_limit_ = frames;
  return Status::Ok;
}

std::uint64_t LoopbackCanBus::next_random() {
  // xorshift64*: deterministic, cheap, good enough for fault draws.
  rng_ ^= rng_ >> 12;
  rng_ ^= rng_ << 25;
  rng_ ^= rng_ >> 27;
  return rng_ * 0x2545F4914F6CDD1Dull;
}

bool LoopbackCanBus::chance(std::uint32_t ppm) {
  if (ppm == 0) return false;
  if (ppm >= 1000000u) return true;
  return (next_random() >> 11) % 1000000u < ppm;
}

bool LoopbackCanBus::enqueue(const CanFrame& frame, std::int64_t deliver_ns, bool reorder) {
  if (rx_count_ == kRxCapacity) {
    ++stats_.rx_dropped;
    events_.push(deliver_ns, CanBusEventKind::RxOverflow, 1, static_cast<std::int64_t>(stats_.rx_dropped));
    return false;
  }
  Entry e;
  e.frame = frame;
  e.frame.stamp_ns = deliver_ns;
  e.deliver_ns = deliver_ns;
  // Insert in delivery order (stable: equal times keep arrival order), scanning from the tail.
  std::size_t pos = rx_count_;
  if (reorder && pos > 0) {
    // Overtake the last queued frame: same delivery time, placed before it.
    e.deliver_ns = rx_at(pos - 1).deliver_ns;
    e.frame.stamp_ns = e.deliver_ns;
    --pos;
    ++fault_stats_.reordered;
  }
  while (pos > 0 && rx_at(pos - 1).deliver_ns > e.deliver_ns) --pos;
  for (std::size_t k = rx_count_; k > pos; --k) rx_at(k) = rx_at(k - 1);
  rx_at(pos) = e;
  ++rx_count_;
  return true;
}

Status LoopbackCanBus::inject(const CanFrame& frame) {
  if (frame.dlc > 8) {
    ++stats_.rx_errors;
    return Status::BadData;
  }
  if (frame.error) {
    inject_error_frame(frame.id, frame.dlc > 1 ? frame.data[1] : 0, frame.stamp_ns);
    return Status::Ok;
  }
  if (tracker_.state() == CanBusState::BusOff || tracker_.state() == CanBusState::Down) {
    ++fault_stats_.lost_bus_off;
    return Status::Ok;
  }
  if (chance(faults_.drop_ppm)) {
    ++fault_stats_.dropped;
    return Status::Ok;
  }
  CanFrame f = frame;
  if (chance(faults_.corrupt_ppm)) {
    if (f.dlc > 0 && !f.remote) {
      const std::uint64_t bit = next_random() % (8u * f.dlc);
      f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1u << (bit % 8)));
    } else {
      const std::uint32_t bits = f.extended ? 29u : 11u;
      f.id ^= 1u << (next_random() % bits);
    }
    ++fault_stats_.corrupted;
  }
  if (!filters_.accepts(f)) {
    ++stats_.filtered;
    return Status::Ok;
  }
  std::int64_t deliver_ns = f.stamp_ns + faults_.delay_ns;
  if (faults_.jitter_ns > 0) {
    deliver_ns += static_cast<std::int64_t>(next_random() % static_cast<std::uint64_t>(faults_.jitter_ns + 1));
  }
  const bool reorder = chance(faults_.reorder_ppm);
  const bool duplicate = chance(faults_.duplicate_ppm);
  if (!enqueue(f, deliver_ns, reorder)) return Status::Ok;  // overflow counted as rx_dropped
  if (duplicate && enqueue(f, deliver_ns, false)) ++fault_stats_.duplicated;
  return Status::Ok;
}

void LoopbackCanBus::inject_error_frame(std::uint32_t error_class, std::uint8_t controller_status,
                                        std::int64_t stamp_ns) {
  CanFrame f;
  f.error = true;
  f.id = error_class & can_err::kAllClasses;
  f.dlc = 8;
  f.data[1] = controller_status;
  f.stamp_ns = stamp_ns;
  tracker_.on_error_frame(f, stats_, events_);
  if (deliver_error_frames_) enqueue(f, stamp_ns, false);
}

bool LoopbackCanBus::pop_sent(CanFrame& out) {
  if (tx_count_ == 0) return false;
  out = tx_[tx_head_];
  tx_head_ = (tx_head_ + 1) % kTxCapacity;
  --tx_count_;
  return true;
}

Status LoopbackCanBus::send(const CanFrame& frame) {
  if (frame.dlc > 8 || frame.error || (!frame.extended && frame.id > 0x7FFu) || frame.id > 0x1FFFFFFFu) {
    ++stats_.tx_errors;
    return Status::InvalidArgument;
  }
  if (tracker_.state() == CanBusState::BusOff || tracker_.state() == CanBusState::Down) {
    ++stats_.tx_errors;
    return Status::IoError;
  }
  if (tx_count_ >= tx_limit_) {
    ++stats_.tx_dropped;
    events_.push(clock_ != nullptr ? clock_->now_ns() : frame.stamp_ns, CanBusEventKind::TxDropped, 1,
                 static_cast<std::int64_t>(stats_.tx_dropped));
    return Status::CapacityExceeded;
  }
  CanFrame f = frame;
  if (clock_ != nullptr) f.stamp_ns = clock_->now_ns();
  tx_[(tx_head_ + tx_count_) % kTxCapacity] = f;
  ++tx_count_;
  ++stats_.tx_frames;
  if (peer_ != nullptr) (void)peer_->inject(f);
  if (echo_) (void)inject(f);
  return Status::Ok;
}

Status LoopbackCanBus::receive(CanFrame& out, std::int64_t deadline_ns) {
  if (rx_count_ == 0) return Status::Empty;
  Entry& head = rx_at(0);
  if (head.deliver_ns > deadline_ns) return Status::Empty;
  out = head.frame;
  rx_head_ = (rx_head_ + 1) % kRxCapacity;
  --rx_count_;
  ++stats_.rx_frames;
  return Status::Ok;
}

}  // namespace slipnav
