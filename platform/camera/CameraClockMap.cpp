#include "platform/camera/CameraClockMap.hpp"

namespace slipnav::camera {

void CameraClockMap::reset() {
  has_offset_ = false;
  has_previous_ = false;
  in_bucket_ = 0;
}

std::int64_t CameraClockMap::map(std::uint64_t hardware_ns, std::int64_t arrival_ns) {
  if (hardware_ns == 0) {
    ++host_stamped_;
    return arrival_ns;
  }
  // Unsigned difference reinterpreted: camera clocks may be anywhere in 64 bits.
  const auto d = static_cast<std::int64_t>(static_cast<std::uint64_t>(arrival_ns) - hardware_ns);
  if (has_offset_) {
    const std::int64_t jump = d - offset();
    if (jump > kJumpNs || jump < -kJumpNs) {
      ++resets_;
      reset();
    }
  }
  if (!has_offset_) {
    has_offset_ = true;
    current_min_ = d;
    in_bucket_ = 0;
  } else if (in_bucket_ >= kBucketFrames) {
    previous_min_ = current_min_;
    has_previous_ = true;
    current_min_ = d;
    in_bucket_ = 0;
  } else if (d < current_min_) {
    current_min_ = d;
  }
  ++in_bucket_;
  return static_cast<std::int64_t>(hardware_ns + static_cast<std::uint64_t>(offset()));
}

}  // namespace slipnav::camera
