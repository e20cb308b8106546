// Real data (label realdata): our matcher against OpenCV's StereoSGBM on the Middlebury pairs,
// measured in the same run. Skips when ../shared/data is absent.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>

#include "platform/testing/RealData.hpp"
#include "sim_io/stereo_tools/StereoEvalCore.hpp"

namespace slipnav::ground {
namespace {

std::string data_dir() {
  const char* env = std::getenv("SLIPNAV_DATA_DIR");
  return env != nullptr ? std::string(env) : std::string(SLIPNAV_SOURCE_DIR) + "/../shared/data";
}

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

struct Pair {
  const char* name;
  const char* left;
  const char* right;
  const char* truth;
  double scale;
  int max_disparity;
};

constexpr Pair kPairs[] = {
    {"tsukuba", "im3.png", "im4.png", "disp3.pgm", 16, 16},
    {"venus", "im2.png", "im6.png", "disp2.pgm", 8, 32},
    {"teddy", "im2.png", "im6.png", "disp2.png", 4, 64},
    {"cones", "im2.png", "im6.png", "disp2.png", 4, 64},
};

TEST(StereoRealData, MiddleburyNoWorseThanSgbmOnAverage) {
  const std::string root = data_dir() + "/stereo/middlebury";
  if (!exists(root + "/tsukuba/im3.png")) SLIPNAV_DATA_ABSENT() << "no Middlebury data at " << root;
  double ours_sum = 0, sgbm_sum = 0;
  for (const Pair& p : kPairs) {
    const std::string dir = root + "/" + p.name + "/";
    cv::Mat l, r, t;
    std::string err;
    ASSERT_TRUE(load_grey(dir + p.left, &l, &err) && load_grey(dir + p.right, &r, &err) &&
                load_truth(dir + p.truth, p.scale, &t, &err))
        << err;
    PairScores s;
    ASSERT_TRUE(score_pair(l, r, t, p.max_disparity, 1, &s, &err)) << err;
    std::printf("%-8s bad>1px: slipnav %.2f%% (density %.1f%%), sgbm %.2f%%, bm %.2f%%\n", p.name,
                100 * s.slipnav.bad_pixel_rate, 100 * s.slipnav.density, 100 * s.opencv_sgbm.bad_pixel_rate,
                100 * s.opencv_bm.bad_pixel_rate);
    // The reference behaves as the issue measured it (8.05, 9.95, 26.43, 23.46 %).
    EXPECT_LT(s.opencv_sgbm.bad_pixel_rate, 0.30);
    // Per pair: never far behind SGBM (tsukuba is our weakest, about 1.3 points behind).
    EXPECT_LE(s.slipnav.bad_pixel_rate, s.opencv_sgbm.bad_pixel_rate + 0.025) << p.name;
    EXPECT_GT(s.slipnav.density, 0.85) << p.name;
    ours_sum += s.slipnav.bad_pixel_rate;
    sgbm_sum += s.opencv_sgbm.bad_pixel_rate;
  }
  // On average at least 3 points better than SGBM (measured: 11.9 % against 16.9 %).
  EXPECT_LE(ours_sum / 4, sgbm_sum / 4 - 0.03);
}

TEST(StereoRealData, AloeFullSizeNoWorseThanSgbm) {
  const std::string dir = data_dir() + "/stereo/aloe/";
  if (!exists(dir + "aloeL.jpg")) SLIPNAV_DATA_ABSENT() << "no Aloe data at " << dir;
  cv::Mat l, r, t;
  std::string err;
  // Full size (1282 x 1110), truth in pixels (scale 1), disparities up to 211.
  ASSERT_TRUE(load_grey(dir + "aloeL.jpg", &l, &err) && load_grey(dir + "aloeR.jpg", &r, &err) &&
              load_truth(dir + "aloeGT.png", 1.0, &t, &err))
      << err;
  PairScores s;
  ASSERT_TRUE(score_pair(l, r, t, 224, 1, &s, &err)) << err;
  std::printf("aloe     bad>1px: slipnav %.2f%% (density %.1f%%, %.0f ms), sgbm %.2f%% (%.0f ms), bm %.2f%%\n",
              100 * s.slipnav.bad_pixel_rate, 100 * s.slipnav.density, s.slipnav.time_ms,
              100 * s.opencv_sgbm.bad_pixel_rate, s.opencv_sgbm.time_ms, 100 * s.opencv_bm.bad_pixel_rate);
  EXPECT_LE(s.slipnav.bad_pixel_rate, s.opencv_sgbm.bad_pixel_rate - 0.03);  // measured 24 % vs 33 %
  EXPECT_GT(s.slipnav.density, 0.8);
}

}  // namespace
}  // namespace slipnav::ground
