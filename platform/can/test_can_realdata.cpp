// The real candump logs of ../shared/data/can_logs (label realdata; skipped when absent): every line
// parses, re-formatting reproduces each file byte for byte, and the replay bus delivers every frame
// in order with the recorder writing an identical log.
#include <gtest/gtest.h>
#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "platform/testing/RealData.hpp"
#include "platform/can/CanLogRecorder.hpp"
#include "platform/can/CanLogReplayBus.hpp"
#include "platform/can/CandumpLog.hpp"

namespace slipnav {
namespace {

std::string data_dir() {
  const char* env = std::getenv("SLIPNAV_DATA_DIR");
  return env != nullptr ? std::string(env) : std::string(SLIPNAV_SOURCE_DIR) + "/../shared/data";
}

std::vector<std::string> logs() {
  std::vector<std::string> out;
  const std::string dir = data_dir() + "/can_logs";
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return out;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() > 4 && name.substr(name.size() - 4) == ".log") {
      out.push_back(dir);
      out.back() += '/';
      out.back() += name;
    }
  }
  ::closedir(d);
  return out;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(CanRealData, LogsParseCompletelyAndRoundTripByteIdentically) {
  const std::vector<std::string> files = logs();
  if (files.empty()) SLIPNAV_DATA_ABSENT() << "no candump logs in " << data_dir() << "/can_logs (set SLIPNAV_DATA_DIR)";
  std::uint64_t total = 0;
  for (const std::string& path : files) {
    const std::string text = read_all(path);
    candump::CandumpReader reader;
    reader.reset(text.data(), text.size());
    std::string rebuilt;
    rebuilt.reserve(text.size());
    candump::Record r;
    char line[candump::kMaxLineChars];
    while (reader.next(r) == Status::Ok) {
      const std::size_t n = candump::format_line(r.frame, r.iface, line, sizeof(line));
      ASSERT_GT(n, 0u) << path << ":" << reader.line_number();
      rebuilt.append(line, n);
    }
    const candump::ReaderStats& s = reader.stats();
    EXPECT_EQ(s.malformed, 0u) << path << " first bad line " << s.first_error_line;
    EXPECT_EQ(s.unsupported, 0u) << path;
    EXPECT_EQ(s.frames, s.lines) << path;
    EXPECT_GT(s.frames, 100u) << path;
    EXPECT_TRUE(rebuilt == text) << path << ": re-formatted log differs";
    total += s.frames;
    std::printf("%s: %llu frames, %llu time steps backwards\n", path.c_str(),
                static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.time_backwards));
  }
  EXPECT_GT(total, 20000u);
}

TEST(CanRealData, ReplayAndRecordReproduceTheLog) {
  const std::vector<std::string> files = logs();
  if (files.empty()) SLIPNAV_DATA_ABSENT() << "no candump logs in " << data_dir() << "/can_logs";
  for (const std::string& path : files) {
    const std::string text = read_all(path);
    candump::Record first;
    std::size_t nl = text.find('\n');
    ASSERT_EQ(candump::parse_line(text.data(), nl, first), candump::LineKind::Frame);
    InitArena arena;
    ASSERT_TRUE(arena.reserve(text.size() + (1 << 16) + 128));
    CanLogReplayBus replay;
    CanLogReplayConfig cfg;
    cfg.align_first_frame = true;  // simulated time starts at 0 ...
    cfg.first_frame_ns = 0;
    ASSERT_EQ(replay.open(path.c_str(), arena, cfg), Status::Ok);
    const std::string out_path = std::string("/tmp/slipnav_can_real_") + std::to_string(::getpid()) + ".log";
    CanLogRecorder recorder;
    ASSERT_EQ(recorder.open(out_path.c_str(), arena), Status::Ok);
    // ... and the recorder writes log time again: the frames go through a shifting wrapper.
    std::int64_t t = 0;
    std::uint64_t frames = 0;
    CanFrame f;
    while (!replay.finished() && t < (1LL << 42)) {
      t += 10000000;  // 100 Hz
      while (replay.receive(f, t) == Status::Ok) {
        ASSERT_LE(f.stamp_ns, t);
        f.stamp_ns -= replay.time_offset_ns();
        ASSERT_EQ(recorder.record(f, first.iface), Status::Ok);
        ++frames;
      }
    }
    ASSERT_EQ(recorder.close(), Status::Ok);
    EXPECT_EQ(frames, replay.log_stats().frames);
    EXPECT_TRUE(read_all(out_path) == text) << path;
    std::remove(out_path.c_str());
  }
}

}  // namespace
}  // namespace slipnav
