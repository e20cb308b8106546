// Stream format: candump lines, recorder -> reader round trip, damaged streams, player order.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "platform/os/Clock.hpp"
#include "sim_io/stream/Candump.hpp"
#include "sim_io/stream/StreamIo.hpp"
#include "sim_io/stream/StreamPlayer.hpp"

using namespace slipnav;
using namespace slipnav::stream;

namespace {
// Removes this process's temporary stream directories when the tests end.
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    const std::string cmd = "rm -rf /tmp/slipnav_test_stream_" + std::to_string(::getpid()) + "_*";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "cleanup failed: %s\n", cmd.c_str());
  }
};
const ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);
}  // namespace

namespace {

std::string temp_dir(const char* name) {
  std::string d = std::string("/tmp/slipnav_test_stream_") + std::to_string(::getpid()) + "_" + name;
  std::string cmd = "rm -rf '" + d + "'";
  if (std::system(cmd.c_str()) != 0) return d;
  return d;
}

constexpr int kW = 32, kH = 24;

void fill_image(std::vector<std::uint8_t>& buf, int seed) {
  buf.resize(kW * kH * 3);
  for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = static_cast<std::uint8_t>((i * 7 + seed * 31) & 0xFF);
}

CanFrame frame(std::uint32_t id, std::int64_t stamp, std::uint8_t dlc, std::uint8_t first) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (int i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(first + i);
  f.stamp_ns = stamp;
  return f;
}

// A small valid stream: 20 CAN frames every 10 ms, 4 image pairs every 50 ms, 10 poses.
StreamMeta write_small_stream(const std::string& dir) {
  StreamMeta m;
  m.source = "test";
  m.scenario = "unit";
  m.seed = 42;
  m.start_ns = 1000000000000LL;
  m.camera.width = kW;
  m.camera.height = kH;
  m.camera.rate_hz = 20;
  m.rover.kind = RoverModel::Kind::DifferentialDrive;
  m.rover.wheel_count = 2;
  m.rover.wheel_radius_m = 0.125;
  m.has_goal = true;
  m.goal_x_m = 3.5;
  m.goal_y_m = -1.25;
  m.has_truth = true;
  m.class_names = {"soil", "sand"};
  StereoCalibration c;
  c.width = kW;
  c.height = kH;
  const double K[9] = {30, 0, 15.5, 0, 30, 11.5, 0, 0, 1};
  std::copy(K, K + 9, c.K1);
  std::copy(K, K + 9, c.K2);
  c.T[0] = -0.25;
  c.rover_from_left.t = Eigen::Vector3d(0.1, 0.125, 1.3);
  c.rover_from_left.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  c.rover_from_right = c.rover_from_left;
  c.rover_from_right.t.y() = -0.125;
  StreamRecorder rec;
  std::string err;
  EXPECT_TRUE(rec.open(dir, m, c, &err)) << err;
  std::vector<std::uint8_t> l, r;
  for (int i = 0; i < 20; ++i) {
    const std::int64_t t = m.start_ns + i * 10000000LL;
    EXPECT_TRUE(rec.record_can(frame(0x200 + (i % 3), t, static_cast<std::uint8_t>(i % 9), static_cast<std::uint8_t>(i))));
    if (i % 5 == 0) {
      fill_image(l, i);
      fill_image(r, i + 100);
      EXPECT_TRUE(rec.record_images(t, ConstImageU8(l.data(), kW, kH, kW * 3, 3), ConstImageU8(r.data(), kW, kH, kW * 3, 3)));
    }
    if (i % 2 == 0) {
      Pose3 p;
      p.stamp_ns = t;
      p.t = Eigen::Vector3d(0.01 * i, -0.02 * i, 0.5);
      p.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitZ()));
      EXPECT_TRUE(rec.record_pose(p));
    }
  }
  EXPECT_TRUE(rec.close());
  return m;
}

bool has_fault(const std::vector<StreamFault>& faults, const std::string& file, int line, const std::string& word) {
  for (const StreamFault& f : faults) {
    if (f.file == file && (line < 0 || f.line == line) && f.message.find(word) != std::string::npos) return true;
  }
  return false;
}

std::string dump(const std::vector<StreamFault>& faults) {
  std::string s;
  for (const auto& f : faults) s += f.str() + "\n";
  return s;
}

