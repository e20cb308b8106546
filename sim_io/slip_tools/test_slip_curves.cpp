// Slip curves and the MLP baseline (ground tool evaluation; release build only: Eigen's dynamic
// matrices are slow without optimisation): analytic truth curves, time-ordered split, PNG plots.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "sim_io/slip_tools/Mlp.hpp"
#include "sim_io/slip_tools/SlipCurves.hpp"

namespace slipnav {
namespace {

std::string temp_dir(const char* name) {
  const char* base = std::getenv("TMPDIR");
  return std::string(base != nullptr ? base : "/tmp") + "/slipnav_test_" + name + "_" + std::to_string(::getpid());
}

TEST(Mlp, FitsASmoothFunction) {
  std::vector<double> x, y;
  for (int i = 0; i < 200; ++i) {
    const double a = -1.0 + 2.0 * i / 199.0;
    x.push_back(10.0 * a);
    x.push_back(0.0);
    y.push_back(30.0 * std::tanh(2.0 * a) + 5.0);
  }
  ground::MlpConfig c;
  c.iterations = 1500;
  ground::Mlp m(c);
  const double mse = m.train(x, y, 2);
  EXPECT_LT(mse, 1.0);
  const double in[2] = {5.0, 0.0};
  EXPECT_NEAR(m.predict(in), 30.0 * std::tanh(1.0) + 5.0, 2.0);
}

// Analytic truth (a sigmoid in pitch, as a soft-soil curve): time-ordered split, LWPR and MLP
// held-out errors near the noise level, LWPR refuses the unseen steep downslope, PNG written.
TEST(SlipCurves, LearnsAnalyticCurvesAndRefusesUnseenSlopes) {
  std::vector<ground::TruthCurve> truth = {
      [](double p, double) { return 4.0 + 70.0 / (1.0 + std::exp(-(p - 11.0) / 2.5)); },
      [](double p, double r) { return 2.0 + 1.5 * p + 0.1 * r; }};
  const std::vector<ground::SlipSample> samples = ground::synthetic_traverse(truth, {2.0, 2.0}, 600, 3);
  ground::SlipCurveOptions opt;
  opt.mlp.iterations = 1500;
  const std::string dir = temp_dir("curves");
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  opt.png_dir = dir;
  const auto res = ground::evaluate_slip_curves(samples, {"sand", "gravel"}, truth, opt);
  ASSERT_EQ(res.size(), 2u);
  for (const auto& r : res) {
    std::printf("%s: RMS LWPR %.2f (%zu unanswered) MLP %.2f; vs truth LWPR %.2f MLP %.2f; at -20 deg LWPR %s MLP %.1f truth %.1f\n",
                r.name.c_str(), r.rms_lwpr, r.lwpr_unanswered, r.rms_mlp, r.rms_lwpr_vs_truth, r.rms_mlp_vs_truth,
                r.probe_lwpr_valid ? "answers" : "no answer", r.probe_mlp, r.probe_truth);
    EXPECT_EQ(r.n_train, 300u);
    EXPECT_LT(r.rms_lwpr, 4.0);  // noise sigma 2 %
    EXPECT_LT(r.rms_lwpr_vs_truth, 3.0);
    EXPECT_LT(r.lwpr_unanswered, r.n_test / 10);
    EXPECT_LT(r.train_pitch_min, -2.0);
    EXPECT_FALSE(r.probe_lwpr_valid);
    EXPECT_TRUE(std::isfinite(r.probe_mlp));
    const cv::Mat img = cv::imread(r.png);
    EXPECT_EQ(img.cols, 900);
    EXPECT_EQ(img.rows, 600);
  }
  ASSERT_EQ(std::system(("rm -rf " + dir).c_str()), 0);
}

}  // namespace
}  // namespace slipnav
