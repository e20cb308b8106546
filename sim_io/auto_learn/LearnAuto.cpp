#include "sim_io/auto_learn/LearnAuto.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "components/auto_terrain/AutoTerrain.hpp"
#include "components/lwpr/Lwpr.hpp"
#include "components/terrain/TerrainModel.hpp"
#include "sim_io/auto_learn/EmParts.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/replay/Replay.hpp"
#include "sim_io/replay/SimTerrainTraining.hpp"
#include "sim_io/replay/Truth.hpp"
#include "sim_io/stream/StreamIo.hpp"
#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace slipnav::auto_learn {

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

std::string base_name(const std::string& path) {
  std::string p = path;
  while (!p.empty() && p.back() == '/') p.pop_back();
  const std::size_t s = p.find_last_of('/');
  return s == std::string::npos ? p : p.substr(s + 1);
}

ConstImageU8 view(const cv::Mat& m) {
  return ConstImageU8(m.data, m.cols, m.rows, static_cast<std::int32_t>(m.step[0]), m.channels());
}

// The unlabelled texton dictionary: every training patch in one class.
bool train_dictionary(const std::vector<AutoExample>& ex, const LearnAutoOptions& o, float focal_px,
                      std::vector<std::uint8_t>& bytes, std::string* err) {
  std::vector<terrain_tools::TrainPatch> patches;
  for (const AutoExample& e : ex) {
    terrain_tools::TrainPatch p;
    p.image = e.patch;
    p.class_id = 0;
    p.range_m = e.range_m;
    patches.push_back(p);
  }
  terrain_tools::TrainConfig cfg;
  cfg.class_names = {"all"};
  cfg.features.channels = 3;
  cfg.features.normalise = terrain::Normalise::PatchMeanStd;
  cfg.features.lbp = 1;
  cfg.features.grad = 1;
  cfg.features.colour = 1;
  cfg.textons_per_class = o.textons;
  cfg.seed = o.em.seed;
  cfg.focal_px = focal_px;
  cfg.cell_m = 0.4f;
  bytes = terrain_tools::train_from_patches(patches, cfg, err);
  return !bytes.empty();
}

bool compute_features(terrain::TerrainClassifier& cls, std::vector<AutoExample>& ex, std::string* err) {
  for (AutoExample& e : ex) {
    ClassDistribution d;
    if (cls.classify(view(e.patch), e.range_m, d) != Status::Ok) {
      if (err) *err = "the dictionary classifier refused a training patch";
      return false;
    }
    const float* f = cls.last_features();
    e.features.assign(f, f + cls.meta().feature_length);
    auto_terrain::patch_mean_colour(view(e.patch), e.colour);
  }
  return true;
}

// PCA of the training feature vectors (histogram_dims directions) and standardisation of every
// dimension of x (projection scores and mean colour) to unit spread on the training set.
void fit_projection(const std::vector<AutoExample>& ex, const LearnAutoOptions& o, auto_terrain::AutoTerrainModel& m) {
  const int l = static_cast<int>(ex.front().features.size());
  const Eigen::Index n = static_cast<Eigen::Index>(ex.size());
  Eigen::MatrixXd h(n, l);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int k = 0; k < l; ++k) h(i, k) = ex[static_cast<std::size_t>(i)].features[static_cast<std::size_t>(k)];
  }
  const Eigen::VectorXd mean = h.colwise().mean().transpose();
  const Eigen::MatrixXd c = h.rowwise() - mean.transpose();
  const Eigen::MatrixXd cov = (c.transpose() * c) / static_cast<double>(std::max<Eigen::Index>(1, n - 1));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  m.feature_length = l;
  m.histogram_dims = std::min(o.histogram_dims, auto_terrain::kMaxHistogramDims);
  m.colour_dims = o.colour ? 3 : 0;
  m.dims = m.histogram_dims + m.colour_dims;
  for (int k = 0; k < l; ++k) m.feature_mean[k] = mean[k];
  for (int r = 0; r < m.histogram_dims; ++r) {
    Eigen::VectorXd v = eig.eigenvectors().col(l - 1 - r);  // eigenvalues ascending
    detail::make_largest_entry_positive(v);
    for (int k = 0; k < l; ++k) m.projection[static_cast<std::size_t>(r) * static_cast<std::size_t>(l) + static_cast<std::size_t>(k)] = v[k];
  }
  for (int r = 0; r < m.dims; ++r) {
    m.offset[r] = 0.0;
    m.scale[r] = 1.0;
  }
  // Raw x with unit scale, then offsets and scales from its spread.
  Eigen::MatrixXd raw(n, m.dims);
  for (Eigen::Index i = 0; i < n; ++i) {
    double x[auto_terrain::kMaxAutoDims];
    auto_terrain::project_features(m, ex[static_cast<std::size_t>(i)].features.data(), ex[static_cast<std::size_t>(i)].colour, x);
    for (int r = 0; r < m.dims; ++r) raw(i, r) = x[r];
  }
  for (int r = 0; r < m.dims; ++r) {
    const double mu = raw.col(r).mean();
    const double sd = std::sqrt((raw.col(r).array() - mu).square().mean());
    m.offset[r] = mu;
    m.scale[r] = 1.0 / std::max(sd, 1e-6);
  }
}

