// libFuzzer target: the candump -L reader, line parser, formatter and the log replay bus.
// Properties checked on every input (a violation traps, so libFuzzer reports it):
//   - nothing crashes, reads out of bounds or loops without bound;
//   - every frame parsed re-formats into a line that parses back to the same frame and interface
//     (stamps at microsecond resolution), and formatting that again gives the identical line;
//   - the replay bus delivers exactly the reader's frames, in order, never after the deadline.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "platform/can/CanLogReplayBus.hpp"
#include "platform/can/CandumpLog.hpp"

using namespace slipnav;

namespace {
void check(bool ok) {
  if (!ok) __builtin_trap();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  candump::CandumpReader reader;
  reader.reset(text, size);
  candump::Record r;
  std::uint64_t frames = 0;
  for (std::size_t guard = 0; guard <= size + 1; ++guard) {
    const Status s = reader.next(r, nullptr, 64);
    if (s == Status::Empty) break;
    if (s == Status::Timeout) continue;
    check(s == Status::Ok);
    ++frames;
    char line[candump::kMaxLineChars];
    const std::size_t n = candump::format_line(r.frame, r.iface, line, sizeof(line));
    check(n > 0 && line[n - 1] == '\n');
    candump::Record back;
    check(candump::parse_line(line, n - 1, back) == candump::LineKind::Frame);
    CanFrame expect = r.frame;
    expect.stamp_ns = expect.stamp_ns / 1000 * 1000;
    check(back.frame == expect);
    check(std::strcmp(back.iface, r.iface) == 0);
    char again[candump::kMaxLineChars];
    const std::size_t m = candump::format_line(back.frame, back.iface, again, sizeof(again));
    check(m == n && std::memcmp(line, again, n) == 0);
  }
  check(reader.at_end());
  const candump::ReaderStats& st = reader.stats();
  check(st.frames == frames && st.frames + st.blank + st.malformed + st.unsupported == st.lines);

  // The same bytes through the replay bus: every frame delivered in file order, deadline respected.
  CanLogReplayBus bus;
  check(bus.open_memory(text, size) == Status::Ok);
  candump::CandumpReader ref;
  ref.reset(text, size);
  std::uint64_t delivered = 0;
  std::int64_t deadline = INT64_MIN;
  for (std::size_t guard = 0; guard <= 2 * size + 2; ++guard) {
    std::int64_t next = 0;
    if (!bus.next_stamp_ns(next)) {
      if (bus.finished()) break;
      continue;
    }
    CanFrame f;
    if (next > deadline) {
      check(bus.receive(f, deadline) == Status::Empty);
      deadline = next;
    }
    if (bus.receive(f, deadline) != Status::Ok) continue;  // error frames are not delivered
    check(f.stamp_ns <= deadline);
    candump::Record e;
    while (ref.next(e, nullptr, size + 1) == Status::Ok && e.frame.error) {
    }
    check(f == e.frame);
    ++delivered;
  }
  check(bus.stats().rx_frames == delivered);
  return 0;
}
