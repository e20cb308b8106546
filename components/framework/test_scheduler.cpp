#include <gtest/gtest.h>

#include <cstring>

#include "components/framework/Scheduler.hpp"
#include "components/framework/Topology.hpp"

namespace slipnav {
namespace {

// Records the order of calls into a shared trace and charges a configurable simulated cost.
struct Trace {
  char names[256] = {};
  std::size_t n = 0;
  std::uint64_t ticks[256] = {};
};

class Recorder final : public Component {
 public:
  Recorder(const char* name, char tag, Trace& trace, SimClock& clock, std::int64_t cost_ns = 0)
      : Component(name), tag_(tag), trace_(trace), sim_(clock), cost_ns_(cost_ns) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  void set_cost(std::int64_t cost_ns) { cost_ns_ = cost_ns; }

 protected:
  Status on_init(const InitContext&) override { return Status::Ok; }
  void on_step(const CycleContext& ctx) override {
    if (trace_.n < 256) {
      trace_.names[trace_.n] = tag_;
      trace_.ticks[trace_.n] = ctx.tick;
      ++trace_.n;
    }
    sim_.charge_ns(cost_ns_);
  }

 private:
  char tag_;
  Trace& trace_;
  SimClock& sim_;
  std::int64_t cost_ns_;
};

// A sliced job: processes `total` items, as many per cycle as the work budget allows.
class SlicedCounter final : public Component, public SlicedJob {
 public:
  explicit SlicedCounter(std::uint32_t total) : Component("sliced"), total_(total) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  bool run_slice(WorkBudget& budget) override {
    while (done_ < total_ && budget.take(1)) ++done_;
    return done_ == total_;
  }
  std::uint32_t done() const { return done_; }
  std::uint64_t finished_at_tick = 0;
  bool finished = false;

 protected:
  Status on_init(const InitContext&) override { return Status::Ok; }
  void on_step(const CycleContext& ctx) override {
    if (!finished && run_slice(*ctx.budget)) {
      finished = true;
      finished_at_tick = ctx.tick;
    }
  }

 private:
  std::uint32_t total_;
  std::uint32_t done_ = 0;
};

constexpr std::int64_t kPeriod = 10000000;  // 10 ms = 100 Hz

// A member whose work does not fit its budget: each run takes the budget and then does an item
// that is larger than what is left (charged in full, as the index charges a patch the classifier
// reports more work for). The scheduler charges what it spent, so the overrun shows.
class Overdrawer final : public Component {
 public:
  Overdrawer(std::uint32_t admitted, std::uint32_t item) : Component("overdrawer"), admitted_(admitted), item_(item) {}
  std::size_t object_bytes() const override { return sizeof(*this); }

 protected:
  Status on_init(const InitContext&) override { return Status::Ok; }
  void on_step(const CycleContext& ctx) override {
    while (ctx.budget->take(admitted_)) {
    }
    ctx.budget->charge(item_);
  }