// The factor-analyser model's input: the whole feature vector and the mean colour, each value
// centred and scaled to unit spread on the training set. A value that barely varies in training
// (a texton bin almost never seen) would get a huge scale and turn a single held-out occurrence
// into an outlier of hundreds of standard deviations: spreads are floored at 5 % of the typical
// (root-mean-square) spread.
bool fit_factor_input(const std::vector<AutoExample>& ex, const LearnAutoOptions& o, auto_terrain::AutoTerrainModel& m,
                      std::string* err) {
  const int l = static_cast<int>(ex.front().features.size());
  const int dims = l + (o.colour ? 3 : 0);
  if (dims > auto_terrain::kMaxMfaDims) {
    if (err) *err = "--method mfa: " + std::to_string(dims) + " feature values exceed the flight model's " +
                    std::to_string(auto_terrain::kMaxMfaDims) + " (fewer --textons)";
    return false;
  }
  m.kind = auto_terrain::kAutoFactor;
  m.feature_length = l;
  m.histogram_dims = 0;
  m.colour_dims = o.colour ? 3 : 0;
  m.dims = dims;
  m.latent_dims = o.em.latent_dims;
  const Eigen::Index n = static_cast<Eigen::Index>(ex.size());
  Eigen::MatrixXd v(n, dims);
  for (Eigen::Index i = 0; i < n; ++i) {
    const AutoExample& e = ex[static_cast<std::size_t>(i)];
    for (int k = 0; k < l; ++k) v(i, k) = e.features[static_cast<std::size_t>(k)];
    for (int c = 0; c < m.colour_dims; ++c) v(i, l + c) = e.colour[c];
  }
  const Eigen::VectorXd mean = v.colwise().mean().transpose();
  const Eigen::VectorXd sd = ((v.rowwise() - mean.transpose()).array().square().colwise().mean()).sqrt().transpose();
  const double floor = std::max(0.05 * std::sqrt(sd.array().square().mean()), 1e-12);
  for (int r = 0; r < dims; ++r) {
    m.input_offset[r] = mean[r];
    m.input_scale[r] = 1.0 / std::max(sd[r], floor);
  }
  return true;
}

EmData make_data(const std::vector<AutoExample>& ex, const auto_terrain::AutoTerrainModel& m) {
  EmData d;
  d.x.resize(static_cast<Eigen::Index>(ex.size()), m.dims);
  for (std::size_t i = 0; i < ex.size(); ++i) {
    double x[auto_terrain::kMaxAutoInputDims];
    auto_terrain::project_features(m, ex[i].features.data(), ex[i].colour, x);
    for (int r = 0; r < m.dims; ++r) d.x(static_cast<Eigen::Index>(i), r) = x[r];
    d.pitch_deg.push_back(ex[i].pitch_deg);
    d.slip_pct.push_back(ex[i].slip_x_pct);
    d.label.push_back(ex[i].true_class);
  }
  return d;
}

// MODELDIR/examples.csv: what the EM saw (the reduced features), for analysis outside the
// program: split, x_0..x_{d-1}, pitch, slip X, true class (scoring only).
bool write_examples_csv(const EmData& train, const EmData& test, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "split");
  for (Eigen::Index r = 0; r < train.x.cols(); ++r) std::fprintf(f, ",x%d", static_cast<int>(r));
  std::fprintf(f, ",pitch_deg,slip_x_pct,true_class\n");
  for (const EmData* d : {&train, &test}) {
    for (Eigen::Index i = 0; i < d->x.rows(); ++i) {
      std::fprintf(f, "%s", d == &train ? "train" : "test");
      for (Eigen::Index r = 0; r < d->x.cols(); ++r) std::fprintf(f, ",%.9g", d->x(i, r));
      const std::size_t u = static_cast<std::size_t>(i);
      std::fprintf(f, ",%.9g,%.9g,%d\n", d->pitch_deg[u], d->slip_pct[u], d->label[u]);
    }
  }
  return std::fclose(f) == 0;
}

