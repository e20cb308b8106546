// Visual odometry on real data (label realdata): KITTI odometry clip kitti_clip_a (51 pairs,
// 59.9 m), ours beside the stock-OpenCV reference in the same run. The goal of issue 15: a
// KITTI-style translation error of at most 1.0 % and no worse than the reference.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <sys/stat.h>

#include "sim_io/vo_tools/VoRun.hpp"

namespace slipnav::voeval {
namespace {

std::string data_root() {
  const char* env = std::getenv("SLIPNAV_DATA_DIR");
  return env != nullptr ? std::string(env) : std::string(SLIPNAV_SOURCE_DIR) + "/../shared/data";
}

TEST(VoRealData, KittiClipWithinOnePercentAndBetterThanTheOpenCvReference) {
  const std::string dir = data_root() + "/vo/kitti_clip_a";
  struct stat st {};
  if (::stat((dir + "/calib.txt").c_str(), &st) != 0) {
    if (std::getenv("SLIPNAV_REQUIRE_DATA") != nullptr) FAIL() << "no KITTI clip at " << dir;
    GTEST_SKIP() << "no KITTI clip at " << dir;
  }
  VoDataset ds;
  std::string err;
  ASSERT_TRUE(load_kitti(dir, &ds, &err)) << err;
  VoRunResult ours, ref;
  ASSERT_TRUE(run_both(ds, &ours, &ref, &err)) << err;
  const std::vector<double> lengths = {10, 20, 30, 40};
  auto world = [&](const std::vector<PoseSample>& est) {
    std::vector<PoseSample> w = est;
    for (std::size_t i = 0; i < w.size(); ++i) {
      w[i].r = ds.truth[0].r * est[i].r;
      w[i].t = ds.truth[0].r * est[i].t + ds.truth[0].t;
    }
    return w;
  };
  const TrajectoryScore a = score_trajectory(ds.truth, world(ours.poses), lengths);
  const TrajectoryScore b = score_trajectory(ds.truth, world(ref.poses), lengths);
  EXPECT_EQ(a.segments, 119u);
  EXPECT_LE(a.translation_error_pct, 1.0) << "reference " << b.translation_error_pct;
  EXPECT_LE(a.translation_error_pct, b.translation_error_pct);
  EXPECT_LE(a.rotation_error_deg_per_m, b.rotation_error_deg_per_m);
  EXPECT_EQ(ours.failures, 0);
  std::printf("slipnav %.3f %% (%.4f deg/m, drift %.3f %%), opencv_reference %.3f %% (%.4f deg/m, drift %.3f %%)\n",
              a.translation_error_pct, a.rotation_error_deg_per_m, a.endpoint_drift_pct, b.translation_error_pct,
              b.rotation_error_deg_per_m, b.endpoint_drift_pct);
}

}  // namespace
}  // namespace slipnav::voeval
