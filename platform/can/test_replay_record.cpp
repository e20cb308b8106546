// Log replay on the simulated clock (deadline semantics, time offset, alignment, interface
// selection, error frames, malformed lines) and the recorder: round trip byte-identical, nothing lost
// on shutdown, the recording wrapper, a full buffer flushed mid-run.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "platform/can/CanLogRecorder.hpp"
#include "platform/can/CanLogReplayBus.hpp"
#include "platform/can/LoopbackCanBus.hpp"

namespace slipnav {
namespace {

std::string temp_path(const char* name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr ? dir : "/tmp") + "/slipnav_can_" + std::to_string(::getpid()) + "_" + name;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_all(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

const char kLog[] =
    "(1000.000000) can0 100#01\n"
    "(1000.010000) can0 12345678#0203\n"
    "(1000.010000) can1 200#04\n"
    "(1000.020000) can0 20000040#0000000000000000\n"
    "not a frame\n"
    "(1000.030000) can0 101#R2\n";

TEST(Replay, DeliversFramesWhoseSimulatedStampIsDue) {
  SimClock clock(0);
  CanLogReplayBus bus;
  CanLogReplayConfig cfg;
  cfg.time_offset_ns = -1000 * 1000000000LL;  // log second 1000 -> simulated 0
  ASSERT_EQ(bus.open_memory(kLog, sizeof(kLog) - 1, cfg), Status::Ok);
  CanFrame out;
  ASSERT_EQ(bus.receive(out, clock.now_ns()), Status::Ok);
  EXPECT_EQ(out.id, 0x100u);
  EXPECT_EQ(out.stamp_ns, 0);
  EXPECT_EQ(bus.receive(out, clock.now_ns()), Status::Empty);
  clock.advance_ns(9999999);
  EXPECT_EQ(bus.receive(out, clock.now_ns()), Status::Empty);  // due at 10 ms, not yet
  clock.advance_ns(1);
  ASSERT_EQ(bus.receive(out, clock.now_ns()), Status::Ok);
  EXPECT_TRUE(out.extended);
  EXPECT_EQ(out.stamp_ns, 10000000);
  ASSERT_EQ(bus.receive(out, clock.now_ns()), Status::Ok);
  EXPECT_EQ(out.id, 0x200u);
  EXPECT_EQ(bus.state(), CanBusState::ErrorActive);
  clock.advance_ns(20000000);  // 30 ms: the error frame (not delivered) and the remote frame
  ASSERT_EQ(bus.receive(out, clock.now_ns()), Status::Ok);
  EXPECT_TRUE(out.remote);
  EXPECT_EQ(out.dlc, 2);
  EXPECT_EQ(bus.state(), CanBusState::BusOff);
  EXPECT_EQ(bus.receive(out, 1LL << 62), Status::Empty);
  EXPECT_TRUE(bus.finished());
  EXPECT_EQ(bus.stats().rx_frames, 4u);
  EXPECT_EQ(bus.stats().rx_errors, 1u);
  EXPECT_EQ(bus.stats().error_frames, 1u);
  EXPECT_EQ(bus.stats().bus_off_events, 1u);
  EXPECT_EQ(bus.log_stats().last_error_line, 5u);
  bool saw_malformed = false;
  CanBusEvent e;
  while (bus.poll_event(e)) saw_malformed |= e.kind == CanBusEventKind::LogMalformedLine && e.a0 == 5;
  EXPECT_TRUE(saw_malformed);
}

TEST(Replay, AlignFirstFrameInterfaceAndFilters) {
  CanLogReplayBus bus;
  CanLogReplayConfig cfg;
  cfg.align_first_frame = true;
  cfg.first_frame_ns = 5000;
  cfg.iface = "can1";
  ASSERT_EQ(bus.open_memory(kLog, sizeof(kLog) - 1, cfg), Status::Ok);
  std::int64_t next = 0;
  ASSERT_TRUE(bus.next_stamp_ns(next));
  EXPECT_EQ(next, 5000);
  CanFrame out;
  EXPECT_EQ(bus.receive(out, 4999), Status::Empty);
  ASSERT_EQ(bus.receive(out, 5000), Status::Ok);
  EXPECT_EQ(out.id, 0x200u);
  EXPECT_EQ(bus.receive(out, 1LL << 62), Status::Empty);
  EXPECT_EQ(bus.other_iface_frames(), 4u);

  CanLogReplayBus filtered;
  ASSERT_EQ(filtered.open_memory(kLog, sizeof(kLog) - 1), Status::Ok);
  CanFilter f;
  f.id = 0x100;
  f.mask = 0x7FF;
  ASSERT_EQ(filtered.set_filters(&f, 1), Status::Ok);
  std::vector<std::uint32_t> ids;
  while (filtered.receive(out, 1LL << 62) == Status::Ok) ids.push_back(out.id);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(ids[0], 0x100u);
  EXPECT_EQ(filtered.stats().filtered, 3u);
  EXPECT_EQ(filtered.send(out), Status::Ok);
  EXPECT_EQ(filtered.stats().tx_frames, 1u);
}

TEST(Replay, OpensFilesIntoArenaOrBuffer) {
  const std::string path = temp_path("replay.log");
  write_all(path, kLog);
  InitArena arena;
  ASSERT_TRUE(arena.reserve(4096));
  CanLogReplayBus bus;
  ASSERT_EQ(bus.open(path.c_str(), arena), Status::Ok);
  EXPECT_EQ(bus.log_bytes(), sizeof(kLog) - 1);
  EXPECT_EQ(bus.open(path.c_str(), arena), Status::AlreadyInitialized);
  CanLogReplayBus small;
  CanLogReplayConfig cfg;
  cfg.max_bytes = 16;
  EXPECT_EQ(small.open(path.c_str(), arena, cfg), Status::CapacityExceeded);
  char buffer[32];
  CanLogReplayBus tiny;
  EXPECT_EQ(tiny.open(path.c_str(), buffer, sizeof(buffer)), Status::CapacityExceeded);
  CanLogReplayBus missing;
  EXPECT_EQ(missing.open("/nonexistent/x.log", arena), Status::IoError);
  CanFrame out;
  EXPECT_EQ(missing.receive(out, 0), Status::NotInitialized);
  std::remove(path.c_str());
}

std::vector<CanFrame> sample_frames() {
  std::vector<CanFrame> frames;
  for (int i = 0; i < 3000; ++i) {  // larger than the recorder's buffer below: mid-run flushes
    CanFrame f;
    f.extended = i % 3 == 0;
    f.id = f.extended ? 0x1000000u + static_cast<std::uint32_t>(i) : static_cast<std::uint32_t>(i % 0x800);
    f.remote = i % 17 == 0;
    f.dlc = static_cast<std::uint8_t>(i % 9);
    if (!f.remote) {
      for (int k = 0; k < f.dlc; ++k) f.data[k] = static_cast<std::uint8_t>(i * 7 + k);
    }
    f.stamp_ns = 1700000000000000000LL + static_cast<std::int64_t>(i) * 125000;
    frames.push_back(f);
  }
  return frames;
}

TEST(Recorder, LogReplaysByteIdentically) {
  const std::string first = temp_path("rec1.log");
  const std::string second = temp_path("rec2.log");
  const std::vector<CanFrame> frames = sample_frames();
  {
    LoopbackCanBus source;
    char buffer[4096];
    CanLogRecorder recorder;
    ASSERT_EQ(recorder.open(first.c_str(), buffer, sizeof(buffer)), Status::Ok);
    RecordingCanBus rec(source, recorder, "vcan0");
    CanFrame out;
    for (const CanFrame& f : frames) {
      ASSERT_EQ(source.inject(f), Status::Ok);
      ASSERT_EQ(rec.receive(out, f.stamp_ns), Status::Ok);
      EXPECT_EQ(out, f);
    }
    EXPECT_GT(recorder.stats().flushes, 5u);
    EXPECT_GT(recorder.buffered_bytes(), 0u);  // the tail is still in memory: the destructor flushes it
  }
  const std::string log1 = read_all(first);
  std::size_t lines = 0;
  for (char c : log1) lines += c == '\n';
  EXPECT_EQ(lines, frames.size());

  // Replay the recorded log through a second recorder: identical bytes.
  {
    InitArena arena;
    ASSERT_TRUE(arena.reserve(1 << 20));
    CanLogReplayBus replay;
    ASSERT_EQ(replay.open(first.c_str(), arena), Status::Ok);
    CanLogRecorder recorder;
    ASSERT_EQ(recorder.open(second.c_str(), arena, 8192), Status::Ok);
    RecordingCanBus rec(replay, recorder, "vcan0");
    CanFrame out;
    std::size_t i = 0;
    while (rec.receive(out, 1LL << 62) == Status::Ok) {
      ASSERT_LT(i, frames.size());
      EXPECT_EQ(out, frames[i]);
      ++i;
    }
    EXPECT_EQ(i, frames.size());
    ASSERT_EQ(recorder.close(), Status::Ok);
    EXPECT_EQ(recorder.stats().frames, frames.size());
    EXPECT_EQ(recorder.stats().frames_lost, 0u);
    EXPECT_EQ(recorder.stats().bytes_written, log1.size());
  }
  EXPECT_EQ(read_all(second), log1);
  std::remove(first.c_str());
  std::remove(second.c_str());
}

TEST(Recorder, RecordsSentFramesWithClockAndRejectsBadInput) {
  const std::string path = temp_path("sent.log");
  SimClock clock(1234567000);
  LoopbackCanBus bus(&clock);
  char buffer[256];
  CanLogRecorder recorder;
  EXPECT_EQ(recorder.record(CanFrame{}, "can0"), Status::NotInitialized);
  EXPECT_EQ(recorder.open(path.c_str(), buffer, 16), Status::InvalidArgument);
  ASSERT_EQ(recorder.open(path.c_str(), buffer, sizeof(buffer)), Status::Ok);
  RecordingCanBus rec(bus, recorder, "can0", "can9", &clock);
  CanFrame f;
  f.id = 0x321;
  f.dlc = 1;
  f.data[0] = 0xAB;
  ASSERT_EQ(rec.send(f), Status::Ok);
  CanFrame bad;
  bad.id = 0x900;  // not a standard ID: refused by the bus, nothing recorded
  EXPECT_EQ(rec.send(bad), Status::InvalidArgument);
  EXPECT_EQ(recorder.record(bad, "can0"), Status::InvalidArgument);
  EXPECT_EQ(recorder.stats().format_errors, 1u);
  ASSERT_EQ(recorder.close(), Status::Ok);
  EXPECT_EQ(recorder.close(), Status::Ok);
  EXPECT_EQ(read_all(path), "(0000000001.234567) can9 321#AB\n");
  std::remove(path.c_str());
}

TEST(Recorder, UnwritableFileKeepsBytesAndCountsLoss) {
  char buffer[candump::kMaxLineChars * 2];
  CanLogRecorder recorder;
  const int fd = ::open("/dev/full", O_WRONLY);
  if (fd < 0) GTEST_SKIP() << "/dev/full not available";
  ASSERT_EQ(recorder.open_fd(fd, buffer, sizeof(buffer)), Status::Ok);
  CanFrame f;
  f.dlc = 8;
  int ok = 0;
  for (int i = 0; i < 10; ++i) ok += recorder.record(f, "can0") == Status::Ok;
  EXPECT_GE(ok, 2);
  EXPECT_GT(recorder.stats().frames_lost, 0u);
  EXPECT_GT(recorder.stats().write_errors, 0u);
  EXPECT_EQ(recorder.flush(), Status::IoError);
  EXPECT_EQ(recorder.close(), Status::IoError);
}

}  // namespace
}  // namespace slipnav