void replace_line(const std::string& path, int line, const std::string& text) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l)) lines.push_back(l);
  in.close();
  lines[static_cast<std::size_t>(line - 1)] = text;
  std::ofstream out(path);
  for (const auto& x : lines) out << x << "\n";
}

std::string line_of(const std::string& path, int line) {
  std::ifstream in(path);
  std::string l;
  for (int i = 0; i < line && std::getline(in, l); ++i) {
  }
  return l;
}

struct RecordingSink : ReplaySink {
  std::vector<std::int64_t> stamps;
  std::vector<char> kinds;
  std::vector<std::uint8_t> first_pixel;
  void on_can_frame(const CanFrame& f) override {
    stamps.push_back(f.stamp_ns);
    kinds.push_back('c');
  }
  void on_stereo(StereoSlot& s) override {
    stamps.push_back(s.stamp_ns);
    kinds.push_back('i');
    first_pixel.push_back(s.left.data[0]);
    s.state = StereoSlot::State::Free;
  }
};

struct Slots {
  std::vector<std::uint8_t> mem;
  std::vector<StereoSlot> slots;
  explicit Slots(std::size_t n) : mem(n * 2 * kW * kH * 3), slots(n) {
    for (std::size_t i = 0; i < n; ++i) {
      slots[i].left = ImageU8{&mem[(2 * i) * kW * kH * 3], kW, kH, kW * 3, 3};
      slots[i].right = ImageU8{&mem[(2 * i + 1) * kW * kH * 3], kW, kH, kW * 3, 3};
    }
  }
};

}  // namespace

TEST(StreamCandump, FormatsAndParsesEveryFrameKind) {
  CanFrame f = frame(0x123, 1436509052249713000LL, 4, 0xDE);
  char line[80];
  ASSERT_GT(format_candump_line(f, "can0", line, sizeof line), 0u);
  EXPECT_STREQ(line, "(1436509052.249713) can0 123#DEDFE0E1");
  CanFrame g;
  ASSERT_EQ(parse_candump_line(line, g), Status::Ok);
  EXPECT_EQ(g, f);
  f.extended = true;
  f.id = 0x1ABCDEF0;
  ASSERT_GT(format_candump_line(f, "can1", line, sizeof line), 0u);
  EXPECT_STREQ(line, "(1436509052.249713) can1 1ABCDEF0#DEDFE0E1");
  ASSERT_EQ(parse_candump_line(line, g), Status::Ok);
  EXPECT_EQ(g, f);
  CanFrame r;
  r.id = 0x7FF;
  r.remote = true;
  r.stamp_ns = 5000;
  ASSERT_GT(format_candump_line(r, "can0", line, sizeof line), 0u);
  EXPECT_STREQ(line, "(0000000000.000005) can0 7FF#R");
  ASSERT_EQ(parse_candump_line(line, g), Status::Ok);
  EXPECT_TRUE(g.remote);
  EXPECT_EQ(g.id, 0x7FFu);
  ASSERT_EQ(parse_candump_line("(1.000001) can0 20000004#0004000000000000", g), Status::Ok);
  EXPECT_TRUE(g.error);
  EXPECT_EQ(g.id, 4u);
  EXPECT_EQ(parse_candump_line("", g), Status::Empty);
  for (const char* bad : {"garbage", "(1.0 can0 123#00", "(1.000001) can0 12#00", "(1.000001) can0 123#0",
                          "(1.000001) can0 123#001122334455667788", "(1.000001) can0 123#00 junk", "(x.1) can0 123#",
                          "(1.000001) can0 800#00"}) {
    EXPECT_EQ(parse_candump_line(bad, g), Status::BadData) << bad;
  }
}

