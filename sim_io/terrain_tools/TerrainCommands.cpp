// slipnav train-terrain / eval-terrain: the ground tools of the terrain classifier.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim_io/app/Commands.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/terrain_tools/TerrainCascadeTraining.hpp"
#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace slipnav::app {
namespace {

using terrain_tools::EvalResult;
using terrain_tools::MaskClass;
using terrain_tools::SplitConfig;
using terrain_tools::TrainPatch;

constexpr const char* kDefaultClasses = "0:soil,1:bedrock,2:sand,3:big_rock";

// The data options train-terrain and eval-terrain share.
struct PatchOptions {
  std::string data, layout, classes = kDefaultClasses, split = "all";
  int patch = 32, stride = 0, max_images = 0, max_side = 32;
  double test_fraction = 0.2;
  std::uint64_t split_seed = 0;
};

void declare_patch_options(CLI::App& cmd, PatchOptions& o) {
  cmd.add_option("--data", o.data, "data set directory")->required();
  cmd.add_option("--layout", o.layout, "folders: one folder per class; masks: images with label masks")
      ->required()
      ->check(one_of({"folders", "masks"}));
  cmd.add_option("--classes", o.classes, "masks: label value to class name, VALUE:NAME,...");
  cmd.add_option("--patch", o.patch, "masks: patch side, px")->check(CLI::Range(8, 512));
  cmd.add_option("--stride", o.stride, "masks: patch stride, px (0: the patch side)")->check(CLI::Range(0, 512));
  cmd.add_option("--max-images", o.max_images, "masks: at most this many images (0: all)")->check(CLI::NonNegativeNumber);
  cmd.add_option("--max-side", o.max_side, "folders: patches resized to at most this side, px")->check(CLI::Range(8, 512));
  cmd.add_option("--split", o.split, "which part of the deterministic train/test split")
      ->check(one_of({"all", "train", "test"}));
  cmd.add_option("--test-fraction", o.test_fraction, "share of sites/files in the test part")->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--split-seed", o.split_seed, "seed of the split");
}

// Loads patches of either layout. For masks, `names` receives the class names of the map; for
// folders, `names` is the vocabulary (empty: learnt from the folders). Returns an exit status.
int load_patches(const CLI::App& cmd, const PatchOptions& o, std::vector<std::string>& names,
                 std::vector<MaskClass>& map, std::vector<TrainPatch>& patches) {
  SplitConfig split;
  split.split = o.split == "train"  ? terrain_tools::Split::Train
                : o.split == "test" ? terrain_tools::Split::Test
                                    : terrain_tools::Split::All;
  split.test_fraction = o.test_fraction;
  split.seed = o.split_seed;
  std::string err;
  terrain_tools::LoadStats stats;
  if (o.layout == "masks") {
    if (!terrain_tools::parse_class_map(o.classes, map, &err)) return refuse_usage(cmd, "--classes: " + err);
    const int stride = o.stride > 0 ? o.stride : o.patch;
    if (!terrain_tools::load_mask_patches(o.data, map, o.patch, stride, split, o.max_images, patches, &stats, &err)) {
      std::fprintf(stderr, "slipnav: %s\n", err.c_str());
      return kExitFailed;
    }
  } else if (!terrain_tools::load_folder_patches(o.data, names, o.max_side, split, patches, &stats, &err)) {
    std::fprintf(stderr, "slipnav: %s\n", err.c_str());
    return kExitFailed;
  }
  std::fprintf(stderr, "terrain: %zu patches from %d images (%d %s) in %s\n", patches.size(), stats.images,
               stats.groups, o.layout == "masks" ? "sites" : "files", o.data.c_str());
  return kExitOk;
}

bool parse_bands(const std::string& text, bool enabled[kRangeBands]) {
  if (text == "all") {
    for (int b = 0; b < kRangeBands; ++b) enabled[b] = true;
    return true;
  }
  for (int b = 0; b < kRangeBands; ++b) enabled[b] = false;
  bool any = false;
  for (char c : text) {
    if (c == ',') continue;
    if (c < '0' || c >= '0' + kRangeBands) return false;
    enabled[c - '0'] = true;
    any = true;
  }
  return any;
}

std::string json_array_strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + ground::json_string(v[i]);
  return s + "]";
}

