#include "platform/camera/PixelConvert.hpp"

#include <cstring>

namespace slipnav::camera {

namespace {

// BT.601 luma with weights summing to 256 (77 R + 150 G + 29 B), rounded.
inline std::uint8_t luma(std::uint32_t r, std::uint32_t g, std::uint32_t b) {
  return static_cast<std::uint8_t>((77u * r + 150u * g + 29u * b + 128u) >> 8);
}

// Index reflected into [0, n) (-1 -> 1, n -> n - 2): keeps the Bayer parity at the borders.
inline std::int32_t reflect(std::int32_t v, std::int32_t n) { return v < 0 ? -v : (v >= n ? 2 * n - 2 - v : v); }

// RGGB: (even row, even col) R, (even, odd) G, (odd, even) G, (odd, odd) B.
inline int bayer_colour(std::int32_t x, std::int32_t y) {
  return (y & 1) == 0 ? ((x & 1) == 0 ? 0 : 1) : ((x & 1) == 0 ? 1 : 2);
}

// Bilinear demosaic of one pixel: the missing colours average their nearest same-colour samples.
void demosaic_pixel(const std::uint8_t* s, std::int32_t w, std::int32_t h, std::int32_t x, std::int32_t y,
                    std::uint32_t rgb[3]) {
  const int c = bayer_colour(x, y);
  auto at = [&](std::int32_t xx, std::int32_t yy) -> std::uint32_t {
    return s[static_cast<std::size_t>(reflect(yy, h)) * static_cast<std::size_t>(w) +
             static_cast<std::size_t>(reflect(xx, w))];
  };
  const std::uint32_t centre = at(x, y);
  const std::uint32_t cross = (at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1) + 2u) / 4u;
  const std::uint32_t diag = (at(x - 1, y - 1) + at(x + 1, y - 1) + at(x - 1, y + 1) + at(x + 1, y + 1) + 2u) / 4u;
  const std::uint32_t horiz = (at(x - 1, y) + at(x + 1, y) + 1u) / 2u;
  const std::uint32_t vert = (at(x, y - 1) + at(x, y + 1) + 1u) / 2u;
  if (c == 0) {  // R site: G on the cross, B on the diagonals
    rgb[0] = centre, rgb[1] = cross, rgb[2] = diag;
  } else if (c == 2) {  // B site
    rgb[0] = diag, rgb[1] = cross, rgb[2] = centre;
  } else if ((y & 1) == 0) {  // G on an R row: R left/right, B above/below
    rgb[0] = horiz, rgb[1] = centre, rgb[2] = vert;
  } else {  // G on a B row: B left/right, R above/below
    rgb[0] = vert, rgb[1] = centre, rgb[2] = horiz;
  }
}

}  // namespace

PixelFormat pixel_format_from_name(const char* name) {
  if (name == nullptr) return PixelFormat::Unknown;
  if (std::strcmp(name, "Mono8") == 0) return PixelFormat::Mono8;
  if (std::strcmp(name, "BayerRG8") == 0) return PixelFormat::BayerRG8;
  if (std::strcmp(name, "RGB8") == 0) return PixelFormat::RGB8;
  return PixelFormat::Unknown;
}

const char* pixel_format_name(PixelFormat f) {
  switch (f) {
    case PixelFormat::Mono8:
      return "Mono8";
    case PixelFormat::BayerRG8:
      return "BayerRG8";
    case PixelFormat::RGB8:
      return "RGB8";
    case PixelFormat::Unknown:
      break;
  }
  return "unknown";
}

std::uint32_t pixel_format_pfnc(PixelFormat f) {
  switch (f) {
    case PixelFormat::Mono8:
      return kPfncMono8;
    case PixelFormat::BayerRG8:
      return kPfncBayerRG8;
    case PixelFormat::RGB8:
      return kPfncRGB8;
    case PixelFormat::Unknown:
      break;
  }
  return 0;
}

PixelFormat pixel_format_from_pfnc(std::uint32_t pfnc) {
  if (pfnc == kPfncMono8) return PixelFormat::Mono8;
  if (pfnc == kPfncBayerRG8) return PixelFormat::BayerRG8;
  if (pfnc == kPfncRGB8) return PixelFormat::RGB8;
  return PixelFormat::Unknown;
}

std::size_t frame_bytes(PixelFormat f, std::int32_t width, std::int32_t height) {
  if (width <= 0 || height <= 0) return 0;
  const std::size_t px = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  switch (f) {
    case PixelFormat::Mono8:
    case PixelFormat::BayerRG8:
      return px;
    case PixelFormat::RGB8:
      return 3 * px;
    case PixelFormat::Unknown:
      break;
  }
  return 0;
}

bool converts_to(PixelFormat f, std::int32_t channels) {
  if (channels == 1) return f != PixelFormat::Unknown;
  if (channels == 3) return f == PixelFormat::BayerRG8 || f == PixelFormat::RGB8;
  return false;
}

bool convert_frame(PixelFormat f, const std::uint8_t* src, std::size_t src_bytes, std::int32_t width,
                   std::int32_t height, std::uint8_t* dst, std::int32_t channels) {
  if (src == nullptr || dst == nullptr || width < 2 || height < 2 || !converts_to(f, channels)) return false;
  const std::size_t need = frame_bytes(f, width, height);
  if (src_bytes < need) return false;
  const std::size_t px = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (f == PixelFormat::Mono8) {
    std::memcpy(dst, src, px);
    return true;
  }
  if (f == PixelFormat::RGB8) {
    for (std::size_t i = 0; i < px; ++i) {
      const std::uint8_t* p = src + 3 * i;
      if (channels == 3) {
        dst[3 * i] = p[2], dst[3 * i + 1] = p[1], dst[3 * i + 2] = p[0];
      } else {
        dst[i] = luma(p[0], p[1], p[2]);
      }
    }
    return true;
  }
  std::uint32_t rgb[3];
  for (std::int32_t y = 0; y < height; ++y) {
    for (std::int32_t x = 0; x < width; ++x) {
      demosaic_pixel(src, width, height, x, y, rgb);
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      if (channels == 3) {
        dst[3 * i] = static_cast<std::uint8_t>(rgb[2]);
        dst[3 * i + 1] = static_cast<std::uint8_t>(rgb[1]);
        dst[3 * i + 2] = static_cast<std::uint8_t>(rgb[0]);
      } else {
        dst[i] = luma(rgb[0], rgb[1], rgb[2]);
      }
    }
  }
  return true;
}

}  // namespace slipnav::camera