// MODELDIR/example_predictions.csv: per held-out example the predicted slip X (empty: not
// answered), so that models answering different examples can be compared on the common ones.
bool write_example_predictions(const std::vector<AutoExample>& test, const std::vector<double>& pred,
                               const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "example,pitch_deg,slip_x_pct,true_class,predicted_slip_x_pct\n");
  for (std::size_t i = 0; i < test.size(); ++i) {
    std::fprintf(f, "%zu,%.9g,%.9g,%d,", i, test[i].pitch_deg, test[i].slip_x_pct, test[i].true_class);
    if (std::isfinite(pred[i])) std::fprintf(f, "%.9g", pred[i]);
    std::fprintf(f, "\n");
  }
  return std::fclose(f) == 0;
}

// terrain.model: the dictionary with its k-NN database replaced by the training examples' feature
// vectors, each labelled with its learned component (argmax of the final responsibilities).
bool write_terrain_model(const std::vector<std::uint8_t>& dict, const std::vector<AutoExample>& ex, const EmResult& fit,
                         const std::vector<std::string>& names, const std::string& path, std::string* err) {
  terrain::ModelMeta meta;
  char why[200] = {};
  if (terrain::parse_model(dict.data(), dict.size(), meta, nullptr, nullptr, nullptr, why, sizeof why) != Status::Ok) {
    if (err) *err = why;
    return false;
  }
  std::vector<std::int16_t> textons(static_cast<std::size_t>(meta.texton_count) * static_cast<std::size_t>(meta.dim));
  std::vector<float> old_h(static_cast<std::size_t>(meta.total_histograms()) * static_cast<std::size_t>(meta.feature_length));
  std::vector<std::int32_t> old_l(static_cast<std::size_t>(meta.total_histograms()));
  if (terrain::parse_model(dict.data(), dict.size(), meta, textons.data(), old_h.data(), old_l.data(), why, sizeof why) !=
      Status::Ok) {
    if (err) *err = why;
    return false;
  }
  const int k = static_cast<int>(fit.components.size());
  meta.class_count = k;
  for (int j = 0; j < k; ++j) {
    std::snprintf(meta.class_names[j], terrain::kClassNameBytes, "%s", names[static_cast<std::size_t>(j)].c_str());
  }
  std::vector<float> hist;
  std::vector<std::int32_t> labels;
  for (int b = 0; b < kRangeBands; ++b) {
    meta.band_n[b] = 0;
    for (std::size_t i = 0; i < ex.size(); ++i) {
      if (meta.band_of(ex[i].range_m) != b) continue;
      Eigen::Index best = 0;
      fit.resp.row(static_cast<Eigen::Index>(i)).maxCoeff(&best);
      hist.insert(hist.end(), ex[i].features.begin(), ex[i].features.end());
      labels.push_back(static_cast<std::int32_t>(best));
      ++meta.band_n[b];
    }
  }
  std::vector<std::uint8_t> out(terrain::model_file_bytes(meta));
  const std::size_t n = terrain::serialise_model(meta, textons.data(), hist.data(), labels.data(), out.data(), out.size());
  if (n == 0) {
    if (err) *err = "terrain model does not serialise";
    return false;
  }
  out.resize(n);
  if (!terrain_tools::write_file(path, out)) {
    if (err) *err = "cannot write " + path;
    return false;
  }
  return true;
}

double rmse(const std::vector<double>& e) {
  double s = 0;
  for (double v : e) s += v * v;
  return e.empty() ? -1.0 : std::sqrt(s / static_cast<double>(e.size()));
}

// k-NN (k = 3) regression on (x, pitch / 10°) — the chapter-4 baseline on the same inputs.
double knn3_rmse(const EmData& train, const EmData& test) {
  std::vector<double> err;
  for (Eigen::Index i = 0; i < test.x.rows(); ++i) {
    std::vector<std::pair<double, double>> d;
    for (Eigen::Index t = 0; t < train.x.rows(); ++t) {
      const double dp = (test.pitch_deg[static_cast<std::size_t>(i)] - train.pitch_deg[static_cast<std::size_t>(t)]) / 10.0;
      d.emplace_back((test.x.row(i) - train.x.row(t)).squaredNorm() + dp * dp, train.slip_pct[static_cast<std::size_t>(t)]);
    }
    const std::size_t k = std::min<std::size_t>(3, d.size());
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    double m = 0;
    for (std::size_t q = 0; q < k; ++q) m += d[q].second / static_cast<double>(k);
    err.push_back(m - test.slip_pct[static_cast<std::size_t>(i)]);
  }
  return rmse(err);
}

