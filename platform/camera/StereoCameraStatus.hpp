#pragma once
// What a stereo camera source shares with the rest of the system: where its pairs go (a
// StereoFrameSink, implemented over the flight side's handoff) and its status (atomics written by
// the camera threads, read by the flight thread's camera link monitor and the summary).
#include <atomic>
#include <cstdint>

namespace slipnav::camera {

// One image plane of a handoff slot: width * height * channels bytes, rows packed.
struct FramePlane {
  std::uint8_t* data = nullptr;
  std::int32_t width = 0;
  std::int32_t height = 0;
  std::int32_t channels = 0;
};

// The consumer of stereo pairs. Called from camera threads only, one call at a time.
class StereoFrameSink {
 public:
  virtual ~StereoFrameSink() = default;
  virtual int acquire() = 0;  // a free slot, or -1 (the pair is dropped and counted)
  virtual FramePlane left(int slot) = 0;
  virtual FramePlane right(int slot) = 0;
  virtual bool publish(int slot, std::int64_t stamp_ns) = 0;  // stamp on the run clock
};

enum class LinkState : std::uint8_t { Searching = 0, Streaming = 1, Lost = 2 };
const char* to_string(LinkState s);

struct SideStatus {
  std::atomic<std::uint8_t> state{static_cast<std::uint8_t>(LinkState::Searching)};
  std::atomic<std::uint64_t> connects{0};           // acquisitions started (the first one included)
  std::atomic<std::uint64_t> losses{0};             // camera lost (control lost or silent), torn down
  std::atomic<std::uint64_t> connect_failures{0};   // open/configure attempts that failed
  std::atomic<std::uint64_t> frames{0};             // complete frames converted
  std::atomic<std::uint64_t> frames_incomplete{0};  // buffers with a non-success status (missing packets, timeout)
  std::atomic<std::uint64_t> format_mismatches{0};  // frames of another size or pixel format (dropped)
  std::atomic<std::uint64_t> packets_resent{0};     // GVSP packets resent on request
  std::atomic<std::uint64_t> packets_missing{0};    // GVSP packets never received
  std::atomic<std::uint64_t> buffer_underruns{0};   // frames lost: no free stream buffer
  std::atomic<std::uint64_t> host_stamped{0};       // frames without a hardware timestamp
  std::atomic<std::uint64_t> clock_resets{0};       // camera clock jumps (estimate restarted)
  std::atomic<std::int64_t> clock_offset_ns{0};     // run clock minus camera clock (estimate)
  std::atomic<std::int64_t> last_frame_ns{-1};      // run-clock stamp of the last frame
};

struct StereoStatus {
  SideStatus side[2];  // 0 left, 1 right
  std::atomic<std::uint64_t> pairs_published{0};
  std::atomic<std::uint64_t> pairs_dropped{0};           // no free handoff slot (the flight side fell behind)
  std::atomic<std::uint64_t> unpaired[2] = {};           // frames that found no partner within the tolerance
  std::atomic<std::uint64_t> stamp_regressions[2] = {};  // frames refused: stamp not after the last one
  std::atomic<std::int64_t> max_abs_skew_ns{0};          // largest |left - right| of a pair handed over
};

}  // namespace slipnav::camera
