// `slipnav slip-curves`: learned slip-vs-slope curves per terrain (LWPR and MLP) against truth.
#include "sim_io/slip_tools/SlipCurves.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "components/lwpr/CrossFunction.hpp"
#include "components/slip_regressor/SlipRegressor.hpp"
#include "platform/os/Clock.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/sim/SlipModel.hpp"
#include "sim_io/sim/Terrain.hpp"

namespace slipnav::ground {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// One SlipRegressor (all classes, X axis) in its own small topology-free init context.
struct Regressor {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  InitArena arena;
  std::unique_ptr<SlipRegressor> reg;
  bool ok_ = false;
  Regressor(int classes, const LwprConfig& lwpr) {
    SlipRegressorConfig c;
    c.lwpr = lwpr;
    c.class_count = classes;
    c.axis_enabled[0] = true;
    c.axis_enabled[1] = false;
    c.axis_enabled[2] = false;
    c.max_fields = 128;
    reg = std::make_unique<SlipRegressor>(c);
    if (!arena.reserve(8u << 20)) return;
    InitContext ctx{&arena, &events, &telemetry, &clock, 1};
    ok_ = slipnav::ok(reg->init(ctx));
  }
};

double rms(double sum_sq, std::size_t n) { return n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0; }

void plot(const std::string& path, const SlipCurveResult& r, const std::vector<SlipSample>& train,
          const TruthCurve& truth, const SlipRegressor& reg, const Mlp& mlp) {
  const int W = 900, H = 600, left = 80, right = 30, top = 50, bottom = 70;
  const double x0 = -25, x1 = 25, y0 = -40, y1 = 100;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double x) { return static_cast<int>(std::lround(left + (x - x0) / (x1 - x0) * (W - left - right))); };
  auto py = [&](double y) { return static_cast<int>(std::lround(H - bottom - (y - y0) / (y1 - y0) * (H - top - bottom))); };
  const cv::Scalar grid(230, 230, 230), axis(0, 0, 0);
  for (double x = x0; x <= x1 + 1e-9; x += 5) {
    cv::line(img, {px(x), py(y0)}, {px(x), py(y1)}, grid, 1);
    char t[16];
    std::snprintf(t, sizeof t, "%g", x);
    cv::putText(img, t, {px(x) - 10, py(y0) + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
  }
  for (double y = y0; y <= y1 + 1e-9; y += 20) {
    cv::line(img, {px(x0), py(y)}, {px(x1), py(y)}, grid, 1);
    char t[16];
    std::snprintf(t, sizeof t, "%g", y);
    cv::putText(img, t, {left - 40, py(y) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {px(x0), py(y1)}, {px(x1), py(y0)}, axis, 1);
  cv::line(img, {px(0), py(y0)}, {px(0), py(y1)}, cv::Scalar(160, 160, 160), 1);
  cv::line(img, {px(x0), py(0)}, {px(x1), py(0)}, cv::Scalar(160, 160, 160), 1);
  // Training range.
  cv::rectangle(img, {px(r.train_pitch_min), py(y1) + 1}, {px(r.train_pitch_max), py(y1) + 6}, cv::Scalar(0, 160, 0), cv::FILLED);
  for (const SlipSample& s : train) {
    if (s.slip_x_pct >= y0 && s.slip_x_pct <= y1) cv::circle(img, {px(s.pitch_deg), py(s.slip_x_pct)}, 2, cv::Scalar(170, 170, 170), cv::FILLED);
  }
  const cv::Scalar c_truth(0, 0, 0), c_lwpr(200, 80, 0), c_mlp(0, 0, 220);
  cv::Point prev_t{-1, -1}, prev_l{-1, -1}, prev_m{-1, -1};
  for (double x = x0; x <= x1 + 1e-9; x += 0.25) {
    const auto clampy = [&](double y) { return std::min(y1, std::max(y0, y)); };
    if (truth) {
      const cv::Point p{px(x), py(clampy(truth(x, 0.0)))};
      if (prev_t.x >= 0) cv::line(img, prev_t, p, c_truth, 2, cv::LINE_AA);
      prev_t = p;
    }
    const SlipAxisPrediction l = reg.predict(r.cls, x, 0.0, SlipAxis::X);
    if (l.valid) {
      const cv::Point p{px(x), py(clampy(l.slip_pct))};
      if (prev_l.x >= 0) cv::line(img, prev_l, p, c_lwpr, 2, cv::LINE_AA);
      prev_l = p;
    } else {
      prev_l = {-1, -1};
    }
    const double in[2] = {x, 0.0};
    const cv::Point pm{px(x), py(clampy(mlp.predict(in)))};
    if (prev_m.x >= 0 && (static_cast<int>(x * 4) % 4) < 2) cv::line(img, prev_m, pm, c_mlp, 2, cv::LINE_AA);  // dashed
    prev_m = pm;
  }
  char title[160];
  std::snprintf(title, sizeof title, "%s: slip X vs pitch (roll 0)   held-out RMS: LWPR %.1f %%, MLP %.1f %%", r.name.c_str(),
                r.rms_lwpr, r.rms_mlp);
  cv::putText(img, title, {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.55, axis, 1, cv::LINE_AA);
  cv::putText(img, "pitch [deg] (> 0 uphill)", {W / 2 - 100, H - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, axis, 1, cv::LINE_AA);
  cv::Mat ylabel(30, 220, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(ylabel, "slip X [%]", {40, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, axis, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(ylabel, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  rotated.copyTo(img(cv::Rect(5, H / 2 - 110, rotated.cols, rotated.rows)));
  const int lx = px(x0) + 15;
  int ly = py(y1) + 25;
  auto legend = [&](const cv::Scalar& c, const char* text) {
    cv::line(img, {lx, ly - 4}, {lx + 30, ly - 4}, c, 2, cv::LINE_AA);
    cv::putText(img, text, {lx + 38, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
    ly += 20;
  };
  if (truth) legend(c_truth, "truth (simulator curve)");
  legend(c_lwpr, "LWPR (drawn only where it answers)");
  legend(c_mlp, "MLP baseline (dashed)");
  cv::circle(img, {lx + 15, ly - 4}, 3, cv::Scalar(170, 170, 170), cv::FILLED);
  cv::putText(img, "training steps; green bar: training pitch range", {lx + 38, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
  try {
    cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "slip-curves: cannot write %s: %s\n", path.c_str(), e.what());
  }
}

}  // namespace

std::vector<SlipSample> synthetic_traverse(const std::vector<TruthCurve>& truth, const std::vector<double>& noise_pct,
                                           int steps_per_class, std::uint64_t seed) {
  std::vector<SlipSample> out;
  cross::Rng rng(seed);
  for (std::size_t c = 0; c < truth.size(); ++c) {
    double noise = 0.0;
    const double sigma = c < noise_pct.size() ? noise_pct[c] : 2.0;
    const double ar = std::exp(-1.0 / 3.0);  // correlation over about three steps
    const double phase = rng.uniform(0.0, 6.283185307179586);
    for (int k = 0; k < steps_per_class; ++k) {
      SlipSample s;
      s.cls = static_cast<std::int32_t>(c);
      const double t = static_cast<double>(k);
      s.pitch_deg = 6.0 + 9.0 * std::sin(6.283185307179586 * t / 150.0 + phase) + 2.0 * std::sin(t / 11.0) +
                    0.5 * rng.normal();
      s.roll_deg = 6.0 * std::sin(6.283185307179586 * t / 97.0 + 2.0 * phase);
      noise = ar * noise + std::sqrt(1.0 - ar * ar) * sigma * rng.normal();
      s.truth_x_pct = truth[c](s.pitch_deg, s.roll_deg);
      s.slip_x_pct = s.truth_x_pct + noise;
      out.push_back(s);
    }
  }
  return out;
}

bool read_truth_steps(const std::string& path, std::vector<SlipSample>& out, int& class_count, std::string* error) {
  out.clear();
  class_count = 0;
  std::ifstream in(path);
  if (!in) {
    if (error) *error = "cannot open " + path;
    return false;
  }
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cols;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cols.push_back(c);
  }
  auto col = [&](const char* name) {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (cols[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int i_valid = col("valid"), i_pitch = col("pitch_rad"), i_roll = col("roll_rad"), i_class = col("class"),
            i_slip = col("slip_x_pct"), i_model = col("model_slip_x_pct");
  if (i_valid < 0 || i_pitch < 0 || i_roll < 0 || i_class < 0 || i_slip < 0) {
    if (error) *error = path + ": missing columns (valid, pitch_rad, roll_rad, class, slip_x_pct)";
    return false;
  }
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(std::strtod(c.c_str(), nullptr));
    if (v.size() < cols.size()) {
      if (error) *error = path + ":" + std::to_string(row) + ": short row";
      return false;
    }
    if (v[static_cast<std::size_t>(i_valid)] == 0.0) continue;
    SlipSample s;
    s.cls = static_cast<std::int32_t>(v[static_cast<std::size_t>(i_class)]);
    s.pitch_deg = v[static_cast<std::size_t>(i_pitch)] / kDeg;
    s.roll_deg = v[static_cast<std::size_t>(i_roll)] / kDeg;
    s.slip_x_pct = v[static_cast<std::size_t>(i_slip)];
    s.truth_x_pct = i_model >= 0 ? v[static_cast<std::size_t>(i_model)] : std::nan("");
    if (s.cls < 0 || s.cls >= kMaxTerrainClasses || !std::isfinite(s.pitch_deg) || !std::isfinite(s.slip_x_pct)) continue;
    class_count = std::max(class_count, s.cls + 1);
    out.push_back(s);
  }
  return true;
}

std::vector<SlipCurveResult> evaluate_slip_curves(const std::vector<SlipSample>& samples,
                                                  const std::vector<std::string>& names,
                                                  const std::vector<TruthCurve>& truth, const SlipCurveOptions& opt) {
  std::vector<SlipCurveResult> results;
  int classes = 0;
  for (const SlipSample& s : samples) classes = std::max(classes, s.cls + 1);
  if (classes == 0 || classes > kMaxTerrainClasses) return results;
  Regressor R(classes, opt.lwpr);
  if (!R.ok_) return results;
  for (int c = 0; c < classes; ++c) {
    std::vector<SlipSample> seq;
    for (const SlipSample& s : samples) {
      if (s.cls == c) seq.push_back(s);
    }
    if (seq.size() < 20) continue;
    SlipCurveResult r;
    r.cls = c;
    r.name = c < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(c)] : "class " + std::to_string(c);
    r.n_train = static_cast<std::size_t>(std::lround(opt.train_fraction * static_cast<double>(seq.size())));
    r.n_train = std::min(std::max<std::size_t>(r.n_train, 1), seq.size() - 1);
    r.n_test = seq.size() - r.n_train;
    const std::vector<SlipSample> train(seq.begin(), seq.begin() + static_cast<std::ptrdiff_t>(r.n_train));
    r.train_pitch_min = 1e9;
    r.train_pitch_max = -1e9;
    std::vector<double> mx, my;
    for (const SlipSample& s : train) {
      r.train_pitch_min = std::min(r.train_pitch_min, s.pitch_deg);
      r.train_pitch_max = std::max(r.train_pitch_max, s.pitch_deg);
      mx.push_back(s.pitch_deg);
      mx.push_back(s.roll_deg);
      my.push_back(s.slip_x_pct);
    }
    for (int e = 0; e < std::max(1, opt.epochs); ++e) {
      for (const SlipSample& s : train) (void)R.reg->learn_one(c, SlipAxis::X, s.pitch_deg, s.roll_deg, s.slip_x_pct);
    }
    Mlp mlp(opt.mlp);
    mlp.train(mx, my, 2);
    double se_l = 0, se_m = 0, se_lt = 0, se_mt = 0;
    std::size_t n_l = 0, n_t = 0;
    for (std::size_t i = r.n_train; i < seq.size(); ++i) {
      const SlipSample& s = seq[i];
      const SlipAxisPrediction l = R.reg->predict(c, s.pitch_deg, s.roll_deg, SlipAxis::X);
      const double in[2] = {s.pitch_deg, s.roll_deg};
      const double m = mlp.predict(in);
      se_m += (m - s.slip_x_pct) * (m - s.slip_x_pct);
      const bool has_truth = std::isfinite(s.truth_x_pct);
      if (has_truth) se_mt += (m - s.truth_x_pct) * (m - s.truth_x_pct);
      if (l.valid) {
        se_l += (l.slip_pct - s.slip_x_pct) * (l.slip_pct - s.slip_x_pct);
        ++n_l;
        if (has_truth) {
          se_lt += (l.slip_pct - s.truth_x_pct) * (l.slip_pct - s.truth_x_pct);
          ++n_t;
        }
      } else {
        ++r.lwpr_unanswered;
      }
    }
    r.rms_lwpr = rms(se_l, n_l);
    r.rms_mlp = rms(se_m, r.n_test);
    r.rms_lwpr_vs_truth = rms(se_lt, n_t);
    r.rms_mlp_vs_truth = rms(se_mt, n_t);
    r.lwpr_fields = R.reg->model(c, SlipAxis::X).field_count();
    const SlipAxisPrediction probe = R.reg->predict(c, opt.probe_pitch_deg, 0.0, SlipAxis::X);
    r.probe_lwpr_valid = probe.valid;
    r.probe_lwpr = probe.valid ? probe.slip_pct : std::nan("");
    const double pin[2] = {opt.probe_pitch_deg, 0.0};
    r.probe_mlp = mlp.predict(pin);
    const TruthCurve* tc = c < static_cast<int>(truth.size()) && truth[static_cast<std::size_t>(c)] ? &truth[static_cast<std::size_t>(c)] : nullptr;
    r.probe_truth = tc ? (*tc)(opt.probe_pitch_deg, 0.0) : std::nan("");
    if (!opt.png_dir.empty()) {
      std::string file = r.name;
      for (char& ch : file) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      r.png = opt.png_dir + "/slip_curve_" + file + ".png";
      plot(r.png, r, train, tc ? *tc : TruthCurve{}, *R.reg, mlp);
    }
    results.push_back(r);
  }
  return results;
}

}  // namespace slipnav::ground

namespace slipnav::app {

namespace {

struct SlipCurvesOptions {
  std::string out, scenario = "lagr-offroad", stream;
  long long seed = 1, steps = 800;
  ground::SlipCurveOptions curves;
};

int slip_curves(const SlipCurvesOptions& options) {
  const std::string& out = options.out;
  const std::string& scenario = options.scenario;
  const long long seed = options.seed;
  const long long steps = options.steps;
  const std::string& stream = options.stream;
  ground::SlipCurveOptions opt = options.curves;
  if (!make_dirs(out)) {
    std::fprintf(stderr, "slip-curves: cannot create %s: %s\n", out.c_str(), std::strerror(errno));
    return 1;
  }
  sim::Scenario sc;
  if (!sim::make_scenario(scenario, static_cast<std::uint64_t>(seed), sc)) {
    std::fprintf(stderr, "slip-curves: unknown scenario '%s' (known: %s)\n", scenario.c_str(), sim::scenario_names());
    return 1;
  }
  std::vector<std::string> names;
  std::vector<ground::TruthCurve> truth;
  std::vector<double> noise;
  for (const sim::TerrainClass& c : sc.terrain.classes) {
    names.push_back(c.name);
    const sim::ClassSlip cs = c.slip;
    truth.push_back([cs](double pitch_deg, double roll_deg) {
      return sim::model_slip(cs, pitch_deg * 3.14159265358979323846 / 180.0, roll_deg * 3.14159265358979323846 / 180.0).x;
    });
    noise.push_back(cs.noise_pct);
  }
  std::vector<ground::SlipSample> samples;
  std::string source;
  if (!stream.empty()) {
    int classes = 0;
    std::string error;
    if (!ground::read_truth_steps(stream + "/truth/steps.csv", samples, classes, &error)) {
      std::fprintf(stderr, "slip-curves: %s\n", error.c_str());
      return 1;
    }
    source = stream + "/truth/steps.csv";
  } else {
    samples = ground::synthetic_traverse(truth, noise, static_cast<int>(steps), static_cast<std::uint64_t>(seed));
    source = "synthetic traverse over the " + scenario + " truth curves";
  }
  opt.png_dir = out;
  const std::vector<ground::SlipCurveResult> res = ground::evaluate_slip_curves(samples, names, truth, opt);
  std::string arr = "[";
  for (std::size_t i = 0; i < res.size(); ++i) {
    const ground::SlipCurveResult& r = res[i];
    ground::JsonObject o;
    o.add("class", r.name).add("class_id", r.cls).add("n_train", static_cast<std::uint64_t>(r.n_train))
        .add("n_test", static_cast<std::uint64_t>(r.n_test)).add("train_pitch_min_deg", r.train_pitch_min)
        .add("train_pitch_max_deg", r.train_pitch_max).add("rms_slip_x_lwpr_pct", r.rms_lwpr)
        .add("lwpr_unanswered_test_steps", static_cast<std::uint64_t>(r.lwpr_unanswered))
        .add("rms_slip_x_mlp_pct", r.rms_mlp).add("rms_lwpr_vs_truth_pct", r.rms_lwpr_vs_truth)
        .add("rms_mlp_vs_truth_pct", r.rms_mlp_vs_truth).add("lwpr_fields", static_cast<std::uint64_t>(r.lwpr_fields))
        .add("probe_pitch_deg", opt.probe_pitch_deg).add("probe_lwpr_valid", r.probe_lwpr_valid)
        .add("probe_lwpr_pct", r.probe_lwpr).add("probe_mlp_pct", r.probe_mlp).add("probe_truth_pct", r.probe_truth)
        .add("png", r.png);
    arr += (i ? ",\n" : "\n") + o.str(4);
    std::printf("%-10s train %4zu test %4zu  RMS slip X: LWPR %5.2f %% (%zu unanswered), MLP %5.2f %%;  at %g deg: LWPR %s, MLP %.1f %%, truth %.1f %%\n",
                r.name.c_str(), r.n_train, r.n_test, r.rms_lwpr, r.lwpr_unanswered, r.rms_mlp, opt.probe_pitch_deg,
                r.probe_lwpr_valid ? "answers" : "no answer", r.probe_mlp, r.probe_truth);
  }
  arr += "\n]";
  ground::JsonObject m;
  m.add("source", source).add("scenario", scenario).add("train_fraction", opt.train_fraction).add("epochs", opt.epochs)
      .add_raw("classes", arr);
  if (!m.write(out + "/metrics.json")) {
    std::fprintf(stderr, "slip-curves: cannot write %s/metrics.json\n", out.c_str());
    return 1;
  }
  return res.empty() ? 1 : 0;
}

}  // namespace

Job declare_slip_curves(CLI::App& cmd) {
  auto o = std::make_shared<SlipCurvesOptions>();
  cmd.add_option("--out", o->out, "output directory: metrics.json, one PNG per class")->required();
  cmd.add_option("--scenario", o->scenario, "simulated terrain whose slip curves are learned")
      ->check(one_of(sim::scenario_list()));
  cmd.add_option("--seed", o->seed, "scenario and sampling seed")->check(CLI::NonNegativeNumber);
  cmd.add_option("--steps", o->steps, "simulated slip steps")->check(CLI::Range(40, 1000000));
  cmd.add_option("--stream", o->stream, "learn from this recorded stream's measured steps instead");
  cmd.add_option("--train-fraction", o->curves.train_fraction, "share of the steps learned from")
      ->check(open_interval(0.0, 1.0));
  cmd.add_option("--epochs", o->curves.epochs, "LWPR passes over the training part (1 = online, as on the rover)")
      ->check(CLI::Range(1, 100000));
  return [o] { return slip_curves(*o); };
}

}  // namespace slipnav::app
