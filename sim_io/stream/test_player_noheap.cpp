// The player's flight side (deliver + StreamCanBus::receive) makes no heap allocation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "platform/alloc/CountingAllocator.hpp"
#include "sim_io/stream/StreamIo.hpp"
#include "sim_io/stream/StreamPlayer.hpp"

using namespace slipnav;
using namespace slipnav::stream;

namespace {
struct CountingSink : ReplaySink {
  std::uint64_t frames = 0, pairs = 0, checksum = 0;
  void on_can_frame(const CanFrame& f) override {
    ++frames;
    checksum += f.id + f.data[0];
  }
  void on_stereo(StereoSlot& s) override {
    ++pairs;
    checksum += s.left.data[0] + s.right.data[5];
    s.state = StereoSlot::State::Free;
  }
};
}  // namespace

TEST(StreamPlayerNoHeap, DeliverAllocatesNothing) {
  ASSERT_TRUE(heap::counting_works());
  const std::string dir = "/tmp/slipnav_test_noheap_" + std::to_string(::getpid());
  constexpr int W = 16, H = 12;
  StreamMeta m;
  m.camera.width = W;
  m.camera.height = H;
  m.start_ns = 5000000000LL;
  StereoCalibration c;
  c.width = W;
  c.height = H;
  {
    StreamRecorder rec;
    std::string err;
    ASSERT_TRUE(rec.open(dir, m, c, &err)) << err;
    std::vector<std::uint8_t> img(W * H * 3, 9);
    for (int i = 0; i < 500; ++i) {
      CanFrame f;
      f.id = 0x200 + i % 6;
      f.dlc = 8;
      f.data[0] = static_cast<std::uint8_t>(i);
      f.stamp_ns = m.start_ns + i * 2000000LL;
      ASSERT_TRUE(rec.record_can(f));
      if (i % 50 == 0) {
        img[0] = static_cast<std::uint8_t>(i);
        ASSERT_TRUE(rec.record_images(f.stamp_ns, ConstImageU8(img.data(), W, H, W * 3, 3),
                                      ConstImageU8(img.data(), W, H, W * 3, 3)));
      }
    }
    ASSERT_TRUE(rec.close());
  }
  StreamPlayer player;
  ASSERT_TRUE(player.open(dir));
  std::vector<std::uint8_t> mem(4 * W * H * 3);
  StereoSlot slots[2];
  for (int i = 0; i < 2; ++i) {
    slots[i].left = ImageU8{&mem[(2 * i) * W * H * 3], W, H, W * 3, 3};
    slots[i].right = ImageU8{&mem[(2 * i + 1) * W * H * 3], W, H, W * 3, 3};
  }
  CountingSink sink;
  std::uint64_t allocations = 0;
  for (std::int64_t t = m.start_ns; !player.finished(); t += 10000000) {
    player.prefetch(t, slots, 2);  // I/O side: PNG decode may allocate (not counted)
    heap::ScopedCount count;       // flight side
    player.deliver(t, sink, slots, 2);
    allocations += count.allocations();
  }
  EXPECT_EQ(sink.frames, 500u);
  EXPECT_EQ(sink.pairs, 10u);
  EXPECT_EQ(allocations, 0u);

  StreamCanBus bus(player.data().can);
  std::uint64_t received = 0;
  {
    heap::ScopedCount count;
    CanFrame f;
    for (std::int64_t t = m.start_ns; t < m.start_ns + 2000000000LL; t += 10000000) {
      while (ok(bus.receive(f, t))) ++received;
    }
    EXPECT_EQ(count.allocations(), 0u);
  }
  EXPECT_EQ(received, 500u);
  const std::string cmd = "rm -rf '" + dir + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}
