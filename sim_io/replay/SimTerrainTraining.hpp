#pragma once
// Training the terrain classifier from simulated streams (ground tool, `slipnav train-sim-terrain`):
// the truth class map and heights say what every 0.4 m map cell is; each cell visible in a left
// image (true pose, calibration) is cut as the onboard index cuts it — its footprint quad resampled
// to a square of sqrt(footprint area) pixels (8..64) — labelled where the cell is one class
// (purity >= 0.9), with its range from the camera, then trained by terrain_tools::train_from_patches
// (or train_cascade: its thresholds learnt on blocks of 20 frames held out of the fitting).
#include <string>
#include <vector>

#include "components/interfaces/Pose.hpp"
#include "sim_io/replay/Truth.hpp"
#include "sim_io/stream/StreamFormat.hpp"
#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace slipnav::replay {

// The pose at stamp from a time-ordered list (interpolated; false outside it).
bool interpolate_pose(const std::vector<Pose3>& poses, std::int64_t stamp, Pose3& out);
// A truth cell (its plane from the truth slopes) cut from a left image as the onboard index cuts
// it. False when a corner is behind the camera or outside the image, or the footprint is tiny.
bool cut_cell_patch(const cv::Mat& img, const stream::StereoCalibration& cal, const Pose3& cam_from_world,
                    const TruthCell& c, double cell_m, cv::Mat& out);

struct SimPatchOptions {
  int image_stride = 2;          // every n-th stereo frame
  int channels = 3;              // 1 grey, 3 BGR
  double min_range_m = 1.0, max_range_m = 9.0;
  int max_per_class = 2500;      // deterministic subsampling above this
  bool cascade = false;          // train a cascade (cheap stages before the texton model, thesis ch. 5)
};

// The name a stream's patches are grouped under for the cascade's validation split: the scenario and
// seed from stream.yaml, or the folder's own name when there is no scenario. Never the path, so a
// training gives the same model wherever the stream lies.
std::string stream_split_id(const stream::StreamMeta& meta, const std::string& stream_dir);

// Appends the patches of one stream. class_names: the vocabulary (empty: filled from the truth).
bool collect_sim_patches(const std::string& stream_dir, const SimPatchOptions& options,
                         std::vector<std::string>& class_names, std::vector<terrain_tools::TrainPatch>& out,
                         std::string* err);

// Trains a model from several streams and writes it. report receives per-class patch counts.
bool train_sim_terrain(const std::vector<std::string>& streams, const std::string& model_path,
                       const SimPatchOptions& options, std::string* report, std::string* err);

}  // namespace slipnav::replay