bool write_confusion_png(const EvalResult& r, const std::string& path) {
  const int n = static_cast<int>(r.classes.size());
  const int cell = 90;
  const int left = 150;
  const int top = 120;
  cv::Mat img(top + n * cell + 30, std::max(left + n * cell + 20, 560), CV_8UC3, cv::Scalar(255, 255, 255));
  char buf[96];
  std::snprintf(buf, sizeof buf, "accuracy %.1f%%  balanced %.1f%%  (%lld patches)", 100.0 * r.accuracy,
                100.0 * r.balanced_accuracy, static_cast<long long>(r.patches));
  cv::putText(img, buf, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "predicted", cv::Point(left, 50), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  cv::putText(img, "true", cv::Point(10, top - 8), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  for (int t = 0; t < n; ++t) {
    std::int64_t row = 0;
    for (int p = 0; p < n; ++p) row += r.confusion[t][p];
    cv::putText(img, r.classes[t].substr(0, 14), cv::Point(10, top + t * cell + cell / 2 + 5), cv::FONT_HERSHEY_SIMPLEX,
                0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, r.classes[t].substr(0, 10), cv::Point(left + t * cell + 4, top - 30), cv::FONT_HERSHEY_SIMPLEX,
                0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (int p = 0; p < n; ++p) {
      const double frac = row > 0 ? static_cast<double>(r.confusion[t][p]) / row : 0.0;
      const int shade = 255 - static_cast<int>(200.0 * frac);
      const cv::Rect rc(left + p * cell, top + t * cell, cell - 2, cell - 2);
      cv::rectangle(img, rc, t == p ? cv::Scalar(shade, 255, shade) : cv::Scalar(shade, shade, 255), cv::FILLED);
      std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(r.confusion[t][p]));
      cv::putText(img, buf, cv::Point(rc.x + 8, rc.y + 35), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      std::snprintf(buf, sizeof buf, "%.1f%%", 100.0 * frac);
      cv::putText(img, buf, cv::Point(rc.x + 8, rc.y + 62), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    }
  }
  try {
    return cv::imwrite(path, img);
  } catch (const cv::Exception&) {
    return false;
  }
}

std::string confusion_json(const EvalResult& r) {
  std::string rows = "[";
  for (std::size_t t = 0; t < r.confusion.size(); ++t) {
    rows += t ? ", [" : "[";
    for (std::size_t p = 0; p < r.confusion[t].size(); ++p) rows += (p ? ", " : "") + std::to_string(r.confusion[t][p]);
    rows += "]";
  }
  return rows + "]";
}

// metrics.json: the metrics of r, then the raw JSON members of `extra` (key, value) in order.
std::string metrics_json(const EvalResult& r, const std::vector<std::pair<std::string, std::string>>& extra) {
  ground::JsonObject o;
  o.add("accuracy", r.accuracy);
  o.add("balanced_accuracy", r.balanced_accuracy);
  o.add("patches", static_cast<std::int64_t>(r.patches));
  o.add("rejected", static_cast<std::int64_t>(r.rejected));
  o.add_raw("classes", json_array_strings(r.classes));
  ground::JsonObject pc;
  for (std::size_t c = 0; c < r.classes.size(); ++c) {
    ground::JsonObject one;
    std::int64_t support = 0;
    for (std::int64_t v : r.confusion[c]) support += v;
    one.add("precision", r.precision[c]).add("recall", r.recall[c]).add("support", static_cast<std::int64_t>(support));
    pc.add_raw(r.classes[c], one.str(0));
  }
  o.add_raw("per_class", pc.str(0));
  o.add_raw("confusion", confusion_json(r));
  for (const auto& kv : extra) o.add_raw(kv.first, kv.second);
  return o.str();
}

// train-terrain's options. The feature options start from --preset; one given on the command
// line overrides it (`given` says which were).
struct TrainTerrainOptions {
  PatchOptions data;
  std::string out, preset = "best", normalise = "patch", bands = "all";
  terrain::FeatureConfig features;
  terrain_tools::TrainConfig cfg;
  bool cascade = false;
  double cost_limit_instructions = 0.0;
  terrain_tools::CascadeTrainConfig cascade_cfg;
  std::vector<CLI::Option*> given;  // --channels, --normalise, --lbp, --grad, --colour, --w-*
};

int train_terrain_cascade(const std::vector<TrainPatch>& patches, const terrain_tools::TrainConfig& cfg,
                          const TrainTerrainOptions& o, std::chrono::steady_clock::time_point t0) {
  terrain_tools::CascadeTrainConfig cc = o.cascade_cfg;
  cc.cost_limit_units = o.cost_limit_instructions / terrain::kInstructionsPerUnit;
  std::string err;
  terrain_tools::CascadeTrainReport rep;
  const std::vector<std::uint8_t> model = terrain_tools::train_cascade(patches, cfg, cc, &err, &rep);
  if (model.empty() || !terrain_tools::write_file(o.out, model)) {
    std::fprintf(stderr, "slipnav: %s\n", model.empty() ? err.c_str() : ("cannot write " + o.out).c_str());
    return kExitFailed;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "cascade: validation (%d patches), each stage alone:\n", rep.validation_patches);
  for (std::int32_t s = 0; s <= cc.stages; ++s) {
    std::fprintf(stderr, "  stage %d%s: accuracy %.2f%%, %.1f units/patch\n", s, s == cc.stages ? " (texton, full)" : "",
                 100.0 * rep.stage_accuracy[s], rep.stage_cost[s]);
  }
  std::fprintf(stderr, "cascade: thresholds");
  for (std::int32_t s = 0; s < cc.stages; ++s) std::fprintf(stderr, " %.3f", static_cast<double>(rep.thresholds[s]));
  std::fprintf(stderr, "; validation accuracy %.2f%% at %.1f units/patch (limit %.1f; full %.2f%% at %.1f); exits",
               100.0 * rep.cascade_accuracy, rep.cascade_cost, rep.cost_limit, 100.0 * rep.stage_accuracy[cc.stages],
               rep.stage_cost[cc.stages]);
  for (std::int32_t s = 0; s <= cc.stages; ++s) std::fprintf(stderr, " %.3f", rep.exit_fraction[s]);
  std::fprintf(stderr, "\ncascade: model %s: %zu bytes, %.1f s\n", o.out.c_str(), rep.model_bytes, secs);
  return kExitOk;
}

int train_terrain(const CLI::App& cmd, const TrainTerrainOptions& o) {
  terrain_tools::TrainConfig cfg = o.cfg;
  if (!parse_bands(o.bands, cfg.band_enabled)) {
    return refuse_usage(cmd, "--bands expects all or a list of band indices 0..4");
  }
  std::vector<std::string> names;
  std::vector<MaskClass> map;
  std::vector<TrainPatch> patches;
  const auto t0 = std::chrono::steady_clock::now();
  const int loaded = load_patches(cmd, o.data, names, map, patches);
  if (loaded != kExitOk) return loaded;
  if (o.data.layout == "masks") {
    for (const MaskClass& m : map) cfg.class_names.push_back(m.name);
  } else {
    cfg.class_names = names;
  }
  const bool colour_data = !patches.empty() && patches.front().image.channels() == 3;
  terrain::FeatureConfig& f = cfg.features;
  if (!terrain_tools::preset_features(o.preset, colour_data, f)) return refuse_usage(cmd, "unknown --preset");
  const auto given = [&](const char* name) {
    for (const CLI::Option* opt : o.given) {
      if (opt->get_name() == name && opt->count() > 0) return true;
    }
    return false;
  };
  if (given("--channels")) f.channels = o.features.channels;
  if (given("--normalise")) f.normalise = o.normalise == "none" ? terrain::Normalise::None : terrain::Normalise::PatchMeanStd;
  if (given("--lbp")) f.lbp = o.features.lbp;
  if (given("--grad")) f.grad = o.features.grad;
  if (given("--colour")) f.colour = o.features.colour;
  if (given("--w-texton")) f.w_texton = o.features.w_texton;
  if (given("--w-lbp")) f.w_lbp = o.features.w_lbp;
  if (given("--w-grad")) f.w_grad = o.features.w_grad;
  if (given("--w-colour")) f.w_colour = o.features.w_colour;
  if (o.cascade) return train_terrain_cascade(patches, cfg, o, t0);
  const std::string& out = o.out;
  std::string err;
  terrain_tools::TrainReport report;
  const std::vector<std::uint8_t> model = terrain_tools::train_from_patches(patches, cfg, &err, &report);
  if (model.empty()) {
    std::fprintf(stderr, "slipnav: %s\n", err.c_str());
    return 1;
  }
  if (!terrain_tools::write_file(out, model)) {
    std::fprintf(stderr, "slipnav: cannot write %s\n", out.c_str());
    return 1;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "terrain: model %s: %d textons, %zu bytes, histograms per band %d %d %d %d %d, %.1f s\n",
               out.c_str(), report.textons, report.model_bytes, report.band_histograms[0], report.band_histograms[1],
               report.band_histograms[2], report.band_histograms[3], report.band_histograms[4], secs);
  return 0;
}

struct EvalTerrainOptions {
  PatchOptions data;
  std::string model, out, bands = "native";
};

double thread_cpu_s() {
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0.0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// One classifier's run over the patches: metrics, CPU time and charged units per patch.
struct TimedEval {
  EvalResult r;
  double time_us_per_patch = 0.0;
  double units_per_patch = 0.0;
  std::vector<std::int64_t> exits;  // cascade: patches leaving at each stage
};

// classify(patch, band, out, units) for every patch (band 0 when the patch has no range).
template <typename Classify>
void run_timed(const std::vector<TrainPatch>& patches, const std::vector<std::string>& classes, std::int32_t band_of_nan,
               const terrain::TerrainClassifier& bands, Classify classify, TimedEval& t) {
  const std::size_t n = classes.size();
  t.r.classes = classes;
  t.r.confusion.assign(n, std::vector<std::int64_t>(n, 0));
  double units = 0.0;
  const double t0 = thread_cpu_s();
  for (const TrainPatch& p : patches) {
    const std::int32_t b = std::isfinite(p.range_m) ? bands.band_of(p.range_m) : band_of_nan;
    ClassDistribution d;
    std::uint32_t u = 0;
    if (classify(terrain_tools::mat_view(p.image), b, d, u) != Status::Ok || !d.valid()) {
      ++t.r.rejected;
      continue;
    }
    units += u;
    ++t.r.confusion[static_cast<std::size_t>(p.class_id)][static_cast<std::size_t>(d.best)];
  }
  const double secs = thread_cpu_s() - t0;
  terrain_tools::finish_metrics(t.r);
  const double np = patches.empty() ? 1.0 : static_cast<double>(patches.size());
  t.time_us_per_patch = 1e6 * secs / np;
  t.units_per_patch = units / np;
}

std::string cost_fields(const TimedEval& t, ground::JsonObject& o) {
  o.add("time_us_per_patch", t.time_us_per_patch).add("cost_units_per_patch", t.units_per_patch);
  return o.str(0);
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The cascade beside its own texton stage (the full classifier) and each cheap stage alone, in one run.
std::string cascade_json(terrain::CascadeClassifier& c, const std::vector<TrainPatch>& patches,
                         const std::vector<std::string>& classes, const TimedEval& full, TimedEval& cascade) {
  const std::int32_t cheap = c.meta().stage_count;
  ground::JsonObject stages_json;
  std::string stages = "[";
  for (std::int32_t s = 0; s < cheap; ++s) {
    TimedEval one;
    run_timed(patches, classes, 0, c.final_stage(), [&](const ConstImageU8& im, std::int32_t b, ClassDistribution& d,
                                                        std::uint32_t& u) {
      const Status st = c.classify_band(im, b, d, s);
      u = c.last_cost_units();
      return st;
    }, one);
    ground::JsonObject o;
    o.add("stage", s).add("accuracy", one.r.accuracy).add("balanced_accuracy", one.r.balanced_accuracy)
        .add("threshold", static_cast<double>(c.meta().stages[s].threshold));
    stages += (s ? ", " : "") + cost_fields(one, o);
    std::fprintf(stderr, "terrain: cheap stage %d alone: accuracy %.2f%% balanced %.2f%%, %.1f us/patch, %.1f units\n", s,
                 100.0 * one.r.accuracy, 100.0 * one.r.balanced_accuracy, one.time_us_per_patch, one.units_per_patch);
  }
  stages += "]";
  std::vector<std::uint64_t> before(static_cast<std::size_t>(cheap + 1));
  for (std::int32_t s = 0; s <= cheap; ++s) before[static_cast<std::size_t>(s)] = c.exits(s);
  run_timed(patches, classes, 0, c.final_stage(), [&](const ConstImageU8& im, std::int32_t b, ClassDistribution& d,
                                                      std::uint32_t& u) {
    const Status st = c.classify_band(im, b, d);
    u = c.last_cost_units();
    return st;
  }, cascade);
  std::string exits = "[";
  const double np = patches.empty() ? 1.0 : static_cast<double>(patches.size());
  for (std::int32_t s = 0; s <= cheap; ++s) {
    const double f = static_cast<double>(c.exits(s) - before[static_cast<std::size_t>(s)]) / np;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.6f", s ? ", " : "", f);
    exits += buf;
  }
  exits += "]";
  ground::JsonObject fj;
  fj.add("accuracy", full.r.accuracy).add("balanced_accuracy", full.r.balanced_accuracy);
  fj.add_raw("confusion", confusion_json(full.r));
  ground::JsonObject extra;
  extra.add_raw("stage_exit_fraction", exits);
  extra.add_raw("stages", stages);
  extra.add_raw("full", cost_fields(full, fj));
  extra.add("accuracy_minus_full_pp", 100.0 * (cascade.r.accuracy - full.r.accuracy));
  extra.add("time_ratio_to_full", full.time_us_per_patch > 0 ? cascade.time_us_per_patch / full.time_us_per_patch : 0.0);
  extra.add("units_ratio_to_full", full.units_per_patch > 0 ? cascade.units_per_patch / full.units_per_patch : 0.0);
  std::fprintf(stderr, "terrain: full (texton stage) accuracy %.2f%% balanced %.2f%%, %.1f us/patch, %.1f units\n",
               100.0 * full.r.accuracy, 100.0 * full.r.balanced_accuracy, full.time_us_per_patch, full.units_per_patch);
  std::fprintf(stderr, "terrain: cascade accuracy %.2f%% balanced %.2f%%, %.1f us/patch (%.3fx full), %.1f units (%.3fx); exits %s\n",
               100.0 * cascade.r.accuracy, 100.0 * cascade.r.balanced_accuracy, cascade.time_us_per_patch,
               full.time_us_per_patch > 0 ? cascade.time_us_per_patch / full.time_us_per_patch : 0.0,
               cascade.units_per_patch, full.units_per_patch > 0 ? cascade.units_per_patch / full.units_per_patch : 0.0,
               exits.c_str());
  return extra.str(0);
}

int eval_terrain(const CLI::App& cmd, const EvalTerrainOptions& o) {
  const std::string& model_path = o.model;
  const std::string& layout = o.data.layout;
  const std::string& out = o.out;
  std::vector<std::uint8_t> bytes;
  if (!terrain_tools::read_file(model_path, bytes)) {
    std::fprintf(stderr, "slipnav: cannot read %s\n", model_path.c_str());
    return 1;
  }
  const bool is_cascade = terrain::is_cascade_image(bytes.data(), bytes.size());
  terrain_tools::GroundClassifier gc;
  terrain_tools::GroundCascade gk;
  std::string err;
  if (!(is_cascade ? gk.load(bytes, &err) : gc.load(bytes, &err))) {
    std::fprintf(stderr, "slipnav: %s refused: %s\n", model_path.c_str(), err.c_str());
    return 1;
  }
  terrain::TerrainClassifier& full = is_cascade ? gk.classifier.final_stage() : gc.classifier;
  std::vector<std::string> vocabulary;
  for (std::int32_t c = 0; c < full.class_count(); ++c) vocabulary.push_back(full.class_name(c));
  std::vector<std::string> names = vocabulary;
  std::vector<MaskClass> map;
  std::vector<TrainPatch> patches;
  const int loaded = load_patches(cmd, o.data, names, map, patches);
  if (loaded != kExitOk) return loaded;
  if (layout == "masks") {  // map names of the mask classes onto the model's classes
    std::vector<TrainPatch> kept;
    for (TrainPatch& p : patches) {
      const std::string& nm = map[static_cast<std::size_t>(p.class_id)].name;
      std::int32_t id = -1;
      for (std::size_t c = 0; c < vocabulary.size(); ++c) {
        if (vocabulary[c] == nm) id = static_cast<std::int32_t>(c);
      }
      if (id < 0) continue;  // a mask class the model does not know: not scored
      p.class_id = id;
      kept.push_back(std::move(p));
    }
    patches.swap(kept);
  }
  // The full (texton) classifier, charged as the index charges it: pixels + its k-NN.
  TimedEval tf;
  run_timed(patches, vocabulary, 0, full, [&](const ConstImageU8& im, std::int32_t b, ClassDistribution& d,
                                              std::uint32_t& u) {
    u = static_cast<std::uint32_t>(im.width * im.height) + 300u;
    return full.classify_band(im, b, d);
  }, tf);
  TimedEval tc;
  const std::string cascade_extra = is_cascade ? cascade_json(gk.classifier, patches, vocabulary, tf, tc) : "";
  const TimedEval& top = is_cascade ? tc : tf;
  const EvalResult& r = top.r;
  std::string band_json;
  if (o.bands == "all") {
    const terrain::ModelMeta& meta = full.meta();
    const terrain_tools::TrainConfig defaults;
    ground::JsonObject bands;
    for (int b = 0; b < kRangeBands; ++b) {
      std::vector<TrainPatch> far = patches;
      for (TrainPatch& p : far) {
        p.image = terrain_tools::emulate_range(p.image, defaults.band_centre_m[b], meta.focal_px, meta.cell_m);
        p.range_m = defaults.band_centre_m[b];
      }
      TimedEval tb;
      run_timed(far, vocabulary, 0, full, [&](const ConstImageU8& im, std::int32_t band, ClassDistribution& d,
                                              std::uint32_t& u) {
        u = 0;
        return is_cascade ? gk.classifier.classify_band(im, band, d) : full.classify_band(im, band, d);
      }, tb);
      const EvalResult& rb = tb.r;
      ground::JsonObject one;
      one.add("range_m", static_cast<double>(defaults.band_centre_m[b]))
          .add("accuracy", rb.accuracy)
          .add("balanced_accuracy", rb.balanced_accuracy);
      bands.add_raw(std::to_string(b), one.str(0));
      std::fprintf(stderr, "terrain: band %d (%.1f m): accuracy %.2f%% balanced %.2f%%\n", b,
                   static_cast<double>(defaults.band_centre_m[b]), 100.0 * rb.accuracy, 100.0 * rb.balanced_accuracy);
    }
    band_json = bands.str(0);
  }
  if (!make_dirs(out)) {
    std::fprintf(stderr, "slipnav: cannot create %s\n", out.c_str());
    return 1;
  }
  // time_us_per_patch: thread CPU time over the patches; cost_units_per_patch: what the map-cell
  // index is charged (the cascade's stage costs; pixels + 300 for a plain texton model). Instruction
  // counts come from callgrind over this command (docs/terrain.md "Cascade").
  std::vector<std::pair<std::string, std::string>> extra = {
      {"model", ground::json_string(is_cascade ? "cascade" : "texton")},
      {"time_us_per_patch", num(top.time_us_per_patch)},
      {"cost_units_per_patch", num(top.units_per_patch)}};
  if (!band_json.empty()) extra.emplace_back("per_band", band_json);
  if (is_cascade) extra.emplace_back("cascade", cascade_extra);
  const std::string json = metrics_json(r, extra);
  std::FILE* f = std::fopen((out + "/metrics.json").c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "slipnav: cannot write %s/metrics.json\n", out.c_str());
    return 1;
  }
  std::fputs(json.c_str(), f);
  std::fputs("\n", f);
  std::fclose(f);
  if (!write_confusion_png(r, out + "/confusion.png")) {
    std::fprintf(stderr, "slipnav: cannot write %s/confusion.png\n", out.c_str());
    return 1;
  }
  std::fprintf(stderr, "terrain: %lld patches: accuracy %.2f%% balanced %.2f%% (%.1f us/patch CPU)\n",
               static_cast<long long>(r.patches), 100.0 * r.accuracy, 100.0 * r.balanced_accuracy, top.time_us_per_patch);
  for (std::size_t c = 0; c < r.classes.size(); ++c) {
    std::fprintf(stderr, "  %-16s precision %.3f recall %.3f\n", r.classes[c].c_str(), r.precision[c], r.recall[c]);
  }
  return 0;
}

}  // namespace

Job declare_train_terrain(CLI::App& cmd) {
  auto o = std::make_shared<TrainTerrainOptions>();
  terrain::FeatureConfig& f = o->features;
  terrain_tools::TrainConfig& c = o->cfg;
  declare_patch_options(cmd, o->data);
  cmd.add_option("--out", o->out, "model file to write")->required();
  cmd.add_option("--preset", o->preset, "feature preset (docs/terrain.md); the options below override it")
      ->check(one_of({"best", "textbook", "thesis"}));
  const auto preset = [&](CLI::Option* opt) { o->given.push_back(opt->default_str("from --preset")); };
  preset(cmd.add_option("--channels", f.channels, "texton channels: 1 grey, 3 BGR")->check(CLI::IsMember({1, 3})));
  preset(cmd.add_option("--normalise", o->normalise, "patch normalisation")->check(one_of({"none", "patch"})));
  preset(cmd.add_option("--lbp", f.lbp, "LBP block (0 off)")->check(CLI::Range(0, 2)));
  preset(cmd.add_option("--grad", f.grad, "gradient-magnitude block (0 off)")->check(CLI::Range(0, 2)));
  preset(cmd.add_option("--colour", f.colour, "colour block (needs 3-channel data)")->check(CLI::Range(0, 1)));
  preset(cmd.add_option("--w-texton", f.w_texton, "weight of the texton block")->check(CLI::NonNegativeNumber));
  preset(cmd.add_option("--w-lbp", f.w_lbp, "weight of the LBP block")->check(CLI::NonNegativeNumber));
  preset(cmd.add_option("--w-grad", f.w_grad, "weight of the gradient block")->check(CLI::NonNegativeNumber));
  preset(cmd.add_option("--w-colour", f.w_colour, "weight of the colour block")->check(CLI::NonNegativeNumber));
  cmd.add_option("--textons-per-class", c.textons_per_class, "k-means textons per class")->check(CLI::Range(1, 1000));
  cmd.add_option("--k", c.knn_k, "k of the k-NN vote")->check(CLI::Range(1, 100));
  cmd.add_option("--alpha", c.vote_alpha, "vote weighting exponent")->check(CLI::Range(0.0, 10.0));
  cmd.add_option("--kmeans-samples", c.kmeans_samples_per_class, "k-means samples per class")
      ->check(CLI::Range(1, 10000000));
  cmd.add_option("--kmeans-iters", c.kmeans_iterations, "k-means iterations")->check(CLI::Range(1, 10000));
  cmd.add_option("--max-per-class", c.max_histograms_per_class_per_band, "training histograms per class and band")
      ->check(CLI::Range(1, 10000000));
  cmd.add_option("--seed", c.seed, "k-means and subsampling seed");
  cmd.add_option("--focal-px", c.focal_px, "camera focal length for far-band emulation")->check(CLI::PositiveNumber);
  cmd.add_option("--cell-m", c.cell_m, "map cell size for far-band emulation")->check(CLI::PositiveNumber);
  cmd.add_option("--bands", o->bands, "range bands to train: all, or indices 0..4 (e.g. 0,1,2)");
  cmd.add_flag("--cascade", o->cascade,
               "write a cascade (thesis ch. 5): cheap stages before the texton model, thresholds learnt on a "
               "validation part of the training groups");
  cmd.add_option("--cost-limit-instructions", o->cost_limit_instructions,
                 "cascade: mean instructions per patch allowed (0: 0.2 x the texton model's)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--cascade-stages", o->cascade_cfg.stages, "cascade: cheap stages (1 mean, 2 + histogram, 3 + texture)")
      ->check(CLI::Range(1, 3));
  cmd.add_option("--validation-fraction", o->cascade_cfg.validation_fraction,
                 "cascade: share of the training groups that learn the thresholds")
      ->check(CLI::Range(0.05, 0.95));
  return [o, &cmd] {
    if (!o->cascade && (o->cost_limit_instructions > 0.0)) return refuse_usage(cmd, "--cost-limit-instructions needs --cascade");
    return train_terrain(cmd, *o);
  };
}

Job declare_eval_terrain(CLI::App& cmd) {
  auto o = std::make_shared<EvalTerrainOptions>();
  cmd.add_option("--model", o->model, "terrain model file")->required();
  declare_patch_options(cmd, o->data);
  cmd.add_option("--out", o->out, "output directory: metrics.json, confusion.png")->required();
  cmd.add_option("--bands", o->bands, "native: patches as they are; all: also emulated at each band's range")
      ->check(one_of({"native", "all"}));
  return [o, &cmd] { return eval_terrain(cmd, *o); };
}

}  // namespace slipnav::app
