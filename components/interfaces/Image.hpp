#pragma once
// Non-owning image views over fixed buffers (the ImageRing's slots, arena buffers). 8-bit, 1 or 3
// interleaved channels (BGR order, as OpenCV), row stride in bytes. Flight code never resizes one.
#include <cstdint>

namespace slipnav {

// One image of the ImageRing: its slot and the generation that slot had when the image was put
// there (a later image in the slot makes the handle stale, and the ring refuses it).
struct ImageHandle {
  static constexpr std::uint16_t kNoSlot = 0xFFFF;
  std::uint16_t slot = kNoSlot;
  std::uint32_t generation = 0;
  bool valid() const { return slot != kNoSlot && generation != 0; }
  bool operator==(const ImageHandle& o) const { return slot == o.slot && generation == o.generation; }
  bool operator!=(const ImageHandle& o) const { return !(*this == o); }
};

struct ImageU8 {
  std::uint8_t* data = nullptr;
  std::int32_t width = 0;
  std::int32_t height = 0;
  std::int32_t stride = 0;  // bytes per row
  std::int32_t channels = 1;
  bool valid() const { return data != nullptr && width > 0 && height > 0 && stride >= width * channels; }
  std::uint8_t* row(std::int32_t y) const { return data + static_cast<std::int64_t>(y) * stride; }
};

struct ConstImageU8 {
  const std::uint8_t* data = nullptr;
  std::int32_t width = 0;
  std::int32_t height = 0;
  std::int32_t stride = 0;
  std::int32_t channels = 1;
  ConstImageU8() = default;
  ConstImageU8(const std::uint8_t* d, std::int32_t w, std::int32_t h, std::int32_t s, std::int32_t c)
      : data(d), width(w), height(h), stride(s), channels(c) {}
  ConstImageU8(const ImageU8& m)  // NOLINT: implicit view of a mutable image
      : data(m.data), width(m.width), height(m.height), stride(m.stride), channels(m.channels) {}
  bool valid() const { return data != nullptr && width > 0 && height > 0 && stride >= width * channels; }
  const std::uint8_t* row(std::int32_t y) const { return data + static_cast<std::int64_t>(y) * stride; }
};

// Disparity or depth maps: float per pixel, NaN or negative = no value.
struct ImageF32 {
  float* data = nullptr;
  std::int32_t width = 0;
  std::int32_t height = 0;
  std::int32_t stride_floats = 0;
  float* row(std::int32_t y) const { return data + static_cast<std::int64_t>(y) * stride_floats; }
};

}  // namespace slipnav
