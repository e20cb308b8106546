#include "sim_io/terrain_tools/TerrainTraining.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <limits>
#include <numeric>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "components/terrain/TerrainCascade.hpp"

namespace slipnav::terrain_tools {
namespace {

struct SplitMix {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  std::uint64_t below(std::uint64_t n) { return n == 0 ? 0 : next() % n; }
};

std::uint64_t fnv1a(const std::string& s, std::uint64_t seed) {
  std::uint64_t h = 1469598103934665603ull ^ seed;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  // Finalise (splitmix64 mixer): FNV's high bits are poorly mixed for short keys.
  h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
  h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
  return h ^ (h >> 31);
}

void set_err(std::string* err, const std::string& msg) {
  if (err != nullptr) *err = msg;
}

std::vector<std::string> list_dir(const std::string& dir, bool want_dirs) {
  std::vector<std::string> names;
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return names;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n == "." || n == "..") continue;
    const bool is_dir = e->d_type == DT_DIR;
    if (is_dir == want_dirs) names.push_back(n);
  }
  closedir(d);
  std::sort(names.begin(), names.end());
  return names;
}

bool has_ext(const std::string& n, const char* ext) {
  const std::size_t l = std::strlen(ext);
  if (n.size() < l) return false;
  std::string tail = n.substr(n.size() - l);
  std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return tail == ext;
}

terrain::TextonIndex make_index(const std::vector<std::int16_t>& textons, std::int32_t count, std::int32_t dim,
                                std::vector<double>& basis, std::vector<double>& proj) {
  basis.assign(terrain::index_basis_doubles(dim), 0.0);
  proj.assign(terrain::index_proj_doubles(count), 0.0);
  terrain::TextonIndex idx;
  terrain::build_texton_index(textons.data(), count, dim, basis.data(), proj.data(), idx);
  return idx;
}

ConstImageU8 view(const cv::Mat& m) { return mat_view(m); }

}  // namespace

ConstImageU8 mat_view(const cv::Mat& m) {
  return ConstImageU8(m.data, m.cols, m.rows, static_cast<std::int32_t>(m.step[0]), m.channels());
}

