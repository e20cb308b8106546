// Stereo benchmarks, our code against OpenCV in one run (one thread: cv::setNumThreads(1)):
//   matcher: SgmMatcher vs StereoSGBM (the settings) vs StereoBM, on Middlebury tsukuba and
//     venus when ../shared/data is present (SLIPNAV_DATA_DIR), and on a synthetic 320x240 pair
//     with 48 disparities (the rover's default) always;
//   rectification: our fixed-point remap vs cv::remap with the same maps (320x240 and 640x480).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "components/stereo/Rectifier.hpp"
#include "components/stereo/SgmMatcher.hpp"
#include "components/stereo/test/StereoTestScene.hpp"

namespace {

using namespace slipnav;

struct Pair {
  std::string name;
  cv::Mat left, right;
  int disparities = 0;
};

std::vector<Pair> load_pairs() {
  std::vector<Pair> pairs;
  const char* env = std::getenv("SLIPNAV_DATA_DIR");
  const std::string root = (env != nullptr ? std::string(env) : std::string(SLIPNAV_SOURCE_DIR) + "/../shared/data") +
                           "/stereo/middlebury/";
  struct Spec {
    const char* name;
    const char* l;
    const char* r;
    int d;
  };
  const Spec specs[] = {{"tsukuba", "im3.png", "im4.png", 16}, {"venus", "im2.png", "im6.png", 32}};
  for (const Spec& s : specs) {
    Pair p;
    p.name = s.name;
    p.left = cv::imread(root + s.name + "/" + s.l, cv::IMREAD_GRAYSCALE);
    p.right = cv::imread(root + s.name + "/" + s.r, cv::IMREAD_GRAYSCALE);
    p.disparities = s.d;
    if (!p.left.empty() && !p.right.empty()) pairs.push_back(p);
  }
  const test::SyntheticPair syn = test::make_pair(320, 240, 12, 40, 100);
  Pair p;
  p.name = "synthetic320x240";
  p.left = cv::Mat(240, 320, CV_8U, const_cast<std::uint8_t*>(syn.left.data())).clone();
  p.right = cv::Mat(240, 320, CV_8U, const_cast<std::uint8_t*>(syn.right.data())).clone();
  p.disparities = 48;
  pairs.push_back(p);
  return pairs;
}

void bench_slipnav(benchmark::State& state, Pair p) {
  SgmConfig c;
  c.max_width = p.left.cols;
  c.max_height = p.left.rows;
  c.max_disparities = p.disparities;
  InitArena arena;
  if (!arena.reserve(SgmMatcher::arena_bytes(c))) {
    state.SkipWithError("arena");
    return;
  }
  SgmMatcher m;
  if (!ok(m.init(arena, c))) {
    state.SkipWithError("init");
    return;
  }
  std::vector<float> d(p.left.total());
  ImageF32 out{d.data(), p.left.cols, p.left.rows, p.left.cols};
  const ConstImageU8 l(p.left.data, p.left.cols, p.left.rows, static_cast<std::int32_t>(p.left.step), 1);
  const ConstImageU8 r(p.right.data, p.right.cols, p.right.rows, static_cast<std::int32_t>(p.right.step), 1);
  for (auto _ : state) {
    if (!ok(m.match(l, r, p.disparities, out))) state.SkipWithError("match");
    benchmark::DoNotOptimize(d.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(p.left.total()));
}

void bench_sgbm(benchmark::State& state, Pair p) {
  cv::setNumThreads(1);
  cv::Ptr<cv::StereoSGBM> sgbm =
      cv::StereoSGBM::create(0, p.disparities, 5, 8 * 25, 32 * 25, 1, 63, 10, 100, 2, cv::StereoSGBM::MODE_SGBM);
  cv::Mat d;
  for (auto _ : state) {
    sgbm->compute(p.left, p.right, d);
    benchmark::DoNotOptimize(d.data);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(p.left.total()));
}

void bench_bm(benchmark::State& state, Pair p) {
  cv::setNumThreads(1);
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(p.disparities, 9);
  bm->setUniquenessRatio(10);
  bm->setSpeckleWindowSize(100);
  bm->setSpeckleRange(2);
  bm->setDisp12MaxDiff(1);
  cv::Mat d;
  for (auto _ : state) {
    bm->compute(p.left, p.right, d);
    benchmark::DoNotOptimize(d.data);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(p.left.total()));
}

struct Maps {
  cv::Mat mx, my;
  int w = 0, h = 0;
};

Maps rectification_maps(int w, int h) {
  const double k[9] = {0.9 * w, 0, w / 2.0 + 3, 0, 0.9 * w, h / 2.0 - 2, 0, 0, 1};
  const cv::Mat km(3, 3, CV_64F, const_cast<double*>(k));
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << -0.25, 0.08, 0.001, -0.0005, 0);
  const cv::Mat rv = (cv::Mat_<double>(3, 1) << 0.01, -0.015, 0.004);
  cv::Mat r;
  cv::Rodrigues(rv, r);
  cv::Mat p = km.clone();
  Maps m;
  m.w = w;
  m.h = h;
  cv::initUndistortRectifyMap(km, dist, r, p, cv::Size(w, h), CV_32FC1, m.mx, m.my);
  return m;
}

void bench_rectify_slipnav(benchmark::State& state, int w, int h) {
  const Maps m = rectification_maps(w, h);
  InitArena arena;
  if (!arena.reserve(Rectifier::arena_bytes(w, h))) return state.SkipWithError("arena");
  Rectifier rect;
  const float* px[2] = {m.mx.ptr<float>(0), m.mx.ptr<float>(0)};
  const float* py[2] = {m.my.ptr<float>(0), m.my.ptr<float>(0)};
  if (!ok(rect.init_from_maps(arena, w, h, w, h, px, py))) return state.SkipWithError("init");
  cv::Mat src(h, w, CV_8U), dst(h, w, CV_8U);
  cv::randu(src, 0, 255);
  for (auto _ : state) {
    if (!ok(rect.rectify(0, ConstImageU8(src.data, w, h, w, 1), ImageU8{dst.data, w, h, w, 1}))) {
      state.SkipWithError("rectify");
    }
    benchmark::DoNotOptimize(dst.data);
  }
  state.SetItemsProcessed(state.iterations() * w * h);
}

void bench_rectify_cv(benchmark::State& state, int w, int h) {
  cv::setNumThreads(1);
  const Maps m = rectification_maps(w, h);
  cv::Mat src(h, w, CV_8U), dst;
  cv::randu(src, 0, 255);
  for (auto _ : state) {
    cv::remap(src, dst, m.mx, m.my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    benchmark::DoNotOptimize(dst.data);
  }
  state.SetItemsProcessed(state.iterations() * w * h);
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  for (const Pair& p : load_pairs()) {
    benchmark::RegisterBenchmark(("Stereo/slipnav_sgm/" + p.name).c_str(), bench_slipnav, p)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("Stereo/opencv_sgbm/" + p.name).c_str(), bench_sgbm, p)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("Stereo/opencv_bm/" + p.name).c_str(), bench_bm, p)->Unit(benchmark::kMillisecond);
  }
  for (int s = 1; s <= 2; ++s) {
    benchmark::RegisterBenchmark(("Rectify/slipnav/" + std::to_string(320 * s) + "x" + std::to_string(240 * s)).c_str(),
                                 bench_rectify_slipnav, 320 * s, 240 * s)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("Rectify/cv_remap/" + std::to_string(320 * s) + "x" + std::to_string(240 * s)).c_str(),
                                 bench_rectify_cv, 320 * s, 240 * s)
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
