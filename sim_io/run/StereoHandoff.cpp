#include "sim_io/run/CameraSource.hpp"

namespace slipnav::run {

bool StereoHandoff::init(std::int32_t width, std::int32_t height, std::int32_t channels) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3) || !buffers_.empty()) return false;
  width_ = width;
  height_ = height;
  channels_ = channels;
  plane_bytes_ = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * static_cast<std::size_t>(channels);
  buffers_.assign(2 * kSlots * plane_bytes_, 0);
  // Before the camera thread exists: the flight side is the producer of free slots.
  for (std::size_t i = 0; i < kSlots; ++i) {
    if (!free_.try_push(static_cast<std::int32_t>(i))) return false;
  }
  return true;
}

int StereoHandoff::acquire() {
  std::int32_t slot = -1;
  return free_.try_pop(slot) ? slot : -1;
}

ImageU8 StereoHandoff::left(int slot) {
  ImageU8 im;
  im.data = buffers_.data() + (2 * static_cast<std::size_t>(slot)) * plane_bytes_;
  im.width = width_;
  im.height = height_;
  im.channels = channels_;
  im.stride = width_ * channels_;
  return im;
}

ImageU8 StereoHandoff::right(int slot) {
  ImageU8 im = left(slot);
  im.data += plane_bytes_;
  return im;
}

bool StereoHandoff::publish(int slot, std::int64_t stamp_ns) {
  Ready r;
  r.slot = slot;
  r.stamp_ns = stamp_ns;
  return ready_.try_push(r);  // cannot be full: at most kSlots slots exist
}

bool StereoHandoff::take(int& slot, std::int64_t& stamp_ns) {
  Ready r;
  if (!ready_.try_pop(r)) return false;
  slot = r.slot;
  stamp_ns = r.stamp_ns;
  return true;
}

ConstImageU8 StereoHandoff::left_view(int slot) const {
  const std::uint8_t* d = buffers_.data() + (2 * static_cast<std::size_t>(slot)) * plane_bytes_;
  return ConstImageU8(d, width_, height_, width_ * channels_, channels_);
}

ConstImageU8 StereoHandoff::right_view(int slot) const {
  const std::uint8_t* d = buffers_.data() + (2 * static_cast<std::size_t>(slot) + 1) * plane_bytes_;
  return ConstImageU8(d, width_, height_, width_ * channels_, channels_);
}

void StereoHandoff::release(int slot) { (void)free_.try_push(static_cast<std::int32_t>(slot)); }

}  // namespace slipnav::run
