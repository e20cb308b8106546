// Allocation-free, repeatable replay of a simulated stream through the player (flight side).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "platform/alloc/CountingAllocator.hpp"
#include "platform/os/Clock.hpp"
#include "platform/rover_can/RoverMessages.hpp"
#include "sim_io/sim/Simulator.hpp"
#include "sim_io/stream/StreamPlayer.hpp"

using namespace slipnav;

namespace {
std::string temp_dir(const std::string& name) {
  const std::string d = "/tmp/slipnav_test_simreplay_" + std::to_string(::getpid()) + "_" + name;
  const std::string cmd = "rm -rf '" + d + "'";
  if (std::system(cmd.c_str()) != 0) ADD_FAILURE() << cmd;
  return d;
}
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    const std::string cmd = "rm -rf /tmp/slipnav_test_simreplay_" + std::to_string(::getpid()) + "_*";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "cleanup failed: %s\n", cmd.c_str());
  }
};
const ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);
sim::SimConfig small_config(const std::string& scenario, std::uint64_t seed, double duration_s, const std::string& out) {
  sim::SimConfig c;
  c.scenario = scenario;
  c.seed = seed;
  c.duration_s = duration_s;
  c.out_dir = out;
  return c;
}
}  // namespace

namespace {
// A flight-side sink: decodes CAN with the rover codecs into fixed state and checksums pixels.
struct DecodingSink : stream::ReplaySink {
  WheelState wheels;
  ImuSample imu;
  std::uint64_t frames = 0, pairs = 0, bad = 0, checksum = 1469598103934665603ull;
  void on_can_frame(const CanFrame& f) override {
    ++frames;
    rover_can::WheelEncoderMsg w;
    rover_can::ImuGravityMsg g;
    rover_can::DriveCommandMsg c;
    if (ok(rover_can::decode_wheel_encoder(f, w))) {
      wheels.angle_rad[w.wheel] = w.ticks;
      wheels.valid[w.wheel] = true;
    } else if (ok(rover_can::decode_imu_gravity(f, g))) {
      imu.gravity_dir[2] = g.gravity_dir[2];
    } else if (!ok(rover_can::decode_drive_command(f, c)) &&
               rover_can::classify(f.id) == rover_can::MessageKind::Unknown) {
      ++bad;
    }
    checksum = (checksum ^ f.data[0]) * 1099511628211ull;
  }
  void on_stereo(stream::StereoSlot& s) override {
    ++pairs;
    for (int i = 0; i < s.left.width; i += 7) checksum = (checksum ^ s.left.row(s.left.height / 2)[i]) * 1099511628211ull;
    s.state = stream::StereoSlot::State::Free;
  }
};
}  // namespace

TEST(SimulatorReplay, SimulatedStreamReplaysWithoutHeapOnTheFlightSide) {
  ASSERT_TRUE(heap::counting_works());
  const std::string dir = temp_dir("replay");
  sim::SimResult res;
  ASSERT_TRUE(sim::simulate(small_config("mars-yard", 9, 5.0, dir), res)) << res.error;
  stream::StreamPlayer player;
  ASSERT_TRUE(player.open(dir));
  const auto& cam = player.data().meta.camera;
  constexpr int kSlots = 3;
  std::vector<std::uint8_t> mem(static_cast<std::size_t>(kSlots) * 2 * cam.width * cam.height * cam.channels);
  stream::StereoSlot slots[kSlots];
  const std::size_t plane = static_cast<std::size_t>(cam.width) * cam.height * cam.channels;
  for (int i = 0; i < kSlots; ++i) {
    slots[i].left = ImageU8{&mem[(2 * i) * plane], cam.width, cam.height, cam.width * cam.channels, cam.channels};
    slots[i].right = ImageU8{&mem[(2 * i + 1) * plane], cam.width, cam.height, cam.width * cam.channels, cam.channels};
  }
  std::uint64_t sums[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    DecodingSink sink;
    std::uint64_t allocations = 0;
    SimClock sim_clock(player.start_ns());
    for (int tick = 0; !player.finished() && tick < 100000; ++tick) {
      const std::int64_t t = sim_clock.now_ns();
      player.prefetch(t, slots, kSlots);  // I/O side (PNG decode allocates; not the flight thread)
      {
        heap::ScopedCount count;  // flight side: the delivery path
        player.deliver(t, sink, slots, kSlots);
        allocations += count.allocations();
      }
      sim_clock.advance_ns(10000000);
    }
    EXPECT_EQ(allocations, 0u);
    EXPECT_EQ(sink.frames, player.data().can.size());
    EXPECT_EQ(sink.pairs, res.images);
    EXPECT_EQ(sink.bad, 0u);
    EXPECT_EQ(player.stats().images_failed + player.stats().images_dropped, 0u);
    sums[run] = sink.checksum;
    player.rewind();
  }
  EXPECT_EQ(sums[0], sums[1]) << "replay is not repeatable";
}
