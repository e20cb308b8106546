// Real data (label realdata): stereo calibration on OpenCV's 13 chessboard pairs; the reprojection
// error stays below half a pixel, the rig is the ~6.5 cm horizontal pair, and the written
// calibration.yaml loads back and rectifies with our remap.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sys/stat.h>

#include "platform/testing/RealData.hpp"
#include "components/stereo/Rectifier.hpp"
#include "sim_io/stereo_tools/CalibrateStereo.hpp"

namespace slipnav::ground {
namespace {

std::string data_dir() {
  const char* env = std::getenv("SLIPNAV_DATA_DIR");
  return env != nullptr ? std::string(env) : std::string(SLIPNAV_SOURCE_DIR) + "/../shared/data";
}

TEST(CalibrateStereoRealData, OpenCvChessboardPairs) {
  const std::string list = data_dir() + "/stereo/calibration/stereo_calib.xml";
  struct stat st {};
  if (::stat(list.c_str(), &st) != 0) SLIPNAV_DATA_ABSENT() << "no calibration data at " << list;
  std::vector<std::pair<std::string, std::string>> pairs;
  std::string err;
  ASSERT_TRUE(read_image_list(list, &pairs, &err)) << err;
  EXPECT_EQ(pairs.size(), 13u);
  StereoCalibrationReport rep;
  ASSERT_TRUE(calibrate_stereo(pairs, 9, 6, 0.025, &rep, &err)) << err;
  std::printf("pairs %d/%d rms stereo %.3f left %.3f right %.3f px, baseline %.4f m\n", rep.pairs_used,
              rep.pairs_total, rep.rms_px, rep.left_rms_px, rep.right_rms_px, rep.baseline_m);
  EXPECT_GE(rep.pairs_used, 10);
  EXPECT_LT(rep.rms_px, 0.5);
  EXPECT_LT(rep.left_rms_px, 0.5);
  EXPECT_GT(rep.baseline_m, 0.02);
  EXPECT_LT(rep.baseline_m, 0.2);
  EXPECT_LT(rep.calibration.t[0], 0.0);  // the right camera sits to the right: x_r = R x_l + T, T_x < 0

  const std::string yaml = ::testing::TempDir() + "/slipnav_calibration_test.yaml";
  ASSERT_EQ(save_stereo_calibration(yaml.c_str(), rep.calibration), Status::Ok);
  StereoCalibration back;
  ASSERT_EQ(load_stereo_calibration(yaml.c_str(), &back), Status::Ok);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(back.k1[i], rep.calibration.k1[i], 1e-9);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back.t[i], rep.calibration.t[i], 1e-12);
  EXPECT_EQ(back.image_width, 640);

  // Rectified with our remap, the board's corners in the two views lie on the same rows.
  InitArena arena;
  ASSERT_TRUE(arena.reserve(Rectifier::arena_bytes(640, 480)));
  Rectifier rect;
  ASSERT_EQ(rect.init(arena, back), Status::Ok);
  EXPECT_NEAR(rect.baseline_m(), rep.baseline_m, 0.01 * rep.baseline_m);
  cv::Mat l = cv::imread(pairs[0].first, cv::IMREAD_GRAYSCALE), r = cv::imread(pairs[0].second, cv::IMREAD_GRAYSCALE);
  cv::Mat rl(480, 640, CV_8U), rr(480, 640, CV_8U);
  ASSERT_EQ(rect.rectify(0, ConstImageU8(l.data, 640, 480, 640, 1), ImageU8{rl.data, 640, 480, 640, 1}), Status::Ok);
  ASSERT_EQ(rect.rectify(1, ConstImageU8(r.data, 640, 480, 640, 1), ImageU8{rr.data, 640, 480, 640, 1}), Status::Ok);
  std::vector<cv::Point2f> cl, cr;
  ASSERT_TRUE(cv::findChessboardCorners(rl, cv::Size(9, 6), cl));
  ASSERT_TRUE(cv::findChessboardCorners(rr, cv::Size(9, 6), cr));
  double worst = 0;
  for (std::size_t i = 0; i < cl.size(); ++i) worst = std::max(worst, std::fabs(static_cast<double>(cl[i].y - cr[i].y)));
  EXPECT_LT(worst, 2.0) << "rows differ after rectification";
}

}  // namespace
}  // namespace slipnav::ground