cv::Mat emulate_range(const cv::Mat& patch, float range_m, float focal_px, float cell_m) {
  if (!(range_m > 0.0f) || patch.empty()) return patch;
  const double footprint = static_cast<double>(focal_px) * cell_m / range_m;
  const int side = std::max(patch.cols, patch.rows);
  if (footprint >= side) return patch;
  const double scale = footprint / side;
  const int w = std::max(terrain::kMinPatchSide, static_cast<int>(std::lround(patch.cols * scale)));
  const int h = std::max(terrain::kMinPatchSide, static_cast<int>(std::lround(patch.rows * scale)));
  // Optical blur of the coarser sampling, then area down-sampling to the footprint.
  const double sigma = 0.5 * std::sqrt(std::max(0.0, 1.0 / (scale * scale) - 1.0));
  cv::Mat blurred;
  cv::GaussianBlur(patch, blurred, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  cv::Mat out;
  cv::resize(blurred, out, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  return out;
}

std::vector<float> kmeans(const std::vector<float>& points, std::int32_t dim, std::int32_t k, std::int32_t iterations,
                          std::uint64_t seed, double* inertia) {
  const std::size_t n = points.size() / static_cast<std::size_t>(dim);
  std::vector<float> centres(static_cast<std::size_t>(k) * dim, 0.0f);
  if (n == 0 || k <= 0) return centres;
  SplitMix rng{seed};
  auto dist2 = [&](const float* a, const float* b) {
    double d = 0.0;
    for (std::int32_t j = 0; j < dim; ++j) {
      const double e = static_cast<double>(a[j]) - b[j];
      d += e * e;
    }
    return d;
  };
  // k-means++ seeding.
  std::vector<double> dmin(n, std::numeric_limits<double>::max());
  std::size_t first = rng.below(n);
  std::copy_n(&points[first * dim], dim, &centres[0]);
  for (std::int32_t c = 1; c < k; ++c) {
    double total = 0.0;
    const float* prev = &centres[static_cast<std::size_t>(c - 1) * dim];
    for (std::size_t i = 0; i < n; ++i) {
      dmin[i] = std::min(dmin[i], dist2(&points[i * dim], prev));
      total += dmin[i];
    }
    std::size_t pick = n - 1;
    if (total > 0.0) {
      double r = rng.uniform() * total;
      for (std::size_t i = 0; i < n; ++i) {
        r -= dmin[i];
        if (r <= 0.0) {
          pick = i;
          break;
        }
      }
    } else {
      pick = rng.below(n);
    }
    std::copy_n(&points[pick * dim], dim, &centres[static_cast<std::size_t>(c) * dim]);
  }
  std::vector<std::int32_t> assign(n, 0);
  std::vector<double> sums(static_cast<std::size_t>(k) * dim);
  std::vector<std::int64_t> counts(static_cast<std::size_t>(k));
  double sse = 0.0;
  for (std::int32_t it = 0; it <= iterations; ++it) {
    sse = 0.0;
    std::vector<double> best_d(n);
    for (std::size_t i = 0; i < n; ++i) {
      double bd = std::numeric_limits<double>::max();
      std::int32_t bc = 0;
      for (std::int32_t c = 0; c < k; ++c) {
        const double d = dist2(&points[i * dim], &centres[static_cast<std::size_t>(c) * dim]);
        if (d < bd) {
          bd = d;
          bc = c;
        }
      }
      assign[i] = bc;
      best_d[i] = bd;
      sse += bd;
    }
    if (it == iterations) break;
    std::fill(sums.begin(), sums.end(), 0.0);
    std::fill(counts.begin(), counts.end(), 0);
    for (std::size_t i = 0; i < n; ++i) {
      ++counts[assign[i]];
      for (std::int32_t j = 0; j < dim; ++j) sums[static_cast<std::size_t>(assign[i]) * dim + j] += points[i * dim + j];
    }
    for (std::int32_t c = 0; c < k; ++c) {
      if (counts[c] == 0) {  // empty cluster: move it to the worst-fitted point
        const std::size_t far = static_cast<std::size_t>(std::max_element(best_d.begin(), best_d.end()) - best_d.begin());
        std::copy_n(&points[far * dim], dim, &centres[static_cast<std::size_t>(c) * dim]);
        best_d[far] = 0.0;
        continue;
      }
      for (std::int32_t j = 0; j < dim; ++j) {
        centres[static_cast<std::size_t>(c) * dim + j] =
            static_cast<float>(sums[static_cast<std::size_t>(c) * dim + j] / static_cast<double>(counts[c]));
      }
    }
  }
  if (inertia != nullptr) *inertia = sse;
  return centres;
}

std::vector<std::uint8_t> train_from_patches(const std::vector<TrainPatch>& patches, const TrainConfig& cfg,
                                             std::string* err, TrainReport* report) {
  const std::int32_t classes = static_cast<std::int32_t>(cfg.class_names.size());
  if (classes <= 0 || classes > kMaxTerrainClasses) {
    set_err(err, "train: need 1..8 class names");
    return {};
  }
  if (cfg.textons_per_class <= 0 || cfg.textons_per_class * classes > terrain::kMaxModelTextons) {
    set_err(err, "train: textons per class out of range");
    return {};
  }
  terrain::FeatureConfig fc = cfg.features;
  fc.texton_count = 1;  // validated below with the real count
  if (!fc.valid()) {
    set_err(err, "train: invalid feature configuration");
    return {};
  }
  const std::int32_t dim = fc.dim();
  // Band views of every patch: known range -> its band only; unknown -> every enabled band emulated.
  struct BandPatch {
    cv::Mat image;
    std::int32_t class_id;
    std::int32_t band;
  };
  std::vector<BandPatch> views;
  terrain::ModelMeta meta;
  meta.features = fc;
  meta.knn_k = cfg.knn_k;
  meta.vote_alpha = cfg.vote_alpha;
  meta.focal_px = cfg.focal_px;
  meta.cell_m = cfg.cell_m;
  meta.native_range_m = 0.0f;
  for (const TrainPatch& p : patches) {
    if (p.class_id < 0 || p.class_id >= classes) {
      set_err(err, "train: patch class id out of range");
      return {};
    }
    if (p.image.empty() || p.image.depth() != CV_8U || (p.image.channels() != 1 && p.image.channels() != 3)) {
      set_err(err, "train: patches must be 8-bit gray or BGR");
      return {};
    }
    if (fc.channels == 3 && p.image.channels() != 3) {
      set_err(err, "train: colour features need BGR patches");
      return {};
    }
    if (std::isfinite(p.range_m)) {
      const std::int32_t b = meta.band_of(p.range_m);
      if (cfg.band_enabled[b]) views.push_back({p.image, p.class_id, b});
    } else {
      for (std::int32_t b = 0; b < kRangeBands; ++b) {
        if (!cfg.band_enabled[b]) continue;
        cv::Mat v;
        try {
          v = emulate_range(p.image, cfg.band_centre_m[b], cfg.focal_px, cfg.cell_m);
        } catch (const cv::Exception& e) {
          set_err(err, std::string("train: OpenCV: ") + e.what());
          return {};
        }
        if (v.cols >= terrain::kMinPatchSide && v.rows >= terrain::kMinPatchSide) views.push_back({v, p.class_id, b});
      }
    }
  }
  if (views.empty()) {
    set_err(err, "train: no usable patches");
    return {};
  }
  std::int32_t max_pixels = 0;
  for (const BandPatch& v : views) max_pixels = std::max(max_pixels, v.image.cols * v.image.rows);
  std::vector<std::int16_t> plane(terrain::scratch_plane_elems(max_pixels));
  std::vector<std::uint8_t> gray(static_cast<std::size_t>(max_pixels));
  terrain::FeatureScratch scratch;
  scratch.plane = plane.data();
  scratch.gray = gray.data();
  scratch.max_pixels = max_pixels;

  // Deterministic per-class, per-band order (shuffled) for sampling and database subsampling.
  SplitMix rng{cfg.seed * 7919u + 17u};
  std::vector<std::vector<std::size_t>> by_class(static_cast<std::size_t>(classes));
  for (std::size_t i = 0; i < views.size(); ++i) by_class[views[i].class_id].push_back(i);
  for (auto& list : by_class) {
    for (std::size_t i = list.size(); i > 1; --i) std::swap(list[i - 1], list[rng.below(i)]);
  }

  // Dictionary: k-means per class on sampled neighbourhood vectors, then the joint dictionary.
  std::vector<std::int16_t> textons;
  std::vector<std::int16_t> vecs(static_cast<std::size_t>(max_pixels) * dim);
  double inertia_total = 0.0;
  for (std::int32_t c = 0; c < classes; ++c) {
    const auto& list = by_class[c];
    if (list.empty()) {
      set_err(err, "train: class '" + cfg.class_names[c] + "' has no patches");
      return {};
    }
    std::vector<float> pts;
    const std::int32_t want = cfg.kmeans_samples_per_class;
    const std::int32_t per_patch = std::max<std::int32_t>(1, want / static_cast<std::int32_t>(list.size()) + 1);
    for (std::size_t li = 0; li < list.size() && static_cast<std::int32_t>(pts.size() / dim) < want; ++li) {
      const BandPatch& v = views[list[li]];
      const std::int32_t nv = terrain::extract_texton_vectors(view(v.image), fc, scratch, vecs.data(), max_pixels);
      if (nv <= 0) continue;
      for (std::int32_t s = 0; s < per_patch && static_cast<std::int32_t>(pts.size() / dim) < want; ++s) {
        const std::int32_t pick = static_cast<std::int32_t>(rng.below(static_cast<std::uint64_t>(nv)));
        for (std::int32_t j = 0; j < dim; ++j) pts.push_back(vecs[static_cast<std::size_t>(pick) * dim + j]);
      }
    }
    double inertia = 0.0;
    const std::vector<float> centres =
        kmeans(pts, dim, cfg.textons_per_class, cfg.kmeans_iterations, cfg.seed + 1000u * (c + 1), &inertia);
    inertia_total += inertia;
    for (float v : centres) {
      const float r = std::floor(v + 0.5f);
      textons.push_back(static_cast<std::int16_t>(std::max<float>(-terrain::kQuantClamp, std::min<float>(terrain::kQuantClamp, r))));
    }
  }
  const std::int32_t tcount = cfg.textons_per_class * classes;
  fc.texton_count = static_cast<std::uint32_t>(tcount);
  meta.features = fc;
  meta.texton_count = tcount;
  meta.dim = dim;
  meta.feature_length = fc.feature_length();
  meta.class_count = classes;
  for (std::int32_t c = 0; c < classes; ++c) {
    std::snprintf(meta.class_names[c], terrain::kClassNameBytes, "%s", cfg.class_names[c].c_str());
  }
  std::vector<double> basis;
  std::vector<double> proj;
  const terrain::TextonIndex index = make_index(textons, tcount, dim, basis, proj);

  // Database: per band, up to max_histograms_per_class_per_band per class.
  std::vector<float> hist;
  std::vector<std::int32_t> labels;
  std::vector<float> f(static_cast<std::size_t>(meta.feature_length));
  for (std::int32_t b = 0; b < kRangeBands; ++b) {
    std::int32_t n_band = 0;
    for (std::int32_t c = 0; c < classes; ++c) {
      std::int32_t taken = 0;
      for (std::size_t idx : by_class[c]) {
        if (taken >= cfg.max_histograms_per_class_per_band) break;
        const BandPatch& v = views[idx];
        if (v.band != b) continue;
        if (terrain::compute_features(view(v.image), fc, index, scratch, f.data()) != Status::Ok) continue;
        hist.insert(hist.end(), f.begin(), f.end());
        labels.push_back(c);
        ++taken;
        ++n_band;
      }
    }
    meta.band_n[b] = n_band;
    if (report != nullptr) report->band_histograms[b] = n_band;
  }
  float native = 0.0f;
  for (const TrainPatch& p : patches) native = std::max(native, static_cast<float>(std::max(p.image.cols, p.image.rows)));
  meta.native_range_m = native > 0.0f ? cfg.focal_px * cfg.cell_m / native : 0.0f;
  std::vector<std::uint8_t> out(terrain::model_file_bytes(meta));
  const std::size_t written = terrain::serialise_model(meta, textons.data(), hist.data(), labels.data(), out.data(), out.size());
  if (written == 0) {
    set_err(err, "train: serialisation failed (inconsistent model)");
    return {};
  }
  if (report != nullptr) {
    report->textons = tcount;
    report->kmeans_inertia = inertia_total;
    report->model_bytes = written;
  }
  return out;
}

bool preset_features(const std::string& name, bool colour_data, terrain::FeatureConfig& f) {
  f = terrain::FeatureConfig{};
  f.channels = colour_data ? 3 : 1;
  if (name == "thesis") {
    f.normalise = terrain::Normalise::None;
    return true;
  }
  f.normalise = terrain::Normalise::PatchMeanStd;
  if (name == "textbook") return true;
  if (name != "best") return false;
  f.lbp = 1;
  f.grad = 1;
  // Block weights chosen among ~10 configurations on the held-out split of docs/terrain.md (so
  // those figures are slightly optimistic; the external gold test set is the unbiased check).
  f.w_lbp = colour_data ? 4.0f : 8.0f;
  f.w_grad = colour_data ? 2.0f : 4.0f;
  f.colour = colour_data ? 1 : 0;
  f.w_colour = 2.0f;
  return true;
}

bool in_split(const std::string& key, const SplitConfig& s) {
  if (s.split == Split::All) return true;
  const double u = static_cast<double>(fnv1a(key, s.seed) >> 11) * (1.0 / 9007199254740992.0);
  const bool test = u < s.test_fraction;
  return s.split == Split::Test ? test : !test;
}

std::string msl_site(const std::string& file_name) {
  const std::size_t p = file_name.find("_F");
  if (p == std::string::npos || p + 5 > file_name.size()) return "";
  const std::string site = file_name.substr(p + 2, 3);
  for (char c : site) {
    if (c < '0' || c > '9') return "";
  }
  return site;
}

bool parse_class_map(const std::string& text, std::vector<MaskClass>& out, std::string* err) {
  out.clear();
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t comma = text.find(',', pos);
    if (comma == std::string::npos) comma = text.size();
    const std::string item = text.substr(pos, comma - pos);
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 >= item.size()) {
      set_err(err, "bad class map item '" + item + "' (expected value:name)");
      return false;
    }
    const std::string number = item.substr(0, colon);
    char* end = nullptr;
    const long v = std::strtol(number.c_str(), &end, 10);
    if (end == nullptr || *end != '\0' || v < 0 || v > 254) {
      set_err(err, "bad mask value in '" + item + "'");
      return false;
    }
    out.push_back({static_cast<int>(v), item.substr(colon + 1)});
    pos = comma + 1;
  }
  if (out.empty() || out.size() > static_cast<std::size_t>(kMaxTerrainClasses)) {
    set_err(err, "class map needs 1..8 classes");
    return false;
  }
  return true;
}