TEST(StreamFormat, RoundTripRecorderToReader) {
  const std::string dir = temp_dir("roundtrip");
  const StreamMeta m = write_small_stream(dir);
  StreamData d;
  ReadOptions opt;
  opt.decode_images = true;
  ASSERT_TRUE(read_stream(dir, d, opt));
  EXPECT_TRUE(d.faults.empty()) << dump(d.faults);
  EXPECT_EQ(d.meta.format_version, kStreamFormatVersion);
  EXPECT_EQ(d.meta.source, "test");
  EXPECT_EQ(d.meta.scenario, "unit");
  EXPECT_EQ(d.meta.seed, 42u);
  EXPECT_EQ(d.meta.start_ns, m.start_ns);
  EXPECT_EQ(d.meta.duration_ns, 190000000);
  EXPECT_EQ(d.meta.rover.kind, RoverModel::Kind::DifferentialDrive);
  EXPECT_EQ(d.meta.rover.wheel_count, 2);
  EXPECT_DOUBLE_EQ(d.meta.rover.wheel_radius_m, 0.125);
  EXPECT_EQ(d.meta.camera.width, kW);
  EXPECT_TRUE(d.meta.has_goal);
  EXPECT_DOUBLE_EQ(d.meta.goal_x_m, 3.5);
  EXPECT_DOUBLE_EQ(d.meta.goal_y_m, -1.25);
  EXPECT_EQ(d.meta.class_names, (std::vector<std::string>{"soil", "sand"}));
  ASSERT_TRUE(d.has_calibration);
  EXPECT_DOUBLE_EQ(d.calibration.K1[0], 30);
  EXPECT_DOUBLE_EQ(d.calibration.K2[5], 11.5);
  EXPECT_DOUBLE_EQ(d.calibration.T[0], -0.25);
  EXPECT_NEAR(d.calibration.rover_from_left.t.y(), 0.125, 1e-12);
  EXPECT_NEAR(d.calibration.rover_from_left.q.angularDistance(
                  Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()))), 0, 1e-9);
  ASSERT_EQ(d.can.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(d.can[i], frame(0x200 + (i % 3), m.start_ns + i * 10000000LL, static_cast<std::uint8_t>(i % 9),
                              static_cast<std::uint8_t>(i)));
  }
  ASSERT_EQ(d.images.size(), 4u);
  EXPECT_EQ(d.images[1].stamp_ns, m.start_ns + 50000000);
  ASSERT_EQ(d.poses.size(), 10u);
  EXPECT_EQ(d.poses[3].stamp_ns, m.start_ns + 60000000);
  EXPECT_NEAR(d.poses[3].t.x(), 0.06, 1e-9);
  EXPECT_NEAR(d.poses[3].yaw_rad(), 0.3, 1e-8);
  // Pixels survive the PNG round trip exactly.
  Slots slots(2);
  StreamPlayer player;
  ASSERT_TRUE(player.open(dir));
  ASSERT_EQ(player.prefetch(m.start_ns, slots.slots.data(), 2), 1u);
  std::vector<std::uint8_t> expect;
  fill_image(expect, 0);
  EXPECT_EQ(std::vector<std::uint8_t>(slots.slots[0].left.data, slots.slots[0].left.data + expect.size()), expect);
  fill_image(expect, 100);
  EXPECT_EQ(std::vector<std::uint8_t>(slots.slots[0].right.data, slots.slots[0].right.data + expect.size()), expect);
}

TEST(StreamFormat, MissingStreamYamlIsFatalAndNamed) {
  const std::string dir = temp_dir("noyaml");
  write_small_stream(dir);
  std::remove((dir + "/stream.yaml").c_str());
  StreamData d;
  EXPECT_FALSE(read_stream(dir, d));
  ASSERT_FALSE(d.faults.empty());
  EXPECT_TRUE(d.faults[0].fatal);
  EXPECT_EQ(d.faults[0].file, "stream.yaml");
  EXPECT_NE(d.faults[0].str().find("stream.yaml: missing"), std::string::npos) << d.faults[0].str();
}

TEST(StreamFormat, WrongVersionRefusedWithLine) {
  const std::string dir = temp_dir("version");
  write_small_stream(dir);
  replace_line(dir + "/stream.yaml", 2, "format_version: 99");
  StreamData d;
  EXPECT_FALSE(read_stream(dir, d));
  EXPECT_TRUE(has_fault(d.faults, "stream.yaml", 2, "version 99")) << dump(d.faults);
}

