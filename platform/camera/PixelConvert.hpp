#pragma once
// Camera pixel formats (GenICam PFNC codes, as GigE Vision cameras report them) and their
// conversion into the pipeline's image: grey (1 channel) or BGR (3 channels), rows packed.
//   Mono8    -> grey: copy. (Mono8 -> BGR is refused: it would only triple the grey plane.)
//   BayerRG8 -> BGR: bilinear demosaic (RGGB mosaic; rows and columns reflected at the edges).
//   BayerRG8 -> grey: BT.601 luma of the demosaiced pixel.
//   RGB8     -> BGR: channel swap; RGB8 -> grey: BT.601 luma.
// Limits: width, height >= 2 (a Bayer quad); source rows packed (no line padding).
// Runs on the camera thread over buffers taken at start: no allocation.
#include <cstddef>
#include <cstdint>

namespace slipnav::camera {

enum class PixelFormat : std::uint8_t { Unknown, Mono8, BayerRG8, RGB8 };

// PFNC codes (GigE Vision / GenICam Pixel Format Naming Convention).
constexpr std::uint32_t kPfncMono8 = 0x01080001u;
constexpr std::uint32_t kPfncBayerRG8 = 0x01080009u;
constexpr std::uint32_t kPfncRGB8 = 0x02180014u;

PixelFormat pixel_format_from_name(const char* name);  // "Mono8", "BayerRG8", "RGB8"; Unknown otherwise
const char* pixel_format_name(PixelFormat f);
std::uint32_t pixel_format_pfnc(PixelFormat f);
PixelFormat pixel_format_from_pfnc(std::uint32_t pfnc);
// Bytes of one frame of this format (0 for Unknown).
std::size_t frame_bytes(PixelFormat f, std::int32_t width, std::int32_t height);
// Can frames of format f be converted into an image of `channels` (1 or 3)?
bool converts_to(PixelFormat f, std::int32_t channels);

// Converts one packed frame of `src_bytes` into dst (width*height*channels bytes, packed rows).
// False (dst untouched) when the format, the sizes or the channel count do not fit.
bool convert_frame(PixelFormat f, const std::uint8_t* src, std::size_t src_bytes, std::int32_t width,
                   std::int32_t height, std::uint8_t* dst, std::int32_t channels);

}  // namespace slipnav::camera
