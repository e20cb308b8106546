// PngImage: the header is checked before a pixel is decoded; only the rover's image shape passes.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "platform/base/LeBytes.hpp"
#include "sim_io/stream/PngImage.hpp"

using namespace slipnav;
using namespace slipnav::stream;

namespace {

constexpr int kW = 12, kH = 8;

std::vector<std::uint8_t> encode(const cv::Mat& img) {
  std::vector<std::uint8_t> png;
  EXPECT_TRUE(cv::imencode(".png", img, png));
  return png;
}

cv::Mat ramp(int channels, int depth = CV_8U) {
  cv::Mat img(kH, kW, CV_MAKETYPE(depth, channels));
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW * channels; ++x) {
      const int v = (x * 7 + y * 31) % 251;
      if (depth == CV_8U) img.ptr<std::uint8_t>(y)[x] = static_cast<std::uint8_t>(v);
      else img.ptr<std::uint16_t>(y)[x] = static_cast<std::uint16_t>(v * 250);
    }
  }
  return img;
}

void put_be32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

// Rewrites IHDR's field at `offset` (0 width, 4 height, 8 depth, 9 colour, 12 interlace) and its CRC.
void patch_ihdr(std::vector<std::uint8_t>& png, int offset, std::uint32_t value, bool fix_crc = true) {
  std::uint8_t* f = png.data() + 16;
  if (offset < 8) put_be32(f + offset, value);
  else f[offset] = static_cast<std::uint8_t>(value);
  if (fix_crc) put_be32(f + 13, crc32_ieee(png.data() + 12, 17));
}

struct Target {
  std::vector<std::uint8_t> pixels;
  ImageU8 image;
  explicit Target(int channels) : pixels(static_cast<std::size_t>(kW * kH * channels), 0) {
    image = ImageU8{pixels.data(), kW, kH, kW * channels, channels};
  }
};

std::string refusal(const std::vector<std::uint8_t>& png, int channels) {
  Target t(channels);
  std::string why;
  EXPECT_EQ(decode_png_bytes(png.data(), png.size(), t.image, &why), Status::BadData);
  return why;
}

}  // namespace

TEST(PngImage, DecodesTheRoverShapeExactly) {
  for (int channels : {1, 3}) {
    const cv::Mat img = ramp(channels);
    const std::vector<std::uint8_t> png = encode(img);
    Target t(channels);
    std::string why;
    ASSERT_EQ(decode_png_bytes(png.data(), png.size(), t.image, &why), Status::Ok) << why;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW * channels; ++x) ASSERT_EQ(t.image.row(y)[x], img.ptr<std::uint8_t>(y)[x]) << x << "," << y;
    }
  }
}

TEST(PngImage, AHeaderClaimingAHugeImageIsRefusedBeforeDecoding) {
  std::vector<std::uint8_t> png = encode(ramp(1));
  patch_ihdr(png, 0, 30000);
  patch_ihdr(png, 4, 30000);
  const std::string why = refusal(png, 1);
  EXPECT_NE(why.find("says 30000x30000 8-bit grey, expected 12x8"), std::string::npos) << why;
}

TEST(PngImage, RefusesEveryOtherSampleFormat) {
  EXPECT_NE(refusal(encode(ramp(1, CV_16U)), 1).find("16-bit grey"), std::string::npos);
  EXPECT_NE(refusal(encode(ramp(3)), 1).find("8-bit RGB, expected 12x8 8-bit grey"), std::string::npos);
  EXPECT_NE(refusal(encode(ramp(1)), 3).find("8-bit grey, expected 12x8 8-bit RGB"), std::string::npos);
  EXPECT_NE(refusal(encode(ramp(4)), 3).find("RGBA"), std::string::npos);
  std::vector<std::uint8_t> interlaced = encode(ramp(1));
  patch_ihdr(interlaced, 12, 1);
  EXPECT_NE(refusal(interlaced, 1).find("interlaced"), std::string::npos);
}

TEST(PngImage, RefusesCorruptHeadersAndData) {
  const std::vector<std::uint8_t> good = encode(ramp(1));
  std::vector<std::uint8_t> bad_crc = good;
  patch_ihdr(bad_crc, 0, kW + 1, false);
  EXPECT_NE(refusal(bad_crc, 1).find("fails its CRC-32"), std::string::npos);
  std::vector<std::uint8_t> not_png = good;
  not_png[1] = 'J';
  EXPECT_NE(refusal(not_png, 1).find("not a PNG"), std::string::npos);
  EXPECT_NE(refusal(std::vector<std::uint8_t>(good.begin(), good.begin() + 20), 1).find("not a PNG"), std::string::npos);
  const std::vector<std::uint8_t> truncated(good.begin(), good.begin() + static_cast<long>(good.size() / 2));
  EXPECT_NE(refusal(truncated, 1).find("cannot decode"), std::string::npos);
  std::vector<std::uint8_t> padded = good;
  Target t(1);
  padded.resize(max_png_bytes(t.image) + 1, 0);
  EXPECT_NE(refusal(padded, 1).find("more than an image of this size can take"), std::string::npos);
}

TEST(PngImage, ReadsFilesAndRefusesMissingOnes) {
  const std::string path = ::testing::TempDir() + "png_image_test.png";
  const std::vector<std::uint8_t> png = encode(ramp(3));
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  }
  Target t(3);
  std::string why;
  EXPECT_EQ(decode_png_into(path, t.image, &why), Status::Ok) << why;
  EXPECT_EQ(t.image.row(kH - 1)[kW * 3 - 1], ramp(3).ptr<std::uint8_t>(kH - 1)[kW * 3 - 1]);
  std::remove(path.c_str());
  EXPECT_EQ(decode_png_into(path, t.image, &why), Status::BadData);
  EXPECT_NE(why.find("missing"), std::string::npos) << why;
}
