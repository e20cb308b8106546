#pragma once
// HealthMonitor: watches components' heartbeats (the time of their last step) and flags any that
// fell silent for longer than allowed. A watched component going stale raises health.stale once
// (edge-triggered) and clears with health.recovered; the watchdog hook is petted only while every
// watched component is healthy, so a hung flight thread or a dead component lets the hardware
// watchdog reset the computer. A watched component's degraded() (its own health input: a CAN bus
// off or overflowing, for instance) raises health.degraded / health.degraded_cleared on its edges;
// degraded is not stale: the component is alive and says so, the watchdog keeps being petted.
// Run it in the slowest rate group.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/StaticVector.hpp"

namespace slipnav {

namespace health_event {
constexpr std::uint8_t kStale = 0x01;      // args: watched component, silence_ns
constexpr std::uint8_t kRecovered = 0x02;  // args: watched component
constexpr std::uint8_t kDegraded = 0x03;   // args: watched component (its degraded() became true)
constexpr std::uint8_t kDegradedCleared = 0x04;  // args: watched component
}  // namespace health_event

class HealthMonitor final : public Component {
 public:
  static constexpr std::size_t kMaxWatched = 32;
  using WatchdogPet = void (*)(void* user);

  HealthMonitor() : Component("health") {}
  Status watch(const Component& component, std::int64_t max_silence_ns);
  void set_watchdog(WatchdogPet pet, void* user) {
    pet_ = pet;
    pet_user_ = user;
  }
  std::size_t stale_count() const;
  std::size_t degraded_count() const;
  bool is_stale(std::size_t i) const { return watched_[i].stale; }
  std::uint64_t watchdog_pets() const { return pets_; }
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct Watched {
    const Component* component = nullptr;
    std::int64_t max_silence_ns = 0;
    bool stale = false;
    bool degraded = false;
  };
  StaticVector<Watched, kMaxWatched> watched_;
  WatchdogPet pet_ = nullptr;
  void* pet_user_ = nullptr;
  std::uint64_t pets_ = 0;
  std::int64_t first_step_ns_ = -1;
  ChannelId stale_channel_ = kInvalidChannel;
};

}  // namespace slipnav