TEST(StreamFormat, DamagedFilesGiveFileAndLineAndKeepTheRest) {
  const std::string dir = temp_dir("damaged");
  write_small_stream(dir);
  replace_line(dir + "/can.log", 4, "(0000001000.030000) can0 2G0#00");    // bad hex
  const std::string l9 = line_of(dir + "/can.log", 9);
  replace_line(dir + "/can.log", 9, "(0000000999.000000) can0 201#00");   // goes back in time
  replace_line(dir + "/images.csv", 3, "not,a");                          // bad line (2nd pair)
  replace_line(dir + "/pose.txt", 5, "1000.000000000 1 2 3 0 0 0");       // 7 numbers
  replace_line(dir + "/pose.txt", 8, "999.0 0 0 0 0 0 0 1");              // backwards
  std::remove((dir + "/images/right/000003.png").c_str());                // missing image
  std::remove((dir + "/calibration.yaml").c_str());
  StreamData d;
  ASSERT_TRUE(read_stream(dir, d));
  EXPECT_TRUE(has_fault(d.faults, "can.log", 4, "not a candump")) << dump(d.faults);
  EXPECT_TRUE(has_fault(d.faults, "can.log", 9, "before the previous")) << dump(d.faults);
  EXPECT_TRUE(has_fault(d.faults, "images.csv", 3, "expected 'stamp_ns,left,right'")) << dump(d.faults);
  EXPECT_TRUE(has_fault(d.faults, "images.csv", 5, "images/right/000003.png")) << dump(d.faults);
  EXPECT_TRUE(has_fault(d.faults, "pose.txt", 5, "expected")) << dump(d.faults);
  EXPECT_TRUE(has_fault(d.faults, "pose.txt", 8, "not after")) << dump(d.faults);
  EXPECT_TRUE(has_fault(d.faults, "calibration.yaml", 0, "missing")) << dump(d.faults);
  EXPECT_FALSE(d.has_calibration);
  EXPECT_EQ(d.can.size(), 18u);
  EXPECT_EQ(d.images.size(), 2u);
  EXPECT_EQ(d.poses.size(), 8u);
  for (std::size_t i = 1; i < d.can.size(); ++i) EXPECT_LE(d.can[i - 1].stamp_ns, d.can[i].stamp_ns);
  (void)l9;
}

TEST(StreamPlayer, CorruptPngIsSkippedWithEventAndReplayContinues) {
  const std::string dir = temp_dir("corrupt");
  const StreamMeta m = write_small_stream(dir);
  {
    std::ofstream f(dir + "/images/left/000001.png", std::ios::binary | std::ios::trunc);
    f << "\x89PNG\r\n\x1a\n truncated";
  }
  EventLog events;
  PlayerOptions opt;
  opt.events = &events;
  opt.component_id = 7;
  StreamPlayer player;
  ASSERT_TRUE(player.open(dir, opt));
  Slots slots(2);
  RecordingSink sink;
  for (std::int64_t t = m.start_ns; t <= m.start_ns + 200000000; t += 10000000) {
    player.prefetch(t, slots.slots.data(), 2);
    player.deliver(t, sink, slots.slots.data(), 2);
  }
  EXPECT_TRUE(player.finished());
  EXPECT_EQ(player.stats().images_failed, 1u);
  EXPECT_EQ(player.stats().images_delivered, 3u);
  EXPECT_EQ(player.stats().can_delivered, 20u);
  EXPECT_TRUE(has_fault(player.faults(), "images.csv", 3, "images/left/000001.png")) << dump(player.faults());
  bool saw = false;
  Event e;
  while (events.pop(e)) saw = saw || (e.code == event_id(7 << 8, stream::event_code::kStreamImageDropped) && e.args[0] == 1 && e.component == 7);
  EXPECT_TRUE(saw);
}

TEST(StreamPlayer, DeliversInStampOrderCanFirstOnTiesAndIsRepeatable) {
  const std::string dir = temp_dir("order");
  const StreamMeta m = write_small_stream(dir);
  StreamPlayer player;
  ASSERT_TRUE(player.open(dir));
  Slots slots(3);
  std::vector<std::int64_t> first_run;
  for (int run = 0; run < 2; ++run) {
    RecordingSink sink;
    for (std::int64_t t = m.start_ns - 10000000; t <= m.start_ns + 300000000; t += 25000000) {
      player.prefetch(t, slots.slots.data(), 3);
      player.deliver(t, sink, slots.slots.data(), 3);
    }
    ASSERT_EQ(sink.stamps.size(), 24u);
    for (std::size_t i = 1; i < sink.stamps.size(); ++i) {
      EXPECT_LE(sink.stamps[i - 1], sink.stamps[i]);
      if (sink.stamps[i - 1] == sink.stamps[i]) {
        EXPECT_EQ(sink.kinds[i - 1], 'c');
        EXPECT_EQ(sink.kinds[i], 'i');
      }
    }
    if (run == 0) first_run = sink.stamps;
    else EXPECT_EQ(sink.stamps, first_run);
    player.rewind();
  }
}

