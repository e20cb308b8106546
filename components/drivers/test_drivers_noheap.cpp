// No heap after init on the CAN decode path: a scheduler-driven topology (simulated nodes feeding
// the bus every tick -> CanRouter -> wheel-encoder and IMU drivers -> drive-command publisher)
// runs 3 simulated seconds with the counting allocator armed, including malformed, repeated and
// unknown frames and a stale period, and must make zero allocations.
#include <gtest/gtest.h>

#include <memory>

#include "components/drivers/test/DriverTestRig.hpp"
#include "components/framework/Scheduler.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

// Simulated rover nodes: every tick six wheel frames, three IMU frames, every 2nd tick the
// suspension frame, every 10th a heartbeat; every 7th tick a corrupted frame and an unknown id.
class NodeSimulator final : public Component {
 public:
  explicit NodeSimulator(TestCanBus& bus) : Component("node_sim"), bus_(bus) {
    for (int i = 0; i < 6; ++i) {
      wheels_[i].wheel = i;
      wheels_[i].rate_rad_s = 1.0 + 0.1 * i;
      wheels_[i].tick_offset = 16777216.0 - 1000;
    }
  }
  std::size_t object_bytes() const override { return sizeof(*this); }

 protected:
  Status on_init(const InitContext&) override { return Status::Ok; }
  void on_step(const CycleContext& ctx) override {
    const std::int64_t t = ctx.now_ns;
    const bool silent = ctx.tick >= 150 && ctx.tick < 170;  // 200 ms outage: drivers go stale
    if (silent) return;
    for (auto& w : wheels_) (void)bus_.inject(w.frame(t, 0.01));
    CanFrame imu[3];
    testrig::imu_frames(0.05, -0.02, counter_, t, imu);
    for (auto& f : imu) (void)bus_.inject(f);
    if (ctx.tick % 2 == 0) {
      rover_can::SuspensionMsg s;
      s.rocker_rad = 0.01;
      s.counter = counter_;
      CanFrame f;
      (void)rover_can::encode_suspension(s, f);
      f.stamp_ns = t;
      (void)bus_.inject(f);
    }
    if (ctx.tick % 10 == 0) {
      rover_can::HeartbeatMsg hb;
      hb.node = rover_can::node::kImu;
      hb.state = rover_can::NodeState::Operational;
      hb.counter = counter_;
      CanFrame f;
      (void)rover_can::encode_heartbeat(hb, f);
      f.stamp_ns = t;
      (void)bus_.inject(f);
    }
    if (ctx.tick % 7 == 0) {
      CanFrame bad = imu[0];
      bad.data[3] ^= 0x10;  // bad checksum (and a repeated counter for the next good one? no: dropped)
      (void)bus_.inject(bad);
      CanFrame unknown = imu[1];
      unknown.id = 0x6AB;
      (void)bus_.inject(unknown);
      (void)bus_.inject(imu[1]);  // a duplicate: repeated counter
    }
    counter_ = static_cast<std::uint8_t>((counter_ + 1) & 15);
  }

 private:
  TestCanBus& bus_;
  testrig::WheelNode wheels_[6];
  std::uint8_t counter_ = 0;
};

TEST(DriversNoHeap, DecodePathMakesNoAllocationsAfterInit) {
  ASSERT_TRUE(heap::counting_works()) << "the counting allocator is not interposed";
  auto rig = std::make_unique<testrig::Rig>();
  auto sim = std::make_unique<NodeSimulator>(rig->bus);
  ASSERT_EQ(rig->wheels.attach(rig->router), Status::Ok);
  ASSERT_EQ(rig->imu.attach(rig->router), Status::Ok);
  ASSERT_EQ(rig->router.watch_node(rover_can::node::kImu), Status::Ok);
  ASSERT_EQ(rig->topology.add(*sim), Status::Ok);
  ASSERT_EQ(rig->topology.add(rig->router), Status::Ok);
  ASSERT_EQ(rig->topology.add(rig->wheels), Status::Ok);
  ASSERT_EQ(rig->topology.add(rig->imu), Status::Ok);
  ASSERT_EQ(rig->topology.add(rig->publisher), Status::Ok);
  ASSERT_EQ(rig->topology.init_all(4096), Status::Ok);
  RateGroup fast("100Hz", 1);
  ASSERT_EQ(fast.add(*sim, 5000000), Status::Ok);
  ASSERT_EQ(fast.add(rig->router, 5000000, 0, 256), Status::Ok);
  ASSERT_EQ(fast.add(rig->wheels, 5000000), Status::Ok);
  ASSERT_EQ(fast.add(rig->imu, 5000000), Status::Ok);
  ASSERT_EQ(fast.add(rig->publisher, 5000000), Status::Ok);
  Scheduler scheduler(rig->clock, 10000000);
  ASSERT_EQ(scheduler.add_group(fast), Status::Ok);
  DriveCommand cmd;
  cmd.forward_mps = 0.2;
  cmd.valid = true;
  scheduler.start(0);
  std::uint64_t allocations = 0;
  {
    heap::ScopedCount count;
    for (int s = 0; s < 3; ++s) {
      cmd.stamp_ns = rig->clock.now_ns();
      (void)rig->publisher.set_command(cmd, static_cast<std::uint16_t>(s));
      scheduler.run_until_ns((s + 1) * 1000000000LL);
      Event e;
      while (rig->events.pop(e)) {
      }
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  // The path really ran, including its error branches.
  EXPECT_GT(rig->wheels.counters(0).frames, 250u);
  EXPECT_GT(rig->imu.counters().samples, 250u);
  EXPECT_GT(rig->router.stats().malformed, 30u);
  EXPECT_GT(rig->router.stats().unknown_id, 30u);
  EXPECT_GT(rig->imu.counters().repeats, 30u);
  EXPECT_EQ(rig->wheels.counters(0).stale_events, 1u);
  EXPECT_GE(rig->imu.counters().stale_events, 1u);
  EXPECT_GT(rig->publisher.stats().commands_sent, 50u);
  EXPECT_TRUE(rig->wheels.state().valid[5]);
}

}  // namespace
}  // namespace slipnav
