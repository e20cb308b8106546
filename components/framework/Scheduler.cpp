#include "components/framework/Scheduler.hpp"

#include "platform/base/Assert.hpp"

namespace slipnav {

Status RateGroup::add(Component& component, std::int64_t budget_ns, std::uint32_t work_units,
                      std::int64_t ns_per_unit, std::int64_t fixed_ns) {
  if (divider_ == 0 || offset_ >= divider_ || budget_ns <= 0 || ns_per_unit < 0 || fixed_ns < 0) {
    return Status::InvalidArgument;
  }
  Member m;
  m.component = &component;
  m.budget_ns = budget_ns;
  m.work_units = work_units;
  m.ns_per_unit = ns_per_unit;
  m.fixed_ns = fixed_ns;
  if (!members_.push_back(m)) return Status::CapacityExceeded;
  return Status::Ok;
}

Status Scheduler::add_group(RateGroup& group) {
  if (started_) return Status::AlreadyInitialized;
  if (group.divider() == 0 || group.offset() >= group.divider()) return Status::InvalidArgument;
  if (!groups_.push_back(&group)) return Status::CapacityExceeded;
  return Status::Ok;
}

void Scheduler::start(std::int64_t start_ns) {
  SLIPNAV_ASSERT(tick_period_ns_ > 0, tick_period_ns_);
  start_ns_ = start_ns;
  tick_ = 0;
  started_ = true;
}

void Scheduler::run_next_tick() {
  SLIPNAV_ASSERT(started_);  // start() was not called
  clock_.sleep_until_ns(next_tick_ns());
  run_tick_now();
}

void Scheduler::run_until_ns(std::int64_t end_ns) {
  SLIPNAV_ASSERT(started_);
  while (next_tick_ns() <= end_ns) run_next_tick();
}

void Scheduler::run_tick_now() {
  SLIPNAV_ASSERT(started_);
  const std::uint64_t tick = tick_;
  const std::int64_t tick_ns = next_tick_ns();
  const std::int64_t begin_ns = clock_.now_ns();
  for (RateGroup* group : groups_) {
    if (group->due(tick)) run_group(*group, tick, tick_ns);
  }
  const std::int64_t end_ns = clock_.now_ns();
  const std::int64_t busy_ns = end_ns - begin_ns;
  if (busy_ns > max_tick_ns_) max_tick_ns_ = busy_ns;
  // Cycle slip: this tick's work ended after the next tick was due.
  if (end_ns > tick_ns + tick_period_ns_) {
    ++overruns_;
    if (events_ != nullptr) {
      events_->emit(end_ns, Severity::Warning, kComponentId, event_code::kSchedulerOverrun,
                    static_cast<std::int64_t>(tick), end_ns - tick_ns, tick_period_ns_);
    }
  }
  ++tick_;
}

void Scheduler::run_group(RateGroup& group, std::uint64_t tick, std::int64_t tick_ns) {
  const std::int64_t group_begin = clock_.now_ns();
  for (RateGroup::Member& m : group.members_) {
    WorkBudget budget(m.work_units);
    CycleContext ctx;
    ctx.tick = tick;
    ctx.now_ns = tick_ns;
    ctx.budget = &budget;
    const std::int64_t t0 = clock_.now_ns();
    m.component->step(ctx);
    // The work the member reports (past its budget too) and its fixed cost: no-ops on real clocks.
    clock_.charge_ns(m.fixed_ns + static_cast<std::int64_t>(budget.used()) * m.ns_per_unit);
    const std::int64_t dt = clock_.now_ns() - t0;
    ++m.stats.runs;
    m.stats.total_ns += dt;
    if (budget.overdrawn()) ++m.stats.overdrawn;
    if (dt > m.stats.max_ns) m.stats.max_ns = dt;
    if (budget.used() > m.stats.max_units) m.stats.max_units = budget.used();
    m.stats.total_units += budget.used();
    if (dt > m.budget_ns) {
      ++m.stats.over_budget;
      if (events_ != nullptr) {
        events_->emit(clock_.now_ns(), Severity::Warning, m.component->id(), event_code::kSchedulerMemberOverBudget,
                      static_cast<std::int64_t>(tick), dt, m.budget_ns, static_cast<std::int64_t>(group.divider()));
      }
    }
  }
  ++group.cycles_;
  const std::int64_t group_ns = clock_.now_ns() - group_begin;
  if (group_ns > group.max_cycle_ns_) group.max_cycle_ns_ = group_ns;
}

}  // namespace slipnav