bool load_mask_patches(const std::string& dir, const std::vector<MaskClass>& classes, int patch, int stride,
                       const SplitConfig& split, int max_images, std::vector<TrainPatch>& out, LoadStats* stats,
                       std::string* err) {
  if (patch < terrain::kMinPatchSide || stride <= 0) {
    set_err(err, "bad patch size or stride");
    return false;
  }
  const std::vector<std::string> images = list_dir(dir + "/images", false);
  if (images.empty()) {
    set_err(err, "no images in " + dir + "/images");
    return false;
  }
  int lut[256];
  for (int& v : lut) v = -1;
  for (std::size_t i = 0; i < classes.size(); ++i) lut[classes[i].mask_value] = static_cast<int>(i);
  std::vector<std::string> groups;
  int used = 0;
  for (const std::string& name : images) {
    if (!has_ext(name, ".jpg") && !has_ext(name, ".png")) continue;
    const std::string site = msl_site(name);
    const std::string key = site.empty() ? name : site;
    if (!in_split(key, split)) continue;
    if (max_images > 0 && used >= max_images) break;
    const std::string stem = name.substr(0, name.rfind('.'));
    cv::Mat img;
    cv::Mat mask;
    try {
      img = cv::imread(dir + "/images/" + name, cv::IMREAD_GRAYSCALE);
      mask = cv::imread(dir + "/masks/" + stem + ".png", cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception&) {
      continue;
    }
    if (img.empty() || mask.empty() || img.size() != mask.size()) continue;
    ++used;
    if (std::find(groups.begin(), groups.end(), key) == groups.end()) groups.push_back(key);
    for (int y = 0; y + patch <= img.rows; y += stride) {
      for (int x = 0; x + patch <= img.cols; x += stride) {
        const std::uint8_t v0 = mask.at<std::uint8_t>(y, x);
        if (lut[v0] < 0) continue;
        bool pure = true;
        for (int yy = y; yy < y + patch && pure; ++yy) {
          const std::uint8_t* m = mask.ptr<std::uint8_t>(yy);
          for (int xx = x; xx < x + patch; ++xx) {
            if (m[xx] != v0) {
              pure = false;
              break;
            }
          }
        }
        if (!pure) continue;
        TrainPatch p;
        p.image = img(cv::Rect(x, y, patch, patch)).clone();
        p.class_id = lut[v0];
        p.group = key;
        out.push_back(std::move(p));
      }
    }
  }
  if (stats != nullptr) {
    stats->images = used;
    stats->groups = static_cast<std::int32_t>(groups.size());
  }
  return true;
}

bool load_folder_patches(const std::string& dir, std::vector<std::string>& class_names, int max_side,
                         const SplitConfig& split, std::vector<TrainPatch>& out, LoadStats* stats, std::string* err) {
  const std::vector<std::string> folders = list_dir(dir, true);
  if (folders.empty()) {
    set_err(err, "no class folders in " + dir);
    return false;
  }
  const bool learn = class_names.empty();
  if (learn) {
    class_names = folders;
    if (class_names.size() > static_cast<std::size_t>(kMaxTerrainClasses)) {
      set_err(err, "more than 8 class folders");
      return false;
    }
  }
  int used = 0;
  for (const std::string& folder : folders) {
    const auto it = std::find(class_names.begin(), class_names.end(), folder);
    if (it == class_names.end()) {
      set_err(err, "folder '" + folder + "' is not a class of the model");
      return false;
    }
    const std::int32_t cid = static_cast<std::int32_t>(it - class_names.begin());
    for (const std::string& name : list_dir(dir + "/" + folder, false)) {
      if (!has_ext(name, ".jpg") && !has_ext(name, ".png") && !has_ext(name, ".jpeg")) continue;
      if (!in_split(folder + "/" + name, split)) continue;
      cv::Mat img;
      try {
        img = cv::imread(dir + "/" + folder + "/" + name, cv::IMREAD_COLOR);
        if (img.empty()) continue;
        const int side = std::max(img.cols, img.rows);
        if (max_side > 0 && side > max_side) {
          const double s = static_cast<double>(max_side) / side;
          cv::Mat small;
          cv::resize(img, small, cv::Size(std::max(terrain::kMinPatchSide, static_cast<int>(std::lround(img.cols * s))),
                                          std::max(terrain::kMinPatchSide, static_cast<int>(std::lround(img.rows * s)))),
                     0, 0, cv::INTER_AREA);
          img = small;
        }
      } catch (const cv::Exception&) {
        continue;
      }
      if (img.cols < terrain::kMinPatchSide || img.rows < terrain::kMinPatchSide) continue;
      TrainPatch p;
      p.image = img;
      p.class_id = cid;
      p.group = folder + "/" + name;
      out.push_back(std::move(p));
      ++used;
    }
  }
  if (stats != nullptr) {
    stats->images = used;
    stats->groups = used;
  }
  return true;
}

void finish_metrics(EvalResult& r) {
  const std::size_t n = r.classes.size();
  r.precision.assign(n, 0.0);
  r.recall.assign(n, 0.0);
  std::int64_t correct = 0;
  std::int64_t total = 0;
  double recall_sum = 0.0;
  int present = 0;
  for (std::size_t t = 0; t < n; ++t) {
    std::int64_t row = 0;
    std::int64_t col = 0;
    for (std::size_t p = 0; p < n; ++p) {
      row += r.confusion[t][p];
      col += r.confusion[p][t];
    }
    correct += r.confusion[t][t];
    total += row;
    r.recall[t] = row > 0 ? static_cast<double>(r.confusion[t][t]) / row : 0.0;
    r.precision[t] = col > 0 ? static_cast<double>(r.confusion[t][t]) / col : 0.0;
    if (row > 0) {
      recall_sum += r.recall[t];
      ++present;
    }
  }
  r.patches = total;
  r.accuracy = total > 0 ? static_cast<double>(correct) / total : 0.0;
  r.balanced_accuracy = present > 0 ? recall_sum / present : 0.0;
}

bool evaluate(terrain::TerrainClassifier& classifier, const std::vector<TrainPatch>& patches, int band,
              EvalResult& result, std::string* err) {
  const std::int32_t n = classifier.class_count();
  result.classes.clear();
  for (std::int32_t c = 0; c < n; ++c) result.classes.push_back(classifier.class_name(c));
  result.confusion.assign(static_cast<std::size_t>(n), std::vector<std::int64_t>(static_cast<std::size_t>(n), 0));
  result.rejected = 0;
  for (const TrainPatch& p : patches) {
    if (p.class_id < 0 || p.class_id >= n) {
      set_err(err, "evaluate: patch class outside the model's classes");
      return false;
    }
    ClassDistribution d;
    // Patches without a range (real photos) are scored at native resolution: band 0.
    const std::int32_t b = band >= 0 ? band : (std::isfinite(p.range_m) ? classifier.band_of(p.range_m) : 0);
    const Status s = classifier.classify_band(view(p.image), b, d);
    if (s != Status::Ok || !d.valid()) {
      ++result.rejected;
      continue;
    }
    ++result.confusion[static_cast<std::size_t>(p.class_id)][static_cast<std::size_t>(d.best)];
  }
  finish_metrics(result);
  return true;
}

bool GroundClassifier::load(const std::vector<std::uint8_t>& file, std::string* err, int max_patch_side) {
  char why[256] = {};
  std::vector<std::uint8_t> bytes = file;
  if (terrain::is_cascade_image(file.data(), file.size())) {  // a cascade: its texton model
    terrain::CascadeMeta cm;
    const std::uint8_t* t = nullptr;
    std::size_t tn = 0;
    if (terrain::parse_cascade(file.data(), file.size(), cm, &t, &tn, why, sizeof why) != Status::Ok) {
      set_err(err, why);
      return false;
    }
    bytes.assign(t, t + tn);
  }
  terrain::ModelMeta meta;
  if (terrain::parse_model(bytes.data(), bytes.size(), meta, nullptr, nullptr, nullptr, why, sizeof why) != Status::Ok) {
    set_err(err, why);
    return false;
  }
  const terrain::TerrainCapacities caps = ground_capacities(meta, max_patch_side);
  return init_ground(arena, terrain::TerrainClassifier::arena_bytes(caps, meta), err, [&](char* why_out, std::size_t n) {
    return classifier.init(arena, caps, bytes.data(), bytes.size(), why_out, n);
  });
}

terrain::TerrainCapacities ground_capacities(const terrain::ModelMeta& meta, int max_patch_side) {
  terrain::TerrainCapacities caps;
  caps.max_textons = meta.texton_count;
  caps.max_train_histograms = std::max<std::int64_t>(1, meta.total_histograms());
  caps.max_patch_width = max_patch_side;
  caps.max_patch_height = max_patch_side;
  return caps;
}

bool write_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const bool okw = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && okw;
}

bool read_file(const std::string& path, std::vector<std::uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  bytes.clear();
  std::uint8_t buf[65536];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + got);
  std::fclose(f);
  return true;
}

}  // namespace slipnav::terrain_tools
