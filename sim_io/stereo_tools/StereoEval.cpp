// `slipnav stereo-eval`: our matcher against OpenCV's StereoSGBM and StereoBM on one pair with
// ground truth; writes DIR/metrics.json and one disparity PNG per matcher.
//   slipnav stereo-eval --left L --right R --truth GT --truth-scale S --max-disparity D --out DIR
//                       [--repeats N]
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <memory>
#include <string>

#include "sim_io/app/Commands.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/stereo_tools/StereoEvalCore.hpp"

namespace slipnav::app {
namespace {

std::string score_json(const ground::MatcherScore& s) {
  ground::JsonObject o;
  o.add("bad_pixel_rate", s.bad_pixel_rate).add("density", s.density).add("time_ms", s.time_ms);
  return o.str(0);
}

struct StereoEvalOptions {
  std::string left, right, truth, out;
  double truth_scale = 1.0;
  int max_disparity = 64;
  int repeats = 3;
};

int stereo_eval(const StereoEvalOptions& o) {
  const std::string& left = o.left;
  const std::string& right = o.right;
  const std::string& truth_path = o.truth;
  const double scale = o.truth_scale;
  const int max_disp = o.max_disparity;
  const std::string& out = o.out;
  const int repeats = o.repeats;
  std::string error;
  cv::Mat l, r, truth;
  if (!ground::load_grey(left, &l, &error) || !ground::load_grey(right, &r, &error) ||
      !ground::load_truth(truth_path, scale, &truth, &error)) {
    std::fprintf(stderr, "stereo-eval: %s\n", error.c_str());
    return 1;
  }
  ground::PairScores scores;
  if (!ground::score_pair(l, r, truth, static_cast<int>(max_disp), static_cast<int>(repeats), &scores, &error)) {
    std::fprintf(stderr, "stereo-eval: %s\n", error.c_str());
    return 1;
  }
  if (!make_dirs(out)) {
    std::fprintf(stderr, "stereo-eval: cannot create %s\n", out.c_str());
    return 1;
  }
  ground::JsonObject metrics;
  metrics.add_raw("slipnav", score_json(scores.slipnav))
      .add_raw("opencv_sgbm", score_json(scores.opencv_sgbm))
      .add_raw("opencv_bm", score_json(scores.opencv_bm));
  if (!metrics.write(out + "/metrics.json")) {
    std::fprintf(stderr, "stereo-eval: cannot write %s/metrics.json\n", out.c_str());
    return 1;
  }
  const int nd = static_cast<int>(max_disp);
  try {
    cv::imwrite(out + "/disparity_slipnav.png", ground::disparity_png(scores.slipnav.disparity, nd));
    cv::imwrite(out + "/disparity_opencv_sgbm.png", ground::disparity_png(scores.opencv_sgbm.disparity, nd));
    cv::imwrite(out + "/disparity_opencv_bm.png", ground::disparity_png(scores.opencv_bm.disparity, nd));
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "stereo-eval: %s\n", e.what());
    return 1;
  }
  std::printf("%-12s %10s %8s %9s\n", "matcher", "bad>1px", "density", "time_ms");
  const ground::MatcherScore* all[3] = {&scores.slipnav, &scores.opencv_sgbm, &scores.opencv_bm};
  const char* names[3] = {"slipnav", "opencv_sgbm", "opencv_bm"};
  for (int i = 0; i < 3; ++i) {
    std::printf("%-12s %9.2f%% %7.1f%% %9.2f\n", names[i], 100.0 * all[i]->bad_pixel_rate, 100.0 * all[i]->density,
                all[i]->time_ms);
  }
  return 0;
}

}  // namespace

Job declare_stereo_eval(CLI::App& cmd) {
  auto o = std::make_shared<StereoEvalOptions>();
  cmd.add_option("--left", o->left, "left image")->required();
  cmd.add_option("--right", o->right, "right image")->required();
  cmd.add_option("--truth", o->truth, "ground-truth disparity image")->required();
  cmd.add_option("--truth-scale", o->truth_scale, "truth pixel value per pixel of disparity")->check(CLI::PositiveNumber);
  cmd.add_option("--max-disparity", o->max_disparity, "disparity search range, px")->check(CLI::Range(1, 256));
  cmd.add_option("--out", o->out, "output directory: metrics.json, disparity PNGs")->required();
  cmd.add_option("--repeats", o->repeats, "timing repeats per matcher (the best is kept)")->check(CLI::Range(1, 1000));
  return [o] { return stereo_eval(*o); };
}

}  // namespace slipnav::app
