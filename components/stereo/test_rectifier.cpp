// Rectifier against cv::remap (the reference), on synthetic maps and on OpenCV's own rectification maps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "components/stereo/CalibrationYaml.hpp"
#include "components/stereo/Rectifier.hpp"
#include "components/stereo/StereoCalibration.hpp"
#include "components/stereo/test/StereoTestScene.hpp"
#include "components/stereo/test/ExampleCalibration.hpp"

namespace slipnav {
namespace {

cv::Mat textured(int w, int h, std::uint32_t layer) {
  cv::Mat m(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<std::uint8_t>(y, x) = test::texture(layer, x / 3, y / 3);
  cv::Mat s;
  cv::GaussianBlur(m, s, cv::Size(5, 5), 1.0);  // smooth texture so interpolation matters
  return s;
}

// Fraction of pixels within 1 grey level, and the largest difference.
void compare(const cv::Mat& a, const cv::Mat& b, double* within1, int* max_diff) {
  int good = 0, worst = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const int d = std::abs(a.at<std::uint8_t>(y, x) - b.at<std::uint8_t>(y, x));
      if (d <= 1) ++good;
      worst = d > worst ? d : worst;
    }
  *within1 = static_cast<double>(good) / static_cast<double>(a.total());
  *max_diff = worst;
}

ImageU8 view(cv::Mat& m) { return ImageU8{m.data, m.cols, m.rows, static_cast<std::int32_t>(m.step), 1}; }
ConstImageU8 cview(const cv::Mat& m) {
  return ConstImageU8(m.data, m.cols, m.rows, static_cast<std::int32_t>(m.step), 1);
}

TEST(Rectifier, MatchesCvRemapOnSyntheticMaps) {
  const int sw = 200, sh = 150, ow = 180, oh = 140;
  cv::Mat mx[2], my[2];
  for (int c = 0; c < 2; ++c) {
    mx[c].create(oh, ow, CV_32F);
    my[c].create(oh, ow, CV_32F);
    const double a = c == 0 ? 0.12 : -0.07, s = c == 0 ? 1.07 : 0.93;
    for (int y = 0; y < oh; ++y)
      for (int x = 0; x < ow; ++x) {
        const double u = x - ow / 2.0, v = y - oh / 2.0;
        // Rotation, scale and a little radial term; some outputs fall outside the source.
        const double r2 = (u * u + v * v) / 10000.0;
        mx[c].at<float>(y, x) = static_cast<float>(sw / 2.0 + s * (std::cos(a) * u - std::sin(a) * v) * (1 + 0.05 * r2));
        my[c].at<float>(y, x) = static_cast<float>(sh / 2.0 + s * (std::sin(a) * u + std::cos(a) * v) * (1 + 0.05 * r2));
      }
  }
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Rectifier::arena_bytes(ow, oh)));
  Rectifier rect;
  const float* px[2] = {mx[0].ptr<float>(0), mx[1].ptr<float>(0)};
  const float* py[2] = {my[0].ptr<float>(0), my[1].ptr<float>(0)};
  ASSERT_EQ(rect.init_from_maps(arena, sw, sh, ow, oh, px, py), Status::Ok);
  for (int c = 0; c < 2; ++c) {
    const cv::Mat src = textured(sw, sh, static_cast<std::uint32_t>(c + 3));
    cv::Mat ref, ours(oh, ow, CV_8U, cv::Scalar(77));
    cv::remap(src, ref, mx[c], my[c], cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    // In two slices of rows, as the pipeline does.
    ASSERT_EQ(rect.rectify_rows(c, cview(src), view(ours), 0, 61), Status::Ok);
    ASSERT_EQ(rect.rectify_rows(c, cview(src), view(ours), 61, oh), Status::Ok);
    double within1 = 0;
    int worst = 0;
    compare(ours, ref, &within1, &worst);
    EXPECT_GT(within1, 0.995) << "camera " << c;
    EXPECT_LE(worst, 2) << "camera " << c;
    // The maps reach outside the source: those pixels are black in both.
    EXPECT_EQ(ours.at<std::uint8_t>(0, 0), ref.at<std::uint8_t>(0, 0));
  }
}

StereoCalibration synthetic_calibration() {
  StereoCalibration c;
  const double k[9] = {300, 0, 162, 0, 305, 118, 0, 0, 1};
  for (int i = 0; i < 9; ++i) c.k1[i] = c.k2[i] = k[i];
  c.k2[2] = 158;
  c.d1[0] = -0.2;
  c.d1[1] = 0.05;
  c.d2[0] = -0.15;
  const cv::Mat rv = (cv::Mat_<double>(3, 1) << 0.01, -0.02, 0.005);
  cv::Mat r;
  cv::Rodrigues(rv, r);
  for (int i = 0; i < 9; ++i) c.r[i] = r.at<double>(i / 3, i % 3);
  c.t[0] = -0.12;
  c.t[1] = 0.002;
  c.t[2] = 0.001;
  c.image_width = 320;
  c.image_height = 240;
  return c;
}

TEST(Rectifier, MatchesCvRemapWithOpenCvRectificationMaps) {
  const StereoCalibration cal = synthetic_calibration();
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Rectifier::arena_bytes(320, 240)));
  Rectifier rect;
  ASSERT_EQ(rect.init(arena, cal), Status::Ok);
  EXPECT_NEAR(rect.baseline_m(), 0.12, 0.002);
  EXPECT_GT(rect.camera().fx, 200);
  EXPECT_EQ(rect.width(), 320);
  // The same maps from OpenCV directly.
  const cv::Mat k1(3, 3, CV_64F, const_cast<double*>(cal.k1)), k2(3, 3, CV_64F, const_cast<double*>(cal.k2));
  const cv::Mat d1(1, 8, CV_64F, const_cast<double*>(cal.d1)), d2(1, 8, CV_64F, const_cast<double*>(cal.d2));
  const cv::Mat r(3, 3, CV_64F, const_cast<double*>(cal.r)), t(3, 1, CV_64F, const_cast<double*>(cal.t));
  cv::Mat r1, r2, p1, p2, q, mx, my;
  cv::stereoRectify(k1, d1, k2, d2, cv::Size(320, 240), r, t, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0.0);
  EXPECT_NEAR(rect.camera().fx, p1.at<double>(0, 0), 1e-9);
  cv::initUndistortRectifyMap(k2, d2, r2, p2, cv::Size(320, 240), CV_32FC1, mx, my);
  const cv::Mat src = textured(320, 240, 9);
  cv::Mat ref, ours(240, 320, CV_8U);
  cv::remap(src, ref, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  ASSERT_EQ(rect.rectify(1, cview(src), view(ours)), Status::Ok);
  double within1 = 0;
  int worst = 0;
  compare(ours, ref, &within1, &worst);
  EXPECT_GT(within1, 0.995);
  EXPECT_LE(worst, 2);
}

