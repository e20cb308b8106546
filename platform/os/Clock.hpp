#pragma once
// Clock: the only source of time for flight logic. Nothing in components/ reads the wall clock.
//  - SimClock: logical time, advanced explicitly by tests and replay (fully deterministic).
//  - MonotonicClock: CLOCK_MONOTONIC with absolute-deadline sleeps (clock_nanosleep), for the rover.
#include <cstdint>

namespace slipnav {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() const = 0;
  // Blocks (monotonic) or jumps (simulated) until now_ns() >= deadline_ns.
  virtual void sleep_until_ns(std::int64_t deadline_ns) = 0;
  // Charges cost_ns of simulated execution time; a no-op on real clocks where time passes by itself.
  virtual void charge_ns(std::int64_t cost_ns) { (void)cost_ns; }
};

class SimClock final : public Clock {
 public:
  explicit SimClock(std::int64_t start_ns = 0) : now_ns_(start_ns) {}
  std::int64_t now_ns() const override { return now_ns_; }
  void sleep_until_ns(std::int64_t deadline_ns) override {
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
  }
  void charge_ns(std::int64_t cost_ns) override {
    if (cost_ns > 0) now_ns_ += cost_ns;
  }
  void advance_ns(std::int64_t delta_ns) { charge_ns(delta_ns); }
  void set_ns(std::int64_t t_ns) { now_ns_ = t_ns; }

 private:
  std::int64_t now_ns_;
};

class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() const override;
  void sleep_until_ns(std::int64_t deadline_ns) override;
};

}  // namespace slipnav