// LWPR (components/lwpr, the flight's regressor) on (the first three principal-component scores
// of the reduced features, pitch / 10°) -> slip X: the other chapter-4 baseline. LWPR takes at most
// kLwprMaxInputs = 4 inputs, hence three scores and not the colour. Trained online, 20 passes over
// the training examples in their order (deterministic); init_D = 4 on the standardised scores
// (fields start half a standard deviation wide; the library's 25 left most held-out examples
// without a field), predict cutoff 0.01 as the flight's regressor. A held-out example that no
// field answers gets the training mean slip (counted in lwpr_example_answers).
double lwpr_rmse(const EmData& train, const EmData& test, std::size_t& answered) {
  answered = 0;
  if (train.x.rows() < 1 || train.x.cols() < 3) return -1.0;
  LwprConfig cfg;
  cfg.n_in = 4;
  cfg.norm_in[3] = 10.0;
  cfg.norm_out = 10.0;
  cfg.init_d = 4.0;
  cfg.predict_cutoff = 0.01;
  std::vector<LwprField> storage(1000);
  auto lwpr = std::make_unique<Lwpr>();
  if (lwpr->init(cfg, storage.data(), storage.size()) != Status::Ok) return -1.0;
  const auto input = [](const EmData& d, Eigen::Index i, double* x) {
    for (int k = 0; k < 3; ++k) x[k] = d.x(i, k);
    x[3] = d.pitch_deg[static_cast<std::size_t>(i)];
  };
  double mean = 0;
  for (double z : train.slip_pct) mean += z / static_cast<double>(train.slip_pct.size());
  for (int pass = 0; pass < 20; ++pass) {
    for (Eigen::Index i = 0; i < train.x.rows(); ++i) {
      double x[4];
      input(train, i, x);
      (void)lwpr->update(x, train.slip_pct[static_cast<std::size_t>(i)]);  // finite: validated by the EM
    }
  }
  std::vector<double> err;
  for (Eigen::Index i = 0; i < test.x.rows(); ++i) {
    double x[4];
    input(test, i, x);
    const LwprPrediction p = lwpr->predict(x);
    if (p.valid) ++answered;
    err.push_back((p.valid ? p.value : mean) - test.slip_pct[static_cast<std::size_t>(i)]);
  }
  return rmse(err);
}

std::vector<int> vision_assignment(const auto_terrain::AutoTerrainModel& m, const EmData& d) {
  std::vector<int> out;
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
    double x[auto_terrain::kMaxAutoInputDims];
    for (int r = 0; r < m.dims; ++r) x[r] = d.x(i, r);
    ClassDistribution p;
    out.push_back(auto_terrain::vision_posterior(m, x, p) ? p.best : -1);
  }
  return out;
}


}  // namespace

// NaN/inf (a restart that never produced a finite likelihood) become null: the file stays JSON.
std::string json_number_array(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + ground::json_number(v[i]);
  return s + "]";
}

