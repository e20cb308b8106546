#pragma once
// `slipnav learn-auto`: terrain learned from the rover's own slip (thesis chapter 3), ground side.
//
// Examples (collect_auto_examples): every valid step of a recorded stream that ends in a new cell
// (the first step on arrival; the next ones while stuck there are not new) which the rover saw
// beforehand from at least min_range_m — the latest such view, as the TrainingAssociator keeps
// the newest distant observation — gives (patch cut from that view as the onboard index cuts it,
// its range; the step's pitch along the heading and slip X measured on arrival). The stream's
// truth/steps.csv supplies the per-step slip and attitude (what SlipEstimator measures from the
// encoders and the pose source) and the true class (used only by --supervision labels and for
// scoring). Nothing else is labelled: the texton dictionary is k-means over all training patches.
//
// learn_auto: dictionary → feature vectors (the flight classifier's) → PCA to histogram_dims plus
// the mean colour, standardised → EM (AutoEm.hpp) → MODELDIR/terrain.model (the dictionary, its
// k-NN database labelled with the learned components, names auto-0.. or the true names for
// labels) + MODELDIR/auto_terrain.model (the AutoTerrainModel the flight evaluates) →
// held-out scoring on the --test streams: the flight topology replayed over each with the model
// frozen (slip predicted from afar, scored on arrival: `slipnav replay`'s slip_x_rmse_pct), the
// examples' vision-only assignment against the truth (Hungarian matching) → MODELDIR/metrics.json.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "components/flight/VoStage.hpp"
#include "sim_io/auto_learn/AutoEm.hpp"

namespace slipnav::auto_learn {

struct AutoExample {
  cv::Mat patch;          // BGR
  float range_m = 0;      // from the camera when seen
  std::int64_t seen_ns = 0, arrival_ns = 0;
  double pitch_deg = 0, roll_deg = 0, slip_x_pct = 0;
  int true_class = -1;    // index into the vocabulary (scoring / labels only)
  std::vector<float> features;  // filled by learn_auto
  double colour[3] = {0, 0, 0};
};

struct ExampleOptions {
  double min_range_m = 2.0;  // TrainingAssociatorConfig::min_range_m
  double max_range_m = 8.0;
};

// Appends one stream's examples. vocabulary: true class names (empty: taken from the stream).
bool collect_auto_examples(const std::string& stream_dir, const ExampleOptions& options,
                           std::vector<std::string>& vocabulary, std::vector<AutoExample>& out, std::string* err);

struct LearnAutoOptions {
  std::vector<std::string> train_streams, test_streams;
  std::string out_dir;
  EmConfig em;
  std::string method = "gmm";  // gmm (chapter 3: Gaussians over 3 PCs + colour) or mfa (chapter 4: factor analysers over the full vector)
  int histogram_dims = 3;
  bool colour = true;
  int textons = 96;
  bool replay_test = true;     // score held-out streams through the flight topology
  PoseSourceMode replay_pose_source = PoseSourceMode::Stream;  // of those replays (demo --no-labels: vo)
  ExampleOptions examples;
  // Diagnostic (EmConfig::start_classes): "a+b,c,d": component 0 starts from true classes a and b,
  // 1 from c, 2 from d; every class met in training must be named. Empty: no class start.
  std::string start_classes;
};

struct LearnAutoReport {
  std::size_t train_examples = 0, test_examples = 0;
  double slip_x_rmse_pct = -1;          // replay-scored, pooled over the test streams
  std::uint64_t slip_pairs = 0;
  // The same predictions asked at the heading driven on arrival (replay's slip_x_rmse_driven_heading_pct:
  // the fair figure for a direction-dependent slope), pooled over its pairs.
  double driven_slip_x_rmse_pct = -1;
  std::uint64_t driven_slip_pairs = 0;
  double example_slip_x_rmse_pct = -1;  // per held-out example (features from afar, slope on arrival)
  double knn3_slip_x_rmse_pct = -1;     // baseline: k-NN (k = 3) on (reduced x, pitch) -> slip
  double lwpr_slip_x_rmse_pct = -1;     // baseline: LWPR on (3 PC scores, pitch) -> slip
  double terrain_agreement = -1;        // held-out examples, Hungarian-matched
  double train_terrain_agreement = -1;
  EmResult fit;
  std::string summary;
};

bool learn_auto(const LearnAutoOptions& options, LearnAutoReport& report, std::string* err);
// A JSON array of numbers for metrics.json; NaN and ±inf become null (the file stays valid JSON).
std::string json_number_array(const std::vector<double>& values);

}  // namespace slipnav::auto_learn
