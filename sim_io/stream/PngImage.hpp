#pragma once
// PNG images of a recorded stream (and of `slipnav run`'s image_dir camera): a strict check of the
// file's header before any pixel is decoded, then OpenCV's decoder over the bytes. I/O side (the
// camera thread or the ground): may allocate.
//
// Why the header is read here first: OpenCV sizes its image from the header alone, so a corrupt or
// hostile file that claims 30000 x 30000 pixels has it reserve 900 MB before the data turn out to be
// missing, and a 16-bit or palette file would be converted without a word. The rover's images have
// one shape, known before the first frame (stream.yaml's camera): exactly that width and height,
// 8 bits a sample, grey for one channel and RGB for three, not interlaced. Anything else is refused
// with what the header says, and the file's size is bounded by what such an image can take.
#include <cstddef>
#include <cstdint>
#include <string>

#include "components/interfaces/Image.hpp"
#include "platform/base/Status.hpp"

namespace slipnav::stream {

struct PngHeader {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint8_t bit_depth = 0;
  std::uint8_t colour_type = 0;  // 0 grey, 2 RGB, 3 palette, 4 grey + alpha, 6 RGBA
  std::uint8_t interlace = 0;    // 0 none, 1 Adam7
};

// The signature and the IHDR chunk (the first chunk, 13 bytes, its CRC-32 checked) of `data`.
// False with `why` set when they are not a PNG's.
bool parse_png_header(const std::uint8_t* data, std::size_t size, PngHeader& header, std::string* why);

// The largest PNG file accepted for an image of `dst`'s shape: the raw samples, one filter byte a
// row, deflate's stored-block overhead and room for ancillary chunks.
std::size_t max_png_bytes(const ImageU8& dst);

// Decodes PNG bytes into a caller-provided image of exactly the header's shape (see above).
Status decode_png_bytes(const std::uint8_t* data, std::size_t size, const ImageU8& dst, std::string* error);

// Reads the file (at most max_png_bytes(dst)) and decodes it with decode_png_bytes.
Status decode_png_into(const std::string& path, const ImageU8& dst, std::string* error);

}  // namespace slipnav::stream