bool collect_auto_examples(const std::string& dir, const ExampleOptions& opt, std::vector<std::string>& vocab,
                           std::vector<AutoExample>& out, std::string* err) {
  stream::StreamData data;
  if (!stream::read_stream(dir, data) || !data.has_calibration) {
    if (err) *err = dir + ": not a readable stream with calibration";
    return false;
  }
  replay::StreamTruth truth;
  if (!replay::load_truth(dir, truth, err)) return false;
  if (truth.slope_n == 0) {
    if (err) *err = dir + "/truth/slopes.csv: unusable";
    return false;
  }
  std::vector<int> to_vocab(truth.class_names.size(), -1);
  for (std::size_t t = 0; t < truth.class_names.size(); ++t) {
    auto it = std::find(vocab.begin(), vocab.end(), truth.class_names[t]);
    if (it == vocab.end()) {
      vocab.push_back(truth.class_names[t]);
      it = vocab.end() - 1;
    }
    to_vocab[t] = static_cast<int>(it - vocab.begin());
  }
  // Steps with what the rover needs to learn from them.
  // Only the first step that ends in a cell counts (as replay scores a prediction against the
  // first step on arrival): a rover stuck in one cell would otherwise add the same view and
  // slope dozens of times.
  std::vector<const replay::TruthStep*> steps;
  const replay::TruthCell* previous = nullptr;
  for (const replay::TruthStep& s : truth.steps) {
    const replay::TruthCell* cell = truth.slope_cell(s.x_m, s.y_m);
    const bool same = cell == previous;
    previous = cell;
    if (s.start_ns < 0 || !std::isfinite(s.pitch_rad) || !std::isfinite(s.slip_x_pct)) continue;
    if (cell == nullptr || same) continue;
    steps.push_back(&s);
  }
  std::vector<AutoExample> found(steps.size());
  std::vector<char> have(steps.size(), 0);
  const stream::StereoCalibration& cal = data.calibration;
  for (const stream::ImageEntry& e : data.images) {
    Pose3 rover;
    if (!replay::interpolate_pose(data.poses, e.stamp_ns, rover)) continue;
    const Pose3 cam = rover.compose(cal.rover_from_left);
    const Pose3 cam_from_world = cam.inverse();
    cv::Mat img;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      if (steps[k]->start_ns <= e.stamp_ns) continue;  // seen before the rover drove there
      const replay::TruthCell* c = truth.slope_cell(steps[k]->x_m, steps[k]->y_m);
      const double range = (Eigen::Vector3d(c->x_m, c->y_m, c->height_m) - cam.t).norm();
      if (range < opt.min_range_m || range > opt.max_range_m) continue;
      if (img.empty()) {
        try {
          img = cv::imread(dir + "/" + e.left, cv::IMREAD_COLOR);
        } catch (const cv::Exception&) {
          break;
        }
        if (img.empty()) break;
      }
      AutoExample x;
      if (!replay::cut_cell_patch(img, cal, cam_from_world, *c, truth.slope_cell_m, x.patch)) continue;
      x.range_m = static_cast<float>(range);
      x.seen_ns = e.stamp_ns;
      found[k] = std::move(x);  // the latest distant view wins
      have[k] = 1;
    }
  }
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (!have[k]) continue;
    AutoExample& x = found[k];
    x.arrival_ns = steps[k]->end_ns;
    x.pitch_deg = steps[k]->pitch_rad * kDeg;
    x.roll_deg = std::isfinite(steps[k]->roll_rad) ? steps[k]->roll_rad * kDeg : 0.0;
    x.slip_x_pct = steps[k]->slip_x_pct;
    const int cls = steps[k]->cls;
    x.true_class = cls >= 0 && static_cast<std::size_t>(cls) < to_vocab.size() ? to_vocab[static_cast<std::size_t>(cls)] : -1;
    out.push_back(std::move(x));
  }
  return true;
}

namespace {

// LearnAutoOptions::start_classes ("a+b,c,d") → component of each vocabulary class; false (err)
// on an unknown name, a class named twice, or a class left out.
bool parse_start_classes(const std::string& spec, const std::vector<std::string>& vocab, std::vector<int>& out,
                         std::string* err) {
  out.assign(vocab.size(), -1);
  int component = 0;
  std::size_t start = 0;
  for (std::size_t guard = 0; guard <= spec.size(); ++guard) {
    const std::size_t end = std::min(spec.find_first_of(",+", start), spec.size());
    const std::string name = spec.substr(start, end - start);
    const auto it = std::find(vocab.begin(), vocab.end(), name);
    if (it == vocab.end() || out[static_cast<std::size_t>(it - vocab.begin())] >= 0) {
      if (err) *err = "--start-classes: '" + name + "' is not a class of the training streams, or is named twice";
      return false;
    }
    out[static_cast<std::size_t>(it - vocab.begin())] = component;
    if (end >= spec.size()) break;
    if (spec[end] == ',') ++component;
    start = end + 1;
  }
  return true;
}

}  // namespace

