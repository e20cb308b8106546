#pragma once
// CameraClockMap: a camera's hardware timestamp mapped onto the run clock (CLOCK_MONOTONIC).
// A GigE Vision camera stamps each frame on its own free-running clock; the host stamps the frame's
// arrival on the run clock. Arrival = hardware stamp + offset + transit, transit >= its minimum, so
// the offset estimate is the minimum of (arrival - hardware stamp) over a sliding window of
// frames (two buckets of kBucketFrames: the minimum follows a drifting camera clock within a
// bucket's duration). A stamp mapped this way is late by the minimum transit only (readout +
// transfer of the frame; measured on the fake camera in docs/deploy.md) and never later than its
// arrival. A change of (arrival - hardware stamp) by more than kJumpNs (a camera that restarted its
// clock, a clock set) restarts the estimate (counted). Without a hardware stamp (0) the arrival
// stamp is used (counted: host_stamped).
#include <cstdint>

namespace slipnav::camera {

class CameraClockMap {
 public:
  static constexpr int kBucketFrames = 64;
  static constexpr std::int64_t kJumpNs = 1000000000;  // 1 s: far beyond any transit

  // Returns the frame's stamp on the run clock.
  std::int64_t map(std::uint64_t hardware_ns, std::int64_t arrival_ns);
  void reset();

  bool valid() const { return has_offset_; }
  std::int64_t offset_ns() const { return offset(); }
  std::uint64_t resets() const { return resets_; }
  std::uint64_t host_stamped() const { return host_stamped_; }

 private:
  std::int64_t offset() const { return has_previous_ && previous_min_ < current_min_ ? previous_min_ : current_min_; }

  bool has_offset_ = false;
  bool has_previous_ = false;
  std::int64_t current_min_ = 0;
  std::int64_t previous_min_ = 0;
  int in_bucket_ = 0;
  std::uint64_t resets_ = 0;
  std::uint64_t host_stamped_ = 0;
};

}  // namespace slipnav::camera
