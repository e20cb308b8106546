// slipnav train-terrain / eval-terrain: the ground tools of the terrain classifier.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim_io/app/Commands.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/ground/GroundWriters.hpp"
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

std::string metrics_json(const EvalResult& r, const std::string& extra_key, const std::string& extra_json) {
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
  std::string rows = "[";
  for (std::size_t t = 0; t < r.confusion.size(); ++t) {
    rows += t ? ", [" : "[";
    for (std::size_t p = 0; p < r.confusion[t].size(); ++p) {
      rows += (p ? ", " : "") + std::to_string(r.confusion[t][p]);
    }
    rows += "]";
  }
  rows += "]";
  o.add_raw("confusion", rows);
  if (!extra_key.empty()) o.add_raw(extra_key, extra_json);
  return o.str();
}

// train-terrain's options. The feature options start from --preset; one given on the command
// line overrides it (`given` says which were).
struct TrainTerrainOptions {
  PatchOptions data;
  std::string out, preset = "best", normalise = "patch", bands = "all";
  terrain::FeatureConfig features;
  terrain_tools::TrainConfig cfg;
  std::vector<CLI::Option*> given;  // --channels, --normalise, --lbp, --grad, --colour, --w-*
};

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

int eval_terrain(const CLI::App& cmd, const EvalTerrainOptions& o) {
  const std::string& model_path = o.model;
  const std::string& layout = o.data.layout;
  const std::string& out = o.out;
  std::vector<std::uint8_t> bytes;
  if (!terrain_tools::read_file(model_path, bytes)) {
    std::fprintf(stderr, "slipnav: cannot read %s\n", model_path.c_str());
    return 1;
  }
  terrain_tools::GroundClassifier gc;
  std::string err;
  if (!gc.load(bytes, &err)) {
    std::fprintf(stderr, "slipnav: %s refused: %s\n", model_path.c_str(), err.c_str());
    return 1;
  }
  std::vector<std::string> vocabulary;
  for (std::int32_t c = 0; c < gc.classifier.class_count(); ++c) vocabulary.push_back(gc.classifier.class_name(c));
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
  const auto t0 = std::chrono::steady_clock::now();
  EvalResult r;
  if (!terrain_tools::evaluate(gc.classifier, patches, -1, r, &err)) {
    std::fprintf(stderr, "slipnav: %s\n", err.c_str());
    return 1;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string band_json;
  if (o.bands == "all") {
    const terrain::ModelMeta& meta = gc.classifier.meta();
    const terrain_tools::TrainConfig defaults;
    ground::JsonObject bands;
    for (int b = 0; b < kRangeBands; ++b) {
      std::vector<TrainPatch> far = patches;
      for (TrainPatch& p : far) {
        p.image = terrain_tools::emulate_range(p.image, defaults.band_centre_m[b], meta.focal_px, meta.cell_m);
        p.range_m = defaults.band_centre_m[b];
      }
      EvalResult rb;
      if (!terrain_tools::evaluate(gc.classifier, far, -1, rb, &err)) return 1;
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
  const std::string json = metrics_json(r, band_json.empty() ? "" : "per_band", band_json);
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
  std::fprintf(stderr, "terrain: %lld patches: accuracy %.2f%% balanced %.2f%% (%.2f ms/patch)\n",
               static_cast<long long>(r.patches), 100.0 * r.accuracy, 100.0 * r.balanced_accuracy,
               r.patches > 0 ? 1000.0 * secs / static_cast<double>(r.patches) : 0.0);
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
  return [o, &cmd] { return train_terrain(cmd, *o); };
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