TEST(StreamPlayer, NoFreeSlotDropsAndCounts) {
  const std::string dir = temp_dir("slots");
  const StreamMeta m = write_small_stream(dir);
  StreamPlayer player;
  ASSERT_TRUE(player.open(dir));
  Slots slots(1);
  // Decode everything at once into one slot: only the first fits, three are dropped, replay goes on.
  EXPECT_EQ(player.prefetch(m.start_ns + 1000000000, slots.slots.data(), 1), 1u);
  EXPECT_EQ(player.stats().images_dropped, 3u);
  RecordingSink sink;
  player.deliver(m.start_ns + 1000000000, sink, slots.slots.data(), 1);
  EXPECT_EQ(player.stats().images_delivered, 1u);
  EXPECT_EQ(player.stats().can_delivered, 20u);
  EXPECT_TRUE(player.finished());
}

TEST(StreamCanBus, ReturnsOnlyDueFramesThroughFilters) {
  constexpr std::int64_t kUs = 1000;  // candump stamps are microseconds
  std::vector<CanFrame> frames{frame(0x100, 10 * kUs, 1, 0), frame(0x200, 20 * kUs, 1, 0),
                               frame(0x201, 30 * kUs, 1, 0)};
  StreamCanBus bus(frames);
  CanFrame f;
  EXPECT_EQ(bus.receive(f, 5 * kUs), Status::Empty);
  EXPECT_EQ(bus.receive(f, 10 * kUs), Status::Ok);
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_EQ(f.stamp_ns, 10 * kUs);
  EXPECT_EQ(bus.receive(f, 15 * kUs), Status::Empty);
  const CanFilter filt{0x201, 0x7FF, false};
  ASSERT_EQ(bus.set_filters(&filt, 1), Status::Ok);
  EXPECT_EQ(bus.receive(f, 100 * kUs), Status::Ok);
  EXPECT_EQ(f.id, 0x201u);
  EXPECT_EQ(bus.stats().filtered, 1u);
  EXPECT_TRUE(bus.finished());
}

// An error frame in the stream drives the bus state as on SocketCAN (it is not a data frame).
TEST(StreamCanBus, ErrorFramesDriveTheBusState) {
  std::vector<CanFrame> frames{frame(0x100, 1000, 1, 0)};
  CanFrame err;
  err.error = true;
  err.id = 0x040;  // CAN_ERR_BUSOFF
  err.dlc = 8;
  err.stamp_ns = 2000;
  frames.push_back(err);
  StreamCanBus bus(frames);
  CanFrame f;
  EXPECT_EQ(bus.receive(f, 10000), Status::Ok);
  EXPECT_EQ(bus.receive(f, 10000), Status::Empty);  // the error frame is not delivered
  EXPECT_EQ(bus.state(), CanBusState::BusOff);
  CanBusEvent e;
  EXPECT_TRUE(bus.poll_event(e));
}

TEST(ReplayPacer, RateOnePacesToWallTimeAndZeroDoesNot) {
  MonotonicClock wall;
  ReplayPacer fast(0.0, 0);
  std::int64_t t0 = wall.now_ns();
  fast.pace(0);
  fast.pace(10000000000LL);  // 10 s of stream time, no pacing
  EXPECT_LT(wall.now_ns() - t0, 1000000000LL);
  ReplayPacer paced(50.0, 1000);  // 50x real time: 1 s of stream = 20 ms of wall time
  t0 = wall.now_ns();
  paced.pace(1000);
  paced.pace(1000 + 1000000000LL);
  EXPECT_GE(wall.now_ns() - t0, 19000000LL);
}
