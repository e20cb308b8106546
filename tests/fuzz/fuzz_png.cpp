// libFuzzer target: the PNG images of a recorded stream and of `slipnav run`'s image_dir camera
// (sim_io/stream PngImage: the header check, then OpenCV's decoder over the bytes).
// Input: [u8 flags][PNG bytes]. flags bit 0 "fix the header": writes the CRC-32 of the IHDR chunk
// before decoding, so mutations of the header fields get past its checksum; bit 1: the image is
// 16x8 RGB instead of 16x8 grey (the seeds are of both shapes).
// Properties (a violation traps): no crash, UB or unbounded loop; a refused file names why and
// leaves the caller's image untouched; an accepted file's header says exactly the image's shape;
// decoding the same bytes twice gives the same verdict and the same pixels. Seeds
// (tests/fuzz/seeds/fuzz_png/, written by tests/fuzz/seeds/make_png_seeds.py): both shapes, a
// 16-bit, an interlaced, a palette, a truncated and a huge-header file.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "sim_io/stream/PngImage.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using slipnav::fuzz::check;

namespace {
constexpr int kW = 16, kH = 8;

void fix_ihdr_crc(std::vector<std::uint8_t>& png) {
  if (png.size() < 33) return;
  const std::uint32_t crc = crc32_ieee(png.data() + 12, 17);
  for (int i = 0; i < 4; ++i) png[29 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t flags = data[0];
  std::vector<std::uint8_t> png(data + 1, data + size);
  if ((flags & 1u) != 0) fix_ihdr_crc(png);
  const int channels = (flags & 2u) != 0 ? 3 : 1;
  const std::size_t bytes = static_cast<std::size_t>(kW * kH * channels);
  std::vector<std::uint8_t> a(bytes, 0x5A), b(bytes, 0xA5);
  const ImageU8 ia{a.data(), kW, kH, kW * channels, channels};
  const ImageU8 ib{b.data(), kW, kH, kW * channels, channels};
  std::string why_a, why_b;
  const Status sa = stream::decode_png_bytes(png.data(), png.size(), ia, &why_a);
  const Status sb = stream::decode_png_bytes(png.data(), png.size(), ib, &why_b);
  check(sa == sb);
  if (sa != Status::Ok) {
    check(!why_a.empty() && why_a == why_b);
    for (std::size_t i = 0; i < bytes; ++i) check(a[i] == 0x5A && b[i] == 0xA5);
    return 0;
  }
  stream::PngHeader h;
  check(stream::parse_png_header(png.data(), png.size(), h, nullptr));
  check(h.width == kW && h.height == kH && h.bit_depth == 8 && h.colour_type == (channels == 1 ? 0 : 2) &&
        h.interlace == 0);
  check(a == b);
  return 0;
}
