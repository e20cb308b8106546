#include "sim_io/stream/PngImage.hpp"

#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "platform/base/LeBytes.hpp"

namespace slipnav::stream {
namespace {

constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
constexpr std::size_t kIhdrEnd = 8 + 4 + 4 + 13 + 4;  // signature, length, type, data, CRC

std::uint32_t be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}

void say(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
}

const char* colour_name(std::uint8_t type) {
  switch (type) {
    case 0: return "grey";
    case 2: return "RGB";
    case 3: return "palette";
    case 4: return "grey + alpha";
    case 6: return "RGBA";
    default: return "an unknown colour type";
  }
}

// What the header must say for `dst`; false with the difference in `why`.
bool header_fits(const PngHeader& h, const ImageU8& dst, std::string* why) {
  const std::string claims = std::to_string(h.width) + "x" + std::to_string(h.height) + " " +
                             std::to_string(h.bit_depth) + "-bit " + colour_name(h.colour_type);
  const std::uint8_t want_colour = dst.channels == 1 ? 0 : 2;
  if (h.width != static_cast<std::uint32_t>(dst.width) || h.height != static_cast<std::uint32_t>(dst.height) ||
      h.bit_depth != 8 || h.colour_type != want_colour) {
    say(why, "PNG header says " + claims + ", expected " + std::to_string(dst.width) + "x" +
                 std::to_string(dst.height) + " 8-bit " + colour_name(want_colour) + " (not decoded)");
    return false;
  }
  if (h.interlace != 0) {
    say(why, "PNG is interlaced (Adam7): the rover's images are not (not decoded)");
    return false;
  }
  return true;
}

}  // namespace

bool parse_png_header(const std::uint8_t* data, std::size_t size, PngHeader& header, std::string* why) {
  header = PngHeader{};
  if (data == nullptr || size < kIhdrEnd || std::memcmp(data, kSignature, sizeof kSignature) != 0) {
    say(why, "not a PNG file (no PNG signature and header)");
    return false;
  }
  const std::uint8_t* chunk = data + 8;
  if (be32(chunk) != 13 || std::memcmp(chunk + 4, "IHDR", 4) != 0) {
    say(why, "PNG's first chunk is not a 13-byte IHDR");
    return false;
  }
  if (crc32_ieee(chunk + 4, 4 + 13) != be32(chunk + 8 + 13)) {
    say(why, "PNG header (IHDR) fails its CRC-32");
    return false;
  }
  const std::uint8_t* f = chunk + 8;
  header.width = be32(f);
  header.height = be32(f + 4);
  header.bit_depth = f[8];
  header.colour_type = f[9];
  header.interlace = f[12];
  if (f[10] != 0 || f[11] != 0 || header.interlace > 1) {
    say(why, "PNG header names an unknown compression, filter or interlace method");
    return false;
  }
  return true;
}

std::size_t max_png_bytes(const ImageU8& dst) {
  if (!dst.valid()) return 0;
  const std::size_t row = static_cast<std::size_t>(dst.width) * static_cast<std::size_t>(dst.channels) + 1;
  const std::size_t raw = row * static_cast<std::size_t>(dst.height);
  return raw + raw / 64 + 1024 * 1024;
}

Status decode_png_bytes(const std::uint8_t* data, std::size_t size, const ImageU8& dst, std::string* error) {
  if (!dst.valid()) return Status::InvalidArgument;
  PngHeader header;
  if (!parse_png_header(data, size, header, error) || !header_fits(header, dst, error)) return Status::BadData;
  if (size > max_png_bytes(dst)) {
    say(error, "PNG file is " + std::to_string(size) + " bytes, more than an image of this size can take (" +
                   std::to_string(max_png_bytes(dst)) + ")");
    return Status::BadData;
  }
  try {
    const cv::Mat bytes(1, static_cast<int>(size), CV_8UC1, const_cast<std::uint8_t*>(data));
    const cv::Mat img = cv::imdecode(bytes, dst.channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    if (img.empty() || img.cols != dst.width || img.rows != dst.height || img.channels() != dst.channels ||
        img.depth() != CV_8U) {
      say(error, "cannot decode image (truncated or corrupt pixel data)");
      return Status::BadData;
    }
    const std::size_t row_bytes = static_cast<std::size_t>(dst.width) * static_cast<std::size_t>(dst.channels);
    for (int y = 0; y < dst.height; ++y) std::memcpy(dst.row(y), img.ptr(y), row_bytes);
    return Status::Ok;
  } catch (const std::exception& e) {
    say(error, std::string("OpenCV: ") + e.what());
    return Status::BadData;
  }
}

Status decode_png_into(const std::string& path, const ImageU8& dst, std::string* error) {
  if (!dst.valid()) return Status::InvalidArgument;
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    say(error, "cannot decode image (missing or unreadable)");
    return Status::BadData;
  }
  const std::streamoff end = in.tellg();
  const std::size_t limit = max_png_bytes(dst);
  if (end < 0 || static_cast<std::size_t>(end) > limit) {
    say(error, "PNG file is " + std::to_string(static_cast<long long>(end)) +
                   " bytes, more than an image of this size can take (" + std::to_string(limit) + ")");
    return Status::BadData;
  }
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(end));
  in.seekg(0);
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()), end)) {
    say(error, "cannot decode image (read failed)");
    return Status::BadData;
  }
  return decode_png_bytes(bytes.data(), bytes.size(), dst, error);
}

}  // namespace slipnav::stream
