#pragma once
// Test helper (tests and benchmarks only): a synthetic rectified stereo pair with known disparity.
// A random-textured background plane at disparity `bg` and a square of side `side` at disparity
// `fg` centred in the image. Truth is -1 where the left pixel is occluded in the right image.
#include <cstdint>
#include <vector>

namespace slipnav::test {

struct SyntheticPair {
  std::int32_t width = 0, height = 0;
  std::vector<std::uint8_t> left, right;
  std::vector<float> truth;
};

inline std::uint8_t texture(std::uint32_t layer, std::int32_t u, std::int32_t v) {
  std::uint32_t h = static_cast<std::uint32_t>(u) * 73856093u ^ static_cast<std::uint32_t>(v) * 19349663u ^
                    layer * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return static_cast<std::uint8_t>(h & 0xFF);
}

inline SyntheticPair make_pair(std::int32_t width, std::int32_t height, std::int32_t bg, std::int32_t fg,
                               std::int32_t side) {
  SyntheticPair p;
  p.width = width;
  p.height = height;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  p.left.resize(n);
  p.right.resize(n);
  p.truth.resize(n);
  const std::int32_t x0 = (width - side) / 2, y0 = (height - side) / 2;
  auto in_square = [&](std::int32_t x, std::int32_t y) { return x >= x0 && x < x0 + side && y >= y0 && y < y0 + side; };
  for (std::int32_t y = 0; y < height; ++y) {
    for (std::int32_t x = 0; x < width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      // Left view: the texture coordinates are the left image's.
      const bool fgl = in_square(x, y);
      p.left[i] = fgl ? texture(1, x, y) : texture(0, x, y);
      // Right pixel xr sees the square if xr + fg falls in it, else the background at xr + bg.
      const bool fgr = in_square(x + fg, y);
      p.right[i] = fgr ? texture(1, x + fg, y) : texture(0, x + bg, y);
      // Truth for the left pixel; background pixels hidden by the square in the right view: -1.
      if (fgl) {
        p.truth[i] = static_cast<float>(fg);
      } else {
        p.truth[i] = in_square(x - bg + fg, y) ? -1.0f : static_cast<float>(bg);
      }
    }
  }
  return p;
}

}  // namespace slipnav::test
