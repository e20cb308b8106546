#pragma once
// Grey copy of a grey or BGR image into a packed plane (width x height), BT.601 weights in 8.8
// fixed point (exact and platform independent). False (nothing written) for other channel counts.
#include <cstddef>
#include <cstdint>

#include "components/interfaces/Image.hpp"

namespace slipnav {

inline bool grey_copy(const ConstImageU8& im, std::uint8_t* dst) {
  if (im.data == nullptr || dst == nullptr || (im.channels != 1 && im.channels != 3)) return false;
  for (std::int32_t y = 0; y < im.height; ++y) {
    const std::uint8_t* src = im.row(y);
    std::uint8_t* out = dst + static_cast<std::size_t>(y) * static_cast<std::size_t>(im.width);
    if (im.channels == 1) {
      for (std::int32_t x = 0; x < im.width; ++x) out[x] = src[x];
    } else {
      for (std::int32_t x = 0; x < im.width; ++x) {
        const std::uint32_t b = src[3 * x], g = src[3 * x + 1], r = src[3 * x + 2];
        out[x] = static_cast<std::uint8_t>((29u * b + 150u * g + 77u * r + 128u) >> 8);
      }
    }
  }
  return true;
}

}  // namespace slipnav