TEST(Rectifier, RejectsBadInput) {
  Rectifier rect;
  cv::Mat img(240, 320, CV_8U, cv::Scalar(5));
  EXPECT_EQ(rect.rectify(0, cview(img), view(img)), Status::InvalidArgument);  // not initialised
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Rectifier::arena_bytes(320, 240)));
  StereoCalibration bad;
  EXPECT_EQ(rect.init(arena, bad), Status::InvalidArgument);
  ASSERT_EQ(rect.init(arena, synthetic_calibration()), Status::Ok);
  cv::Mat small(100, 100, CV_8U), out(240, 320, CV_8U);
  EXPECT_EQ(rect.rectify(0, cview(small), view(out)), Status::InvalidArgument);
  EXPECT_EQ(rect.rectify(2, cview(img), view(out)), Status::InvalidArgument);
  EXPECT_EQ(rect.rectify_rows(0, cview(img), view(out), 10, 5), Status::InvalidArgument);
  EXPECT_EQ(rect.rectify_rows(0, cview(img), view(out), 0, 241), Status::InvalidArgument);
  EXPECT_EQ(rect.rejected_calls(), 5u);
  EXPECT_EQ(rect.rectify(0, cview(img), view(out)), Status::Ok);
}

}  // namespace
}  // namespace slipnav

