// slipnav train-terrain / eval-terrain: the ground tools of the terrain classifier.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim_io/app/CliArgs.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace slipnav::app {
namespace {

using terrain_tools::EvalResult;
using terrain_tools::MaskClass;
using terrain_tools::SplitConfig;
using terrain_tools::TrainPatch;

constexpr const char* kDefaultClasses = "0:soil,1:bedrock,2:sand,3:big_rock";

bool parse_split(CliArgs& a, SplitConfig& s) {
  const std::string v = a.get("--split", "all");
  if (v == "all") {
    s.split = terrain_tools::Split::All;
  } else if (v == "train") {
    s.split = terrain_tools::Split::Train;
  } else if (v == "test") {
    s.split = terrain_tools::Split::Test;
  } else {
    std::fprintf(stderr, "slipnav: --split expects all|train|test\n");
    return false;
  }
  s.test_fraction = a.get_double("--test-fraction", 0.2);
  s.seed = static_cast<std::uint64_t>(a.get_int("--split-seed", 0));
  return a.ok() && s.test_fraction >= 0.0 && s.test_fraction <= 1.0;
}

// Loads patches of either layout. For masks, `names` receives the class names of the map; for
// folders, `names` is the vocabulary (empty: learnt from the folders).
bool load_patches(CliArgs& a, const std::string& layout, std::vector<std::string>& names,
                  std::vector<MaskClass>& map, std::vector<TrainPatch>& patches) {
  const std::string data = a.require("--data");
  SplitConfig split;
  if (!a.ok() || !parse_split(a, split)) return false;
  std::string err;
  terrain_tools::LoadStats stats;
  if (layout == "masks") {
    if (!terrain_tools::parse_class_map(a.get("--classes", kDefaultClasses), map, &err)) {
      std::fprintf(stderr, "slipnav: %s\n", err.c_str());
      return false;
    }
    const int patch = static_cast<int>(a.get_int("--patch", 32));
    const int stride = static_cast<int>(a.get_int("--stride", patch));
    const int max_images = static_cast<int>(a.get_int("--max-images", 0));
    if (!a.ok() ||
        !terrain_tools::load_mask_patches(data, map, patch, stride, split, max_images, patches, &stats, &err)) {
      std::fprintf(stderr, "slipnav: %s\n", err.c_str());
      return false;
    }
  } else if (layout == "folders") {
    const int max_side = static_cast<int>(a.get_int("--max-side", 32));
    if (!a.ok() || !terrain_tools::load_folder_patches(data, names, max_side, split, patches, &stats, &err)) {
      std::fprintf(stderr, "slipnav: %s\n", err.c_str());
      return false;
    }
  } else {
    std::fprintf(stderr, "slipnav: --layout expects folders|masks\n");
    return false;
  }
  std::fprintf(stderr, "terrain: %zu patches from %d images (%d %s) in %s\n", patches.size(), stats.images,
               stats.groups, layout == "masks" ? "sites" : "files", data.c_str());
  return true;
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

}  // namespace

int run_train_terrain(int argc, char** argv) {
  CliArgs a(argc, argv);
  if (a.has("--help")) {
    std::fprintf(stderr,
                 "usage: slipnav train-terrain --data DIR --layout folders|masks --out MODEL\n"
                 "  [--classes 0:soil,1:bedrock,2:sand,3:big_rock] [--bands all|0,1,..] [--preset best|textbook|thesis]\n"
                 "  [--split all|train|test --test-fraction F --split-seed S] [--patch 32 --stride 32 --max-images N]\n"
                 "  [--max-side 32] [--channels 1|3 --normalise none|patch --lbp 0|1 --grad 0|1 --colour 0|1]\n"
                 "  [--w-texton W --w-lbp W --w-grad W --w-colour W] [--textons-per-class 30 --k 7 --alpha 0.5]\n"
                 "  [--kmeans-samples N --kmeans-iters N --max-per-class N --seed S --focal-px F --cell-m M]\n");
    return 0;
  }
  const std::string layout = a.require("--layout");
  const std::string out = a.require("--out");
  if (!a.ok()) return 2;
  std::vector<std::string> names;
  std::vector<MaskClass> map;
  std::vector<TrainPatch> patches;
  const auto t0 = std::chrono::steady_clock::now();
  if (!load_patches(a, layout, names, map, patches)) return a.ok() ? 1 : 2;
  terrain_tools::TrainConfig cfg;
  if (layout == "masks") {
    for (const MaskClass& m : map) cfg.class_names.push_back(m.name);
  } else {
    cfg.class_names = names;
  }
  const bool colour_data = !patches.empty() && patches.front().image.channels() == 3;
  const std::string preset = a.get("--preset", "best");
  terrain::FeatureConfig& f = cfg.features;
  if (!terrain_tools::preset_features(preset, colour_data, f)) {
    std::fprintf(stderr, "slipnav: --preset expects best|textbook|thesis\n");
    return 2;
  }
  f.channels = static_cast<std::uint32_t>(a.get_int("--channels", f.channels));
  const std::string norm = a.get("--normalise", f.normalise == terrain::Normalise::None ? "none" : "patch");
  if (norm != "none" && norm != "patch") {
    std::fprintf(stderr, "slipnav: --normalise expects none|patch\n");
    return 2;
  }
  f.normalise = norm == "none" ? terrain::Normalise::None : terrain::Normalise::PatchMeanStd;
  f.lbp = static_cast<std::uint32_t>(a.get_int("--lbp", f.lbp));
  f.grad = static_cast<std::uint32_t>(a.get_int("--grad", f.grad));
  f.colour = static_cast<std::uint32_t>(a.get_int("--colour", f.colour));
  f.w_texton = static_cast<float>(a.get_double("--w-texton", f.w_texton));
  f.w_lbp = static_cast<float>(a.get_double("--w-lbp", f.w_lbp));
  f.w_grad = static_cast<float>(a.get_double("--w-grad", f.w_grad));
  f.w_colour = static_cast<float>(a.get_double("--w-colour", f.w_colour));
  cfg.textons_per_class = static_cast<std::int32_t>(a.get_int("--textons-per-class", cfg.textons_per_class));
  cfg.knn_k = static_cast<std::uint32_t>(a.get_int("--k", cfg.knn_k));
  cfg.vote_alpha = static_cast<float>(a.get_double("--alpha", cfg.vote_alpha));
  cfg.kmeans_samples_per_class = static_cast<std::int32_t>(a.get_int("--kmeans-samples", cfg.kmeans_samples_per_class));
  cfg.kmeans_iterations = static_cast<std::int32_t>(a.get_int("--kmeans-iters", cfg.kmeans_iterations));
  cfg.max_histograms_per_class_per_band =
      static_cast<std::int32_t>(a.get_int("--max-per-class", cfg.max_histograms_per_class_per_band));
  cfg.seed = static_cast<std::uint64_t>(a.get_int("--seed", 1));
  cfg.focal_px = static_cast<float>(a.get_double("--focal-px", cfg.focal_px));
  cfg.cell_m = static_cast<float>(a.get_double("--cell-m", cfg.cell_m));
  if (!parse_bands(a.get("--bands", "all"), cfg.band_enabled)) {
    std::fprintf(stderr, "slipnav: --bands expects all or a list of band indices 0..4\n");
    return 2;
  }
  if (!a.ok()) return 2;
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

int run_eval_terrain(int argc, char** argv) {
  CliArgs a(argc, argv);
  if (a.has("--help")) {
    std::fprintf(stderr,
                 "usage: slipnav eval-terrain --model MODEL --data DIR --layout folders|masks --out DIR2\n"
                 "  [--classes ...] [--split all|train|test ...] [--bands native|all] (see train-terrain)\n");
    return 0;
  }
  const std::string model_path = a.require("--model");
  const std::string layout = a.require("--layout");
  const std::string out = a.require("--out");
  if (!a.ok()) return 2;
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
  if (!load_patches(a, layout, names, map, patches)) return a.ok() ? 1 : 2;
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
  if (a.get("--bands", "native") == "all") {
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

}  // namespace slipnav::app