 private:
  std::uint32_t admitted_;
  std::uint32_t item_;
};

struct OverdrawRun {
  MemberStats stats;
  std::uint64_t overruns = 0;
};

OverdrawRun run_overdrawer(std::uint32_t item_units) {
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  Overdrawer member(100, item_units);
  EXPECT_EQ(topology.add(member), Status::Ok);
  EXPECT_EQ(topology.init_all(1024), Status::Ok);
  RateGroup g("100Hz", 1);
  // 800 units a run at 10 us each (8 ms of the 10 ms tick), 0.5 ms fixed cost a run.
  EXPECT_EQ(g.add(member, 9000000, 800, 10000, 500000), Status::Ok);
  Scheduler scheduler(clock, kPeriod);
  scheduler.set_event_log(&events);
  EXPECT_EQ(scheduler.add_group(g), Status::Ok);
  scheduler.start(0);
  scheduler.run_until_ns(9 * kPeriod);
  return OverdrawRun{g.member_stats(0), scheduler.deadline_overruns()};
}

TEST(Scheduler, ChargesWorkPastTheBudgetSoOverrunsShow) {
  // Fits: 800 admitted + 100 charged = 900 units = 9 ms + 0.5 ms fixed < 10 ms.
  const OverdrawRun fits = run_overdrawer(100);
  EXPECT_EQ(fits.stats.runs, 10u);
  EXPECT_EQ(fits.stats.max_units, 900u);
  EXPECT_EQ(fits.stats.overdrawn, 10u);
  EXPECT_EQ(fits.stats.max_ns, 9500000);
  EXPECT_EQ(fits.stats.total_ns, 10 * 9500000);
  EXPECT_EQ(fits.overruns, 0u);
  // Does not fit: the item past the budget is 300 units: 11.5 ms a run, every tick overruns.
  const OverdrawRun late = run_overdrawer(300);
  EXPECT_EQ(late.stats.max_units, 1100u);
  EXPECT_EQ(late.stats.max_ns, 11500000);
  EXPECT_EQ(late.stats.over_budget, 10u);
  EXPECT_EQ(late.overruns, 10u);
}

TEST(WorkBudget, TakeAdmitsChargeOverdrawsSettleCorrects) {
  WorkBudget b(100);
  EXPECT_TRUE(b.take(60));
  EXPECT_FALSE(b.take(50));  // does not fit: nothing taken
  EXPECT_EQ(b.used(), 60u);
  b.settle(60, 20);  // the admitted work cost less
  EXPECT_EQ(b.used(), 20u);
  EXPECT_TRUE(b.take(70));
  b.settle(70, 150);  // and this cost more: overdrawn
  EXPECT_EQ(b.used(), 170u);
  EXPECT_TRUE(b.overdrawn());
  EXPECT_TRUE(b.exhausted());
  EXPECT_EQ(b.remaining(), 0u);
  EXPECT_FALSE(b.take(1));
  b.charge(5);  // work done anyway is still counted
  EXPECT_EQ(b.used(), 175u);
  WorkBudget unlimited(0);
  unlimited.charge(0xFFFFFFF0u);
  unlimited.charge(0x100u);  // saturates, never wraps
  EXPECT_EQ(unlimited.used(), 0xFFFFFFFFu);
  EXPECT_FALSE(unlimited.overdrawn());
}

}  // namespace

TEST(Scheduler, RateGroupsRunAtDividersOffsetsAndInMemberOrder) {
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  Trace trace;
  Recorder fast_a("fast_a", 'a', trace, clock);
  Recorder fast_b("fast_b", 'b', trace, clock);
  Recorder slow("slow", 's', trace, clock);
  Recorder offset("offset", 'o', trace, clock);
  ASSERT_EQ(topology.add(fast_a), Status::Ok);
  ASSERT_EQ(topology.add(fast_b), Status::Ok);
  ASSERT_EQ(topology.add(slow), Status::Ok);
  ASSERT_EQ(topology.add(offset), Status::Ok);
  ASSERT_EQ(topology.init_all(1024), Status::Ok);

  RateGroup g100("100Hz", 1);
  RateGroup g10("10Hz", 10, 0);
  RateGroup g10_off("10Hz+5", 10, 5);
  ASSERT_EQ(g100.add(fast_a, kPeriod), Status::Ok);
  ASSERT_EQ(g100.add(fast_b, kPeriod), Status::Ok);
  ASSERT_EQ(g10.add(slow, kPeriod), Status::Ok);
  ASSERT_EQ(g10_off.add(offset, kPeriod), Status::Ok);
  Scheduler scheduler(clock, kPeriod);
  scheduler.set_event_log(&events);
  ASSERT_EQ(scheduler.add_group(g100), Status::Ok);
  ASSERT_EQ(scheduler.add_group(g10), Status::Ok);
  ASSERT_EQ(scheduler.add_group(g10_off), Status::Ok);
  scheduler.start(0);
  scheduler.run_until_ns(19 * kPeriod);  // ticks 0..19

  EXPECT_EQ(scheduler.ticks(), 20u);
  EXPECT_EQ(fast_a.steps(), 20u);
  EXPECT_EQ(slow.steps(), 2u);
  EXPECT_EQ(offset.steps(), 2u);
  // Tick 0: a, b, s. Tick 5: a, b, o. Order within a tick follows group then member order.
  EXPECT_EQ(std::strncmp(trace.names, "abs", 3), 0);
  std::size_t o_first = 0;
  while (o_first < trace.n && trace.names[o_first] != 'o') ++o_first;
  ASSERT_LT(o_first, trace.n);
  EXPECT_EQ(trace.ticks[o_first], 5u);
  EXPECT_EQ(trace.names[o_first - 1], 'b');
  EXPECT_EQ(clock.now_ns(), 19 * kPeriod);  // time jumped tick to tick, never further
  EXPECT_EQ(scheduler.deadline_overruns(), 0u);
}

// A group also due on extra ticks (FlightSystem: the index on the free odd ticks 1, 11, 13, 17
// mod 20 when its classifier is charged by estimate): its own offset and the mask's ticks.
TEST(Scheduler, RateGroupAlsoRunsOnTheTicksOfItsExtraMask) {
  RateGroup index("10Hz-index", 10, 5);
  EXPECT_EQ(index.also_on(0, 1u), Status::InvalidArgument);
  EXPECT_EQ(index.also_on(33, 1u), Status::InvalidArgument);
  std::uint32_t before = 0;
  for (std::uint64_t t = 0; t < 20; ++t) before |= index.due(t) ? 1u << t : 0u;
  EXPECT_EQ(before, (1u << 5) | (1u << 15));
  ASSERT_EQ(index.also_on(20, (1u << 1) | (1u << 11) | (1u << 13) | (1u << 17)), Status::Ok);
  std::uint32_t after = 0;
  for (std::uint64_t t = 40; t < 60; ++t) after |= index.due(t) ? 1u << (t - 40) : 0u;
  EXPECT_EQ(after, (1u << 1) | (1u << 5) | (1u << 11) | (1u << 13) | (1u << 15) | (1u << 17));
  EXPECT_EQ(index.extra_period(), 20u);
}

TEST(Scheduler, DetectsCycleSlipAndMemberOverBudgetDeterministically) {
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  Trace trace;
  Recorder worker("worker", 'w', trace, clock, 2000000);  // 2 ms
  ASSERT_EQ(topology.add(worker), Status::Ok);
  ASSERT_EQ(topology.init_all(1024), Status::Ok);
  RateGroup g("100Hz", 1);
  ASSERT_EQ(g.add(worker, 5000000), Status::Ok);  // 5 ms budget
  Scheduler scheduler(clock, kPeriod);
  scheduler.set_event_log(&events);
  ASSERT_EQ(scheduler.add_group(g), Status::Ok);
  scheduler.start(0);
  for (int i = 0; i < 5; ++i) scheduler.run_next_tick();
  EXPECT_EQ(scheduler.deadline_overruns(), 0u);
  EXPECT_EQ(g.member_stats(0).over_budget, 0u);
  EXPECT_EQ(g.member_stats(0).max_ns, 2000000);

  worker.set_cost(7000000);  // over its budget, still within the tick
  scheduler.run_next_tick();
  EXPECT_EQ(g.member_stats(0).over_budget, 1u);
  EXPECT_EQ(scheduler.deadline_overruns(), 0u);

  worker.set_cost(13000000);  // longer than the tick period: a cycle slip
  scheduler.run_next_tick();
  EXPECT_EQ(scheduler.deadline_overruns(), 1u);
  EXPECT_EQ(scheduler.max_tick_ns(), 13000000);
  worker.set_cost(1000000);
  scheduler.run_next_tick();  // started late (at 73 ms, due at 70 ms), ends in time
  EXPECT_EQ(scheduler.deadline_overruns(), 1u);
  EXPECT_EQ(scheduler.ticks(), 8u);

  std::size_t overrun_events = 0;
  std::size_t budget_events = 0;
  Event e;
  while (events.pop(e)) {
    if (e.code == event_code::kSchedulerOverrun) {
      ++overrun_events;
      EXPECT_EQ(e.args[0], 6);  // the tick that slipped
      EXPECT_EQ(e.args[1], 13000000);
    }
    if (e.code == event_code::kSchedulerMemberOverBudget) ++budget_events;
  }
  EXPECT_EQ(overrun_events, 1u);
  EXPECT_EQ(budget_events, 2u);
}

TEST(Scheduler, WorkIsSlicedAcrossCyclesWithinThePerCycleBudget) {
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  SlicedCounter job(1000);
  ASSERT_EQ(topology.add(job), Status::Ok);
  ASSERT_EQ(topology.init_all(1024), Status::Ok);
  RateGroup g("10Hz", 10);
  // 300 units per cycle, 10 us each on the simulated clock: 3 ms per cycle.
  ASSERT_EQ(g.add(job, 5000000, 300, 10000), Status::Ok);
  Scheduler scheduler(clock, kPeriod);
  ASSERT_EQ(scheduler.add_group(g), Status::Ok);
  scheduler.start(0);
  scheduler.run_until_ns(100 * kPeriod);
  EXPECT_TRUE(job.finished);
  EXPECT_EQ(job.done(), 1000u);
  EXPECT_EQ(job.finished_at_tick, 30u);  // cycles at ticks 0,10,20 do 300 each; tick 30 the last 100
  EXPECT_EQ(g.member_stats(0).max_units, 300u);
  EXPECT_EQ(g.member_stats(0).max_ns, 3000000);
  EXPECT_EQ(g.member_stats(0).over_budget, 0u);
  EXPECT_EQ(scheduler.deadline_overruns(), 0u);
}

TEST(Scheduler, RejectsBadConfiguration) {
  SimClock clock(0);
  RateGroup zero("bad", 0);
  RateGroup off("bad", 4, 4);
  Scheduler scheduler(clock, kPeriod);
  EXPECT_EQ(scheduler.add_group(zero), Status::InvalidArgument);
  EXPECT_EQ(scheduler.add_group(off), Status::InvalidArgument);
}

TEST(SchedulerDeathTest, RunningBeforeStartAsserts) {
  SimClock clock(0);
  Scheduler scheduler(clock, kPeriod);
  EXPECT_DEATH(scheduler.run_next_tick(), "assertion failed");
}

}  // namespace slipnav
