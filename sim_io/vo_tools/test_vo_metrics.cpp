// The VO evaluation's trajectory metrics on trajectories whose errors are known by construction.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_io/vo_tools/VoMetrics.hpp"

namespace slipnav::voeval {
namespace {

std::vector<PoseSample> straight(int n, double step_m, double scale) {
  std::vector<PoseSample> p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    p[static_cast<std::size_t>(i)].t_s = 0.1 * i;
    p[static_cast<std::size_t>(i)].t = Eigen::Vector3d(0, 0, step_m * scale * i);
  }
  return p;
}

TEST(VoMetrics, ScaleErrorIsThePercentOfEverySegment) {
  const auto truth = straight(61, 1.0, 1.0);
  const auto est = straight(61, 1.0, 1.02);  // 2 % long
  const TrajectoryScore s = score_trajectory(truth, est, {10, 20, 30, 40});
  EXPECT_NEAR(s.translation_error_pct, 2.0, 1e-9);
  EXPECT_NEAR(s.endpoint_drift_pct, 2.0, 1e-9);
  EXPECT_NEAR(s.rotation_error_deg_per_m, 0.0, 1e-12);
  // Starts 0..50 fit 10 m, 0..40 fit 20 m, ...: 51 + 41 + 31 + 21.
  EXPECT_EQ(s.segments, 144u);
  EXPECT_NEAR(path_length_m(truth), 60.0, 1e-12);
}

TEST(VoMetrics, AHeadingErrorShowsAsRotationPerMetreAndAsTranslationError) {
  const auto truth = straight(41, 1.0, 1.0);
  auto est = truth;
  const double yaw = 0.01;  // rad per metre travelled, about the camera's y axis
  for (std::size_t i = 0; i < est.size(); ++i) {
    est[i].r = Eigen::AngleAxisd(yaw * static_cast<double>(i), Eigen::Vector3d::UnitY()).toRotationMatrix();
  }
  const TrajectoryScore s = score_trajectory(truth, est, {10});
  EXPECT_NEAR(s.rotation_error_deg_per_m, yaw * 180.0 / M_PI, 1e-9);
  // Positions exact, attitude wrong: the relative motion seen from the wrong attitude is wrong.
  EXPECT_GT(s.translation_error_pct, 0.5);
}

TEST(VoMetrics, TooShortForAnySegmentIsNotANumber) {
  const TrajectoryScore s = score_trajectory(straight(5, 1.0, 1.0), straight(5, 1.0, 1.0), {10});
  EXPECT_EQ(s.segments, 0u);
  EXPECT_TRUE(std::isnan(s.translation_error_pct));
}

}  // namespace
}  // namespace slipnav::voeval
