#pragma once
// Ground-side terrain training, data loading and evaluation (heap and OpenCV allowed here).
//   train_from_patches(): labelled patches (+ range when known) -> model file bytes, the library
//   entry the integrator calls to train from simulated streams (image crops + truth class maps).
//   load_mask_patches() / load_folder_patches(): the AI4Mars "masks" and "folders" layouts, with a
//   deterministic held-out split (by site for masks, by file for folders).
//   evaluate(): runs the onboard TerrainClassifier over patches and fills confusion/metrics.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "components/terrain/TerrainClassifier.hpp"
#include "components/terrain/TerrainModel.hpp"

namespace slipnav::terrain_tools {

struct TrainPatch {
  cv::Mat image;  // CV_8UC1 or CV_8UC3 (BGR)
  std::int32_t class_id = 0;
  float range_m = NAN;  // NaN: unknown -> every band is emulated from the patch
  std::string group;    // split key the loader used (AI4Mars site, or the photo's file); may be empty
};

// The onboard image view of a cv::Mat (no copy).
ConstImageU8 mat_view(const cv::Mat& m);

struct TrainConfig {
  terrain::FeatureConfig features;  // texton_count is set by training
  std::vector<std::string> class_names;
  std::int32_t textons_per_class = 30;
  std::int32_t kmeans_iterations = 25;
  std::int32_t kmeans_samples_per_class = 20000;
  std::int32_t max_histograms_per_class_per_band = 1500;
  std::uint64_t seed = 1;
  std::uint32_t knn_k = 7;
  float vote_alpha = 0.5f;
  float focal_px = 400.0f;  // camera for far-band emulation: footprint = focal_px * cell_m / range
  float cell_m = 0.16f;
  float band_centre_m[kRangeBands] = {1.5f, 2.5f, 3.5f, 4.5f, 6.0f};
  bool band_enabled[kRangeBands] = {true, true, true, true, true};
};

// Feature presets (the CLI's --preset): "thesis" raw 5x5 textons (thesis 2.8); "textbook" the same
// on patches normalised to zero mean and unit spread; "best" the textbook textons plus the
// exposure-invariant LBP and gradient blocks (and the colour histogram on colour data). The k-NN
// (k = 7, chi-square) is the same for all. False for an unknown name.
bool preset_features(const std::string& name, bool colour_data, terrain::FeatureConfig& out);

struct TrainReport {
  std::int32_t band_histograms[kRangeBands] = {};
  std::int32_t textons = 0;
  double kmeans_inertia = 0.0;
  std::size_t model_bytes = 0;
};

// The patch as seen at range_m: blurred and down-sampled to the cell's pixel footprint
// (focal_px * cell_m / range_m pixels across) when that is smaller than the patch; else unchanged.
cv::Mat emulate_range(const cv::Mat& patch, float range_m, float focal_px, float cell_m);

// Deterministic k-means (k-means++ seeding, Lloyd iterations, splitmix64 RNG from seed). points:
// n x dim row-major. Returns k x dim centres; inertia (may be null) receives the final SSE.
std::vector<float> kmeans(const std::vector<float>& points, std::int32_t dim, std::int32_t k, std::int32_t iterations,
                          std::uint64_t seed, double* inertia);

// Trains a model; empty vector and err on failure.
std::vector<std::uint8_t> train_from_patches(const std::vector<TrainPatch>& patches, const TrainConfig& cfg,
                                             std::string* err, TrainReport* report = nullptr);

// Split selection for the loaders.
enum class Split { All, Train, Test };
struct SplitConfig {
  Split split = Split::All;
  double test_fraction = 0.2;
  std::uint64_t seed = 0;
};
bool in_split(const std::string& key, const SplitConfig& s);
// The site of an AI4Mars/MSL file name: the 3 digits after "_F" (F<site:3><drive:4>), or "" if none.
std::string msl_site(const std::string& file_name);

struct MaskClass {
  int mask_value = 0;
  std::string name;
};
// Parses "0:soil,1:bedrock,2:sand,3:big_rock".
bool parse_class_map(const std::string& text, std::vector<MaskClass>& out, std::string* err);

struct LoadStats {
  std::int32_t images = 0;
  std::int32_t groups = 0;  // sites (masks) or files (folders) in the split
};

// masks layout: DIR/images/*.jpg + DIR/masks/<same stem>.png. Patches of patch x patch on a grid of
// `stride`, kept where the mask is pure and its value is in `classes`; class_id = index in classes.
// max_images > 0 limits the images read (after the split, in sorted order).
bool load_mask_patches(const std::string& dir, const std::vector<MaskClass>& classes, int patch, int stride,
                       const SplitConfig& split, int max_images, std::vector<TrainPatch>& out, LoadStats* stats,
                       std::string* err);
// folders layout: DIR/<class>/*.jpg|png; each image is one patch (colour), shrunk so its longer
// side is at most max_side. class_names: the vocabulary (empty: take the folder names, sorted, and
// return them); a folder not in a non-empty vocabulary is an error.
bool load_folder_patches(const std::string& dir, std::vector<std::string>& class_names, int max_side,
                         const SplitConfig& split, std::vector<TrainPatch>& out, LoadStats* stats, std::string* err);

struct EvalResult {
  std::vector<std::string> classes;
  std::vector<std::vector<std::int64_t>> confusion;  // [true][predicted]
  std::int64_t patches = 0;
  std::int64_t rejected = 0;
  double accuracy = 0.0;
  double balanced_accuracy = 0.0;
  std::vector<double> precision, recall;
};
// Classifies every patch with the onboard classifier: on `band` when >= 0, else on the band of
// range_m, and on band 0 (native resolution) when range_m is NaN.
bool evaluate(terrain::TerrainClassifier& classifier, const std::vector<TrainPatch>& patches, int band,
              EvalResult& result, std::string* err);
void finish_metrics(EvalResult& r);

// A TerrainClassifier with its own arena (ground side). A cascade file loads its texton model.
struct GroundClassifier {
  InitArena arena;
  terrain::TerrainClassifier classifier;
  bool load(const std::vector<std::uint8_t>& bytes, std::string* err, int max_patch_side = 256);
};

// Capacities that fit exactly this model, patches up to max_patch_side (ground side).
terrain::TerrainCapacities ground_capacities(const terrain::ModelMeta& meta, int max_patch_side);
// Reserves `bytes` of arena, runs init(why, why_len) and seals the arena; false and err on failure.
template <typename Init>
bool init_ground(InitArena& arena, std::size_t bytes, std::string* err, Init init) {
  char why[256] = {};
  if (!arena.reserve(bytes)) {
    if (err != nullptr) *err = "cannot reserve the classifier arena";
    return false;
  }
  if (init(why, sizeof why) != Status::Ok) {
    if (err != nullptr) *err = why;
    return false;
  }
  arena.seal();
  return true;
}

bool write_file(const std::string& path, const std::vector<std::uint8_t>& bytes);
bool read_file(const std::string& path, std::vector<std::uint8_t>& bytes);

}  // namespace slipnav::terrain_tools