bool learn_auto(const LearnAutoOptions& o, LearnAutoReport& rep, std::string* err) {
  rep = LearnAutoReport{};
  const bool mfa = o.method == "mfa";
  if (o.method != "gmm" && !mfa) {
    if (err) *err = "--method " + o.method + ": gmm (thesis chapter 3) or mfa (chapter 4)";
    return false;
  }
  if (o.em.gate == EmConfig::Gate::Discriminative && (mfa || o.em.supervision != Supervision::Slip)) {
    if (err) *err = "--gate discriminative: with --method gmm and --supervision slip only";
    return false;
  }
  if (o.train_streams.empty()) {
    if (err) *err = "no training streams";
    return false;
  }
  if (!app::make_dirs(o.out_dir)) {
    if (err) *err = "cannot create " + o.out_dir;
    return false;
  }
  std::vector<std::string> vocab;
  std::vector<AutoExample> train, test;
  for (const std::string& s : o.train_streams) {
    if (!collect_auto_examples(s, o.examples, vocab, train, err)) return false;
  }
  for (const std::string& s : o.test_streams) {
    if (!collect_auto_examples(s, o.examples, vocab, test, err)) return false;
  }
  rep.train_examples = train.size();
  rep.test_examples = test.size();
  const std::size_t need = static_cast<std::size_t>(o.em.min_examples_per_component) *
                           static_cast<std::size_t>(std::max(1, o.em.components));
  if (train.size() < std::max<std::size_t>(need, 10)) {
    if (err) *err = std::to_string(train.size()) + " training examples (steps seen from afar): too few for " +
                    std::to_string(o.em.components) + " components";
    return false;
  }
  stream::StreamData first;
  float focal = 400.0f;
  if (stream::read_stream(o.train_streams.front(), first) && first.has_calibration) {
    focal = static_cast<float>(first.calibration.K1[0]);
  }
  std::vector<std::uint8_t> dict;
  if (!train_dictionary(train, o, focal, dict, err)) return false;
  terrain_tools::GroundClassifier gc;
  if (!gc.load(dict, err)) return false;
  if (!compute_features(gc.classifier, train, err) || !compute_features(gc.classifier, test, err)) return false;

  // The reduced features (3 principal components + mean colour, standardised): the chapter-3
  // model's input and, for every method, the baselines' (k-NN, LWPR) on the same examples.
  auto reduced = std::make_unique<auto_terrain::AutoTerrainModel>();
  fit_projection(train, o, *reduced);
  const EmData rtrain = make_data(train, *reduced), rtest = make_data(test, *reduced);
  if (!write_examples_csv(rtrain, rtest, o.out_dir + "/examples.csv")) {
    if (err) *err = "cannot write " + o.out_dir + "/examples.csv";
    return false;
  }
  auto model = std::make_unique<auto_terrain::AutoTerrainModel>();
  if (mfa) {
    if (!fit_factor_input(train, o, *model, err)) return false;
  } else {
    *model = *reduced;
  }
  const EmData dtrain = mfa ? make_data(train, *model) : rtrain;
  const EmData dtest = mfa ? make_data(test, *model) : rtest;
  EmConfig em = o.em;
  if (!o.start_classes.empty() && !parse_start_classes(o.start_classes, vocab, em.start_classes, err)) return false;
  if (!(mfa ? fit_mfa(dtrain, em, rep.fit) : fit_em(dtrain, em, rep.fit))) {
    if (err) *err = rep.fit.error;
    return false;
  }
  if (!(mfa ? to_flight_factors(rep.fit, *model, err) : to_flight_components(rep.fit, *model, err))) return false;
  std::vector<std::string> names;
  for (std::size_t j = 0; j < rep.fit.components.size(); ++j) {
    if (o.em.supervision == Supervision::Labels) {
      names.push_back(vocab[static_cast<std::size_t>(rep.fit.label_classes[j])]);
    } else {
      names.push_back("auto-" + std::to_string(j));
    }
  }
  std::vector<std::uint8_t> bytes(auto_terrain::auto_model_bytes(*model));
  if (auto_terrain::encode_auto_model(*model, bytes.data(), bytes.size()) != bytes.size() ||
      !terrain_tools::write_file(o.out_dir + "/auto_terrain.model", bytes)) {
    if (err) *err = "cannot encode or write " + o.out_dir + "/auto_terrain.model";
    return false;
  }
  if (!write_terrain_model(dict, train, rep.fit, names, o.out_dir + "/terrain.model", err)) return false;

  // Held-out examples: vision-only prediction Σ_j P(j|x) f(y; θ_j) with the flight model's functions.
  std::vector<double> ex_err, ex_pred(test.size(), std::numeric_limits<double>::quiet_NaN());
  const auto_terrain::AutoSlipModel slip_model(*model);
  for (std::size_t i = 0; i < test.size(); ++i) {
    double x[auto_terrain::kMaxAutoInputDims];
    for (int r = 0; r < model->dims; ++r) x[r] = dtest.x(static_cast<Eigen::Index>(i), r);
    ClassDistribution p;
    if (!auto_terrain::vision_posterior(*model, x, p)) continue;
    // As the flight's soft mixture: components without an answer (outside their slopes) drop out,
    // the rest renormalised; unknown below half the probability mass (not scored).
    double mean = 0, mass = 0;
    for (int j = 0; j < model->components; ++j) {
      double s = 0, sd = 0;
      if (!slip_model.predict(j, SlipAxis::X, test[i].pitch_deg / kDeg, 0.0, s, sd)) continue;
      mean += p.p[j] * s;
      mass += p.p[j];
    }
    if (mass < 0.5) continue;
    ex_pred[i] = mean / mass;
    ex_err.push_back(mean / mass - test[i].slip_x_pct);
  }
  rep.example_slip_x_rmse_pct = rmse(ex_err);
  if (!write_example_predictions(test, ex_pred, o.out_dir + "/example_predictions.csv")) {
    if (err) *err = "cannot write " + o.out_dir + "/example_predictions.csv";
    return false;
  }
  std::size_t lwpr_answers = 0;
  if (!test.empty()) {
    rep.knn3_slip_x_rmse_pct = knn3_rmse(rtrain, rtest);
    rep.lwpr_slip_x_rmse_pct = lwpr_rmse(rtrain, rtest, lwpr_answers);
  }
  const int classes = static_cast<int>(vocab.size());
  rep.train_terrain_agreement = matched_accuracy(vision_assignment(*model, dtrain), model->components, dtrain.label, classes);
  std::vector<int> match;
  if (!test.empty()) {
    rep.terrain_agreement = matched_accuracy(vision_assignment(*model, dtest), model->components, dtest.label, classes, &match);
  }

  // Held-out streams through the flight topology, model frozen.
  double sse = 0, driven_sse = 0;
  std::string per_stream = "{";
  if (o.replay_test) {
    for (const std::string& s : o.test_streams) {
      replay::ReplayOptions ro;
      ro.stream_dir = s;
      ro.out_dir = o.out_dir + "/replay-" + base_name(s);
      ro.models_dir = o.out_dir;
      ro.learn = false;
      ro.figures = false;
      ro.progress = false;
      ro.pose_source = o.replay_pose_source;
      if (!app::make_dirs(ro.out_dir)) {
        if (err) *err = "cannot create " + ro.out_dir;
        return false;
      }
      replay::ReplaySummary sum;
      std::string rerr;
      if (replay::run_replay(ro, &sum, &rerr) != 0) {
        if (err) *err = "replay of " + s + ": " + rerr;
        return false;
      }
      // Through the JSON writer: a stream with no scored pair has a NaN RMSE, which must be null.
      ground::JsonObject sj;
      sj.add("slip_x_rmse_pct", sum.slip_x_rmse_pct).add("slip_pairs", static_cast<std::uint64_t>(sum.slip_pairs));
      if (sum.driven_slip_pairs > 0) sj.add("slip_x_rmse_driven_heading_pct", sum.driven_slip_x_rmse_pct);
      else sj.add_null("slip_x_rmse_driven_heading_pct");
      sj.add("driven_slip_pairs", static_cast<std::uint64_t>(sum.driven_slip_pairs));
      if (sum.driven_slip_pairs > 0) {
        driven_sse += sum.driven_slip_x_rmse_pct * sum.driven_slip_x_rmse_pct * static_cast<double>(sum.driven_slip_pairs);
        rep.driven_slip_pairs += sum.driven_slip_pairs;
      }
      per_stream += (per_stream.size() > 1 ? ", " : "") + ground::json_string(base_name(s)) + ": " + sj.str(0);
      if (sum.slip_pairs > 0) {
        sse += sum.slip_x_rmse_pct * sum.slip_x_rmse_pct * static_cast<double>(sum.slip_pairs);
        rep.slip_pairs += sum.slip_pairs;
      }
    }
    if (rep.slip_pairs > 0) rep.slip_x_rmse_pct = std::sqrt(sse / static_cast<double>(rep.slip_pairs));
    if (rep.driven_slip_pairs > 0) {
      rep.driven_slip_x_rmse_pct = std::sqrt(driven_sse / static_cast<double>(rep.driven_slip_pairs));
    }
  }
  per_stream += "}";

  ground::JsonObject j;
  j.add("supervision", supervision_name(o.em.supervision))
      .add("method", o.method)
      .add("components", static_cast<int>(rep.fit.components.size()))
      .add("components_requested", o.em.components);
  if (rep.slip_x_rmse_pct >= 0) j.add("slip_x_rmse_pct", rep.slip_x_rmse_pct);
  else j.add_null("slip_x_rmse_pct");
  j.add("slip_pairs", rep.slip_pairs).add_raw("slip_x_rmse_pct_by_stream", per_stream);
  if (rep.driven_slip_x_rmse_pct >= 0) j.add("slip_x_rmse_driven_heading_pct", rep.driven_slip_x_rmse_pct);
  else j.add_null("slip_x_rmse_driven_heading_pct");
  j.add("driven_slip_pairs", rep.driven_slip_pairs);
  if (rep.terrain_agreement >= 0) j.add("terrain_agreement", rep.terrain_agreement);
  else j.add_null("terrain_agreement");
  j.add("train_terrain_agreement", rep.train_terrain_agreement)
      .add("log_likelihood", rep.fit.log_likelihood)
      .add("vision_log_likelihood", rep.fit.vision_log_likelihood)
      .add("predictive_log_likelihood", rep.fit.predictive_log_likelihood)
      .add("iterations", rep.fit.iterations)
      .add("converged", rep.fit.converged)
      .add("restarts", rep.fit.restarts_run)
      .add("winning_restart", rep.fit.winner)
      .add("residual_starts", o.em.residual_starts)
      .add("select", o.em.select == EmConfig::Select::Joint             ? "joint"
                     : o.em.select == EmConfig::Select::CrossValidated ? "cv"
                                                                       : "predictive")
      .add("cv_folds", o.em.cv_folds)
      .add("gate", o.em.gate == EmConfig::Gate::Discriminative ? "discriminative" : "generative");
  if (o.em.gate == EmConfig::Gate::Discriminative) {
    j.add("gate_prior", o.em.gate_prior)
        .add("gate_generative_start", o.em.gate_generative_start)
        .add("objective_decreases", rep.fit.objective_decreases)
        .add("expert_updates_refused", rep.fit.expert_updates_refused)
        .add("gate_newton_steps", rep.fit.gate_newton_steps)
        .add("components_dropped", rep.fit.components_dropped);
  }
  j
      .add("start_classes", o.start_classes)
      .add_raw("restart_log_likelihoods", json_number_array(rep.fit.restart_log_likelihoods))
      .add_raw("restart_predictive_log_likelihoods", json_number_array(rep.fit.restart_predictive_log_likelihoods))
      .add_raw("restart_cv_log_likelihoods", json_number_array(rep.fit.restart_cv_log_likelihoods))
      .add("components_reseeded", rep.fit.reseeded)
      .add("seed", static_cast<std::uint64_t>(o.em.seed))
      .add("train_examples", static_cast<std::uint64_t>(train.size()))
      .add("test_examples", static_cast<std::uint64_t>(test.size()));
  if (rep.example_slip_x_rmse_pct >= 0) j.add("example_slip_x_rmse_pct", rep.example_slip_x_rmse_pct);
  j.add("example_predictions", static_cast<std::uint64_t>(ex_err.size()));  // the rest: no answer (k-NN answers all)
  if (rep.knn3_slip_x_rmse_pct >= 0) j.add("knn3_example_slip_x_rmse_pct", rep.knn3_slip_x_rmse_pct);
  if (rep.lwpr_slip_x_rmse_pct >= 0) j.add("lwpr_example_slip_x_rmse_pct", rep.lwpr_slip_x_rmse_pct);
  j.add("lwpr_example_answers", static_cast<std::uint64_t>(lwpr_answers));
  j.add("feature_dims", model->dims);
  if (mfa) j.add("latent_dims", model->latent_dims).add("psi_floor", o.em.psi_floor);
  std::string comps = "[";
  for (std::size_t c = 0; c < rep.fit.components.size(); ++c) {
    const EmComponent& e = rep.fit.components[c];
    ground::JsonObject cj;
    cj.add("name", names[c]).add("weight", e.weight).add("sigma_pct", e.sigma_pct).add("pitch_lo_deg", e.pitch_lo_deg)
        .add("pitch_hi_deg", e.pitch_hi_deg)
        .add_raw("theta", json_number_array(std::vector<double>(e.theta, e.theta + auto_terrain::kSlipBasis)));
    cj.add("slip_at_0deg_pct", auto_terrain::component_slip(model->c[c], 0.0))
        .add("slip_at_10deg_pct", auto_terrain::component_slip(model->c[c], 10.0));
    if (c < match.size() && match[c] >= 0) cj.add("matched_true_class", vocab[static_cast<std::size_t>(match[c])]);
    comps += (c ? ", " : "") + cj.str(0);
  }
  j.add_raw("component_models", comps + "]");
  std::string vj = "[";
  for (std::size_t v = 0; v < vocab.size(); ++v) vj += (v ? ", " : "") + ground::json_string(vocab[v]);
  j.add_raw("true_classes", vj + "]");
  const std::string text = j.str() + "\n";
  std::FILE* f = std::fopen((o.out_dir + "/metrics.json").c_str(), "w");
  if (f == nullptr || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0) {
    if (err) *err = "cannot write " + o.out_dir + "/metrics.json";
    return false;
  }
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%s/%s K=%zu: %zu train / %zu test examples, LL %.2f after %d iterations (%s), held-out slip X RMSE "
                "%.2f %% over %llu replay predictions (examples %.2f %%), terrain agreement %.3f",
                supervision_name(o.em.supervision), o.method.c_str(), rep.fit.components.size(), train.size(), test.size(),
                rep.fit.log_likelihood, rep.fit.iterations, rep.fit.converged ? "converged" : "not converged",
                rep.slip_x_rmse_pct, static_cast<unsigned long long>(rep.slip_pairs), rep.example_slip_x_rmse_pct,
                rep.terrain_agreement);
  rep.summary = buf;
  return true;
}

}  // namespace slipnav::auto_learn