namespace slipnav {
// calibration.yaml save + load keeps every number, the rational model's k4..k6 included.
TEST(StereoCalibrationFile, SaveLoadKeepsEveryCoefficient) {
  for (const bool rational : {false, true}) {
    StereoCalibration c;
    const double k[9] = {400.5, 0, 160.25, 0, 401.75, 120.125, 0, 0, 1};
    for (int i = 0; i < 9; ++i) c.k1[i] = c.k2[i] = k[i];
    for (int i = 0; i < 8; ++i) c.d1[i] = (i < 5 || rational) ? 0.001 * (i + 1) : 0.0;
    c.d2[1] = -0.25;
    c.t[0] = -0.12;
    c.image_width = 320;
    c.image_height = 240;
    c.rms_px = 0.3;
    const std::string path = ::testing::TempDir() + "/slipnav_calibration_" + (rational ? "8" : "5") + ".yaml";
    ASSERT_EQ(save_stereo_calibration(path.c_str(), c), Status::Ok);
    StereoCalibration back;
    ASSERT_EQ(load_stereo_calibration(path.c_str(), &back), Status::Ok);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(back.d1[i], c.d1[i]) << "rational " << rational << " d1[" << i << "]";
    for (int i = 0; i < 8; ++i) EXPECT_EQ(back.d2[i], c.d2[i]) << i;
    for (int i = 0; i < 9; ++i) EXPECT_EQ(back.k1[i], c.k1[i]) << i;
    EXPECT_EQ(back.t[0], c.t[0]);
    EXPECT_EQ(back.image_width, 320);
    std::remove(path.c_str());
  }
}
}  // namespace slipnav

namespace slipnav {
// A "-0.0" in a calibration file loads as +0.0: OpenCV saves both as "0.", so a -0.0 kept would make
// the file saved and loaded again differ in a bit (found by fuzz_calibration's round-trip property).
TEST(StereoCalibrationFile, NegativeZeroLoadsAsZeroSoSaveLoadIsBitIdentical) {
  const StereoCalibration c = test::example_calibration();
  const std::string path = ::testing::TempDir() + "/slipnav_calibration_negzero.yaml";
  ASSERT_EQ(save_stereo_calibration(path.c_str(), c), Status::Ok);
  // Write the file again with a "-0.0" in D1 (OpenCV never writes one itself).
  std::string text;
  {
    std::ifstream in(path);
    std::ostringstream all;
    all << in.rdbuf();
    text = all.str();
  }
  const std::size_t d1 = text.find("D1:");
  ASSERT_NE(d1, std::string::npos);
  const std::size_t open = text.find('[', d1);
  ASSERT_NE(open, std::string::npos);
  const std::size_t first = text.find_first_not_of(' ', open + 1);
  ASSERT_EQ(text.compare(first, 2, "0."), 0) << text.substr(open, 20);
  text.insert(first, "-");
  std::ofstream(path) << text;
  {
    CalYamlDoc doc;
    StereoCalibration edited;
    ASSERT_EQ(load_stereo_calibration(path.c_str(), &edited), Status::ChecksumMismatch);  // edited by hand
    ASSERT_EQ(stamp_calibration_crc(path.c_str(), &doc), Status::Ok) << doc.why;
  }
  StereoCalibration back;
  ASSERT_EQ(load_stereo_calibration(path.c_str(), &back), Status::Ok);
  EXPECT_FALSE(std::signbit(back.d1[0])) << "d1[0] " << back.d1[0];
  ASSERT_EQ(save_stereo_calibration(path.c_str(), back), Status::Ok);
  StereoCalibration again;
  ASSERT_EQ(load_stereo_calibration(path.c_str(), &again), Status::Ok);
  // Value and sign (a -0.0 must stay -0.0) of every coefficient survive the second round trip.
  for (std::size_t i = 0; i < std::size(back.d1); ++i) {
    EXPECT_EQ(back.d1[i], again.d1[i]) << i;
    EXPECT_EQ(std::signbit(back.d1[i]), std::signbit(again.d1[i])) << i;
  }
  std::remove(path.c_str());
}
}  // namespace slipnav
