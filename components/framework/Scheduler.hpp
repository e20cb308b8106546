#pragma once
// Fixed-rate scheduler (after F Prime's RateGroupDriver + ActiveRateGroup, PX4's ScheduledWorkItem).
//
// One master tick at a fixed period (e.g. 10 ms = 100 Hz) drives rate groups. A group runs on the
// ticks where tick % divider == offset, stepping its members in the order they were added. Each
// member has a time budget (ns) and a per-cycle work budget (units) that sliceable jobs spend and
// resume from on the next cycle. The scheduler measures every member and tick with the Clock:
//   - a member over its time budget  -> event kSchedulerMemberOverBudget, member counter
//   - a tick whose work ends after the next tick was due (cycle slip) -> event kSchedulerOverrun,
//     deadline_overruns counter, and the next tick is started late rather than skipped.
// On a SimClock nothing takes time by itself: a member's simulated cost is its fixed per-run cost
// plus the work units it reports having spent (WorkBudget::used(), including work past its budget)
// times its ns_per_unit, plus whatever it charges the clock explicitly; so overrun detection is
// fully deterministic in replay and tests, and a member whose work does not fit shows as an overrun.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/StaticVector.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav {

struct MemberStats {
  std::uint64_t runs = 0;
  std::uint64_t over_budget = 0;
  std::int64_t max_ns = 0;
  std::uint64_t max_units = 0;
  std::uint64_t total_units = 0;  // work units used over all runs (cost-model calibration)
  std::uint64_t overdrawn = 0;    // runs that spent more units than their work budget
  std::int64_t total_ns = 0;      // time charged over all runs (on a SimClock: the simulated cost)
};

class RateGroup {
 public:
  static constexpr std::size_t kMaxMembers = 16;

  RateGroup(const char* name, std::uint32_t divider, std::uint32_t offset = 0)
      : name_(name), divider_(divider), offset_(offset) {}

  // budget_ns: the member's time budget per run; work_units: its per-run work budget (0 =
  // unlimited); ns_per_unit: simulated cost of one unit spent, fixed_ns: of one run, on a SimClock
  // (both ignored on real clocks, where time passes by itself).
  Status add(Component& component, std::int64_t budget_ns, std::uint32_t work_units = 0,
             std::int64_t ns_per_unit = 0, std::int64_t fixed_ns = 0);

  // Also runs on the ticks t with bit (t % period) of mask set (period 1..32; e.g. the odd ticks
  // no other group uses). Only before the group is added to a scheduler.
  Status also_on(std::uint32_t period, std::uint32_t mask) {
    if (period == 0 || period > 32) return Status::InvalidArgument;
    extra_period_ = period;
    extra_mask_ = mask;
    return Status::Ok;
  }
  bool due(std::uint64_t tick) const {
    if (divider_ == 0) return false;
    if (tick % divider_ == offset_) return true;
    return extra_period_ != 0 && ((extra_mask_ >> (tick % extra_period_)) & 1u) != 0;
  }
  std::uint32_t extra_period() const { return extra_period_; }
  std::uint32_t extra_mask() const { return extra_mask_; }
  const char* name() const { return name_; }
  std::uint32_t divider() const { return divider_; }
  std::uint32_t offset() const { return offset_; }
  std::size_t member_count() const { return members_.size(); }
  const Component& member(std::size_t i) const { return *members_[i].component; }
  const MemberStats& member_stats(std::size_t i) const { return members_[i].stats; }
  std::int64_t member_budget_ns(std::size_t i) const { return members_[i].budget_ns; }
  std::uint32_t member_work_units(std::size_t i) const { return members_[i].work_units; }
  std::int64_t member_ns_per_unit(std::size_t i) const { return members_[i].ns_per_unit; }
  std::int64_t member_fixed_ns(std::size_t i) const { return members_[i].fixed_ns; }
  std::uint64_t cycles() const { return cycles_; }
  std::int64_t max_cycle_ns() const { return max_cycle_ns_; }

 private:
  friend class Scheduler;
  struct Member {
    Component* component = nullptr;
    std::int64_t budget_ns = 0;
    std::uint32_t work_units = 0;
    std::int64_t ns_per_unit = 0;
    std::int64_t fixed_ns = 0;
    MemberStats stats;
  };
  const char* name_;
  std::uint32_t divider_;
  std::uint32_t offset_;
  std::uint32_t extra_period_ = 0;
  std::uint32_t extra_mask_ = 0;
  StaticVector<Member, kMaxMembers> members_;
  std::uint64_t cycles_ = 0;
  std::int64_t max_cycle_ns_ = 0;
};

class Scheduler {
 public:
  static constexpr std::size_t kMaxGroups = 8;
  static constexpr std::uint16_t kComponentId = 0;  // events from the scheduler itself

  Scheduler(Clock& clock, std::int64_t tick_period_ns) : clock_(clock), tick_period_ns_(tick_period_ns) {}

  Status add_group(RateGroup& group);
  void set_event_log(EventLog* events) { events_ = events; }
  // Starts the tick sequence at start_ns (the first tick's scheduled time).
  void start(std::int64_t start_ns);
  // Waits for the next tick's time on the clock (sleep or jump), then runs it.
  void run_next_tick();
  // Runs the next tick now, without waiting (replay drives time itself).
  void run_tick_now();
  // Runs ticks until the next one would be scheduled after end_ns.
  void run_until_ns(std::int64_t end_ns);

  std::uint64_t ticks() const { return tick_; }
  std::int64_t next_tick_ns() const { return start_ns_ + static_cast<std::int64_t>(tick_) * tick_period_ns_; }
  std::int64_t tick_period_ns() const { return tick_period_ns_; }
  std::uint64_t deadline_overruns() const { return overruns_; }
  std::int64_t max_tick_ns() const { return max_tick_ns_; }
  std::size_t group_count() const { return groups_.size(); }
  const RateGroup& group(std::size_t i) const { return *groups_[i]; }

 private:
  void run_group(RateGroup& group, std::uint64_t tick, std::int64_t tick_ns);

  Clock& clock_;
  std::int64_t tick_period_ns_;
  EventLog* events_ = nullptr;
  StaticVector<RateGroup*, kMaxGroups> groups_;
  std::int64_t start_ns_ = 0;
  std::uint64_t tick_ = 0;
  std::uint64_t overruns_ = 0;
  std::int64_t max_tick_ns_ = 0;
  bool started_ = false;
};

// A job whose work is spread over cycles: run_slice() does as much as the budget allows and
// returns true when the whole job is done. The owner starts a new job only when the last finished.
class SlicedJob {
 public:
  virtual ~SlicedJob() = default;
  virtual bool run_slice(WorkBudget& budget) = 0;
};

}  // namespace slipnav
