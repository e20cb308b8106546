#pragma once
// CameraLinkMonitor ("camera"): the flight side's view of a stereo camera source. Stepped on the
// flight thread each master tick (FlightProgram::before_tick), after the tick's pairs were handed
// over with on_pair().
// Inputs: the source's StereoStatus (atomics written by the camera threads), on_pair(stamp_ns)
// for every pair the flight thread takes from the handoff.
// Outputs: events (codes below) when a camera is lost or streams again, when frames arrive
// incomplete, unpaired or dropped, when pairs go stale (none for stale_after_ns) and when they
// recover (args: the outage); telemetry camera.stale, camera.pairs, camera.latency_ms; the
// latency from a pair's camera stamp to its handoff on the flight thread (histogram, 0.1 ms bins
// up to 1 s) and the stamp order of pairs handed over.
// Limits: events about counters are emitted at most once per second per kind (a lossy link must
// not flood the event ring). Before the first pair the cameras are given kStartupGraceNs (opening
// two GigE cameras takes up to a few seconds) before pairs count as stale.
#include <cstdint>

#include "components/framework/Component.hpp"
#include "platform/camera/StereoCameraStatus.hpp"

namespace slipnav {

namespace camera_event {
constexpr std::uint8_t kCameraLost = 0x01;          // args: side (0 left, 1 right), losses so far
constexpr std::uint8_t kCameraStreaming = 0x02;     // args: side, connects so far
constexpr std::uint8_t kCameraIncomplete = 0x03;    // args: side, incomplete frames, packets missing, packets resent
constexpr std::uint8_t kCameraUnpaired = 0x04;      // args: unpaired left, unpaired right, stamp regressions
constexpr std::uint8_t kCameraPairsDropped = 0x05;  // args: pairs dropped (no free handoff slot)
constexpr std::uint8_t kCameraPairsStale = 0x06;    // args: silence_ns, left state, right state
constexpr std::uint8_t kCameraPairsRecovered = 0x07;  // args: outage_ns (last pair before to first after)
constexpr std::uint8_t kCameraFormat = 0x08;          // args: side, frames of the wrong size/format
}  // namespace camera_event

class CameraLinkMonitor final : public Component {
 public:
  static constexpr int kLatencyBins = 10000;  // 0.1 ms each: 0 .. 1 s (the last bin holds the rest)
  static constexpr std::int64_t kStartupGraceNs = 5000000000;

  CameraLinkMonitor() : Component("camera") {}
  EventTable event_table() const override;
  // Before init: the source's status and how long without a pair is stale.
  void watch(const camera::StereoStatus* status, std::int64_t stale_after_ns) {
    status_ = status;
    stale_after_ns_ = stale_after_ns;
  }
  // A pair taken by the flight thread at now_ns (its stamp on the run clock).
  void on_pair(std::int64_t stamp_ns, std::int64_t now_ns);

  bool stale() const { return stale_; }
  std::uint64_t pairs() const { return pairs_; }
  std::uint64_t stale_events() const { return stale_events_; }
  std::uint64_t recoveries() const { return recoveries_; }
  std::int64_t longest_outage_ns() const { return longest_outage_ns_; }
  std::uint64_t stamps_not_rising() const { return not_rising_; }
  std::int64_t max_gap_ns() const { return max_gap_ns_; }
  // Latency quantile q in [0, 1] (bin upper edge, ns); -1 without pairs.
  std::int64_t latency_quantile_ns(double q) const;
  std::int64_t latency_max_ns() const { return latency_max_ns_; }
  double latency_mean_ns() const {
    return pairs_ == 0 ? 0.0 : static_cast<double>(latency_sum_ns_) / static_cast<double>(pairs_);
  }
  std::size_t object_bytes() const override { return sizeof(*this); }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct Seen {
    std::uint64_t losses = 0, connects = 0, incomplete = 0, format = 0;
  };
  bool check_side(int side, bool counters_due);  // true when a counter event was emitted

  const camera::StereoStatus* status_ = nullptr;
  std::int64_t stale_after_ns_ = 1000000000;
  Seen seen_[2];
  std::uint64_t seen_unpaired_ = 0, seen_dropped_ = 0;
  std::int64_t next_counter_event_ns_ = 0;
  std::int64_t first_step_ns_ = -1;
  std::int64_t last_pair_now_ns_ = -1;  // flight-thread time of the last pair
  std::int64_t last_stamp_ns_ = 0;
  bool stale_ = false;
  std::uint64_t pairs_ = 0, stale_events_ = 0, recoveries_ = 0, not_rising_ = 0;
  std::int64_t longest_outage_ns_ = 0, max_gap_ns_ = 0;
  std::int64_t latency_max_ns_ = 0, latency_sum_ns_ = 0;
  std::uint32_t latency_bins_[kLatencyBins] = {};
  ChannelId ch_stale_ = kInvalidChannel, ch_pairs_ = kInvalidChannel, ch_latency_ = kInvalidChannel;
  std::int64_t last_latency_ns_ = 0;
};

}  // namespace slipnav
