#include "sim_io/terrain_tools/TerrainCascadeTraining.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace slipnav::terrain_tools {
namespace {

using terrain::CascadeMeta;
using terrain::CascadeStage;
using terrain::kMaxCheapStages;

void set_err(std::string* err, const std::string& msg) {
  if (err != nullptr) *err = msg;
}

constexpr std::uint32_t kStageBlocks[kMaxCheapStages] = {
    terrain::kBlockMean, terrain::kBlockMean | terrain::kBlockHist, terrain::kAllCheapBlocks};

// Cheap features of every patch for the last stage's blocks (the earlier stages' are prefixes in
// block order only when they are; so each stage's vector is taken separately).
struct FeatureTable {
  std::vector<float> x;  // n x len
  std::int32_t len = 0;
};

bool cheap_table(const std::vector<const TrainPatch*>& ps, std::uint32_t blocks, std::uint32_t channels,
                 FeatureTable& t, std::string* err) {
  t.len = terrain::cheap_length(blocks, channels);
  t.x.assign(ps.size() * static_cast<std::size_t>(t.len), 0.0f);
  std::vector<std::uint8_t> plane;
  terrain::CheapFeatures f;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const cv::Mat& m = ps[i]->image;
    const std::size_t need = static_cast<std::size_t>(m.cols + 4) * static_cast<std::size_t>(m.rows + 4);
    if (plane.size() < need) plane.resize(need);
    f.attach(plane.data(), static_cast<std::int32_t>(plane.size()));
    if (f.begin(mat_view(m), channels) != Status::Ok) {
      set_err(err, "cascade: a patch the cheap features refuse (gray data for a colour model?)");
      return false;
    }
    const std::int32_t n = f.compute(blocks);
    std::copy(f.vector(), f.vector() + n, t.x.begin() + static_cast<std::ptrdiff_t>(i) * t.len);
  }
  return true;
}

// Softmax regression on standardised features: fills mean, inv_scale, weight, bias of the stage.
void fit_softmax(const FeatureTable& t, const std::vector<std::int32_t>& y, std::int32_t classes,
                 const CascadeTrainConfig& cc, CascadeStage& st) {
  const std::size_t n = y.size();
  const std::int32_t d = t.len;
  for (std::int32_t j = 0; j < d; ++j) {
    double s = 0.0, s2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = t.x[i * static_cast<std::size_t>(d) + static_cast<std::size_t>(j)];
      s += v;
      s2 += v * v;
    }
    const double mean = s / static_cast<double>(n);
    const double sd = std::sqrt(std::max(0.0, s2 / static_cast<double>(n) - mean * mean));
    st.mean[j] = static_cast<float>(mean);
    st.inv_scale[j] = static_cast<float>(1.0 / std::max(sd, 1e-4));
  }
  std::vector<double> z(n * static_cast<std::size_t>(d));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::int32_t j = 0; j < d; ++j) {
      const std::size_t k = i * static_cast<std::size_t>(d) + static_cast<std::size_t>(j);
      z[k] = (t.x[k] - st.mean[j]) * st.inv_scale[j];
    }
  }
  const std::size_t wn = static_cast<std::size_t>(classes) * static_cast<std::size_t>(d + 1);  // weights + bias
  std::vector<double> w(wn, 0.0), v(wn, 0.0), g(wn, 0.0), p(static_cast<std::size_t>(classes));
  const double lr = 0.5, momentum = 0.9;
  for (std::int32_t it = 0; it < cc.softmax_iterations; ++it) {
    std::fill(g.begin(), g.end(), 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const double* zi = &z[i * static_cast<std::size_t>(d)];
      double zmax = -1e300;
      for (std::int32_t c = 0; c < classes; ++c) {
        const double* wc = &w[static_cast<std::size_t>(c) * static_cast<std::size_t>(d + 1)];
        double a = wc[d];
        for (std::int32_t j = 0; j < d; ++j) a += wc[j] * zi[j];
        p[static_cast<std::size_t>(c)] = a;
        zmax = std::max(zmax, a);
      }
      double sum = 0.0;
      for (double& q : p) sum += (q = std::exp(q - zmax));
      for (std::int32_t c = 0; c < classes; ++c) {
        const double e = p[static_cast<std::size_t>(c)] / sum - (y[i] == c ? 1.0 : 0.0);
        double* gc = &g[static_cast<std::size_t>(c) * static_cast<std::size_t>(d + 1)];
        for (std::int32_t j = 0; j < d; ++j) gc[j] += e * zi[j];
        gc[d] += e;
      }
    }
    for (std::size_t k = 0; k < wn; ++k) {
      const bool is_bias = (k % static_cast<std::size_t>(d + 1)) == static_cast<std::size_t>(d);
      const double grad = g[k] / static_cast<double>(n) + (is_bias ? 0.0 : cc.softmax_l2 * w[k]);
      v[k] = momentum * v[k] - lr * grad;
      w[k] += v[k];
    }
  }
  for (std::int32_t c = 0; c < classes; ++c) {
    const double* wc = &w[static_cast<std::size_t>(c) * static_cast<std::size_t>(d + 1)];
    for (std::int32_t j = 0; j < d; ++j) st.weight[c * d + j] = static_cast<float>(wc[j]);
    st.bias[c] = static_cast<float>(wc[d]);
  }
}

// What each stage says about one validation patch.
struct ValRow {
  std::int32_t truth = 0;
  std::int32_t pred[kMaxCheapStages + 1] = {};
  float risk[kMaxCheapStages] = {};
  float cost[kMaxCheapStages + 1] = {};  // units of that stage alone
};

struct Choice {
  float t[kMaxCheapStages] = {};
  std::int64_t errors = 0;
  double cost = 0.0;
  std::int64_t exits[kMaxCheapStages + 1] = {};
};

Choice score(const std::vector<ValRow>& rows, std::int32_t stages, const float* t) {
  Choice ch;
  for (std::int32_t s = 0; s < stages; ++s) ch.t[s] = t[s];
  for (const ValRow& r : rows) {
    std::int32_t s = 0;
    double cost = r.cost[0];
    while (s < stages && !(r.risk[s] < t[s])) {
      ++s;
      cost += r.cost[s];
    }
    const std::int32_t pred = r.pred[s < stages ? s : stages];
    ++ch.exits[s];
    ch.errors += pred != r.truth ? 1 : 0;
    ch.cost += cost;
  }
  ch.cost /= static_cast<double>(rows.size());
  return ch;
}

// Grid search over the thresholds (0 = never leave, then 0.01 .. 0.66 in steps of 0.015).
Choice search(const std::vector<ValRow>& rows, std::int32_t stages, double limit) {
  std::vector<float> grid = {0.0f};
  for (int k = 1; k <= 44; ++k) grid.push_back(0.015f * static_cast<float>(k) - 0.005f);
  Choice best;
  bool have = false;
  const std::size_t g = grid.size();
  const std::size_t combos = stages == 1 ? g : (stages == 2 ? g * g : g * g * g);
  for (std::size_t k = 0; k < combos; ++k) {
    float t[kMaxCheapStages] = {grid[k % g], grid[(k / g) % g], grid[(k / g / g) % g]};
    const Choice c = score(rows, stages, t);
    if (c.cost > limit) continue;
    if (!have || c.errors < best.errors || (c.errors == best.errors && c.cost < best.cost)) {
      best = c;
      have = true;
    }
  }
  if (!have) {  // even leaving everything at stage 0 is over the limit: the cheapest there is
    float t[kMaxCheapStages] = {1.0f, 1.0f, 1.0f};
    best = score(rows, stages, t);
  }
  return best;
}

}  // namespace

std::uint32_t cascade_channels(const terrain::FeatureConfig& f) {
  return (f.channels == 3 || f.colour != 0) ? 3u : 1u;
}

std::vector<std::uint8_t> train_cascade(const std::vector<TrainPatch>& patches, const TrainConfig& cfg,
                                        const CascadeTrainConfig& cc, std::string* err,
                                        CascadeTrainReport* report) {
  CascadeTrainReport rep;
  if (cc.stages < 1 || cc.stages > kMaxCheapStages) {
    set_err(err, "cascade: 1 to 3 cheap stages");
    return {};
  }
  SplitConfig val_split;
  val_split.split = Split::Test;
  val_split.test_fraction = cc.validation_fraction;
  val_split.seed = cc.validation_seed;
  std::vector<TrainPatch> fit;
  std::vector<const TrainPatch*> val;
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const std::string key = patches[i].group.empty() ? std::to_string(i) : patches[i].group;
    if (in_split(key, val_split)) {
      val.push_back(&patches[i]);
    } else {
      fit.push_back(patches[i]);
    }
  }
  if (fit.empty() || val.empty()) {  // few groups, all hashed to one side: every k-th group validates
    fit.clear();
    val.clear();
    const double f = cc.validation_fraction > 0.0 ? cc.validation_fraction : 0.25;
    const std::size_t every = static_cast<std::size_t>(std::max(2.0, std::round(1.0 / f)));
    std::vector<std::string> keys(patches.size()), groups;  // groups in order of first appearance
    for (std::size_t i = 0; i < patches.size(); ++i) {
      keys[i] = patches[i].group.empty() ? std::to_string(i) : patches[i].group;
      if (std::find(groups.begin(), groups.end(), keys[i]) == groups.end()) groups.push_back(keys[i]);
    }
    for (std::size_t i = 0; i < patches.size(); ++i) {
      const auto gi = static_cast<std::size_t>(std::find(groups.begin(), groups.end(), keys[i]) - groups.begin());
      // The last of each run of `every` groups validates; with fewer groups than that, the last one.
      const bool v = groups.size() < every ? gi + 1 == groups.size() : gi % every == every - 1;
      if (v) {
        val.push_back(&patches[i]);
      } else {
        fit.push_back(patches[i]);
      }
    }
  }
  // A class whose every patch hashed into validation could not be trained at all (a short
  // traverse: "class 'gravel' has no patches"): its patches fit instead (they are not validated).
  for (std::size_t k = 0; k < val.size();) {
    const std::int32_t cls = val[k]->class_id;
    const bool fitted = std::any_of(fit.begin(), fit.end(), [cls](const TrainPatch& p) { return p.class_id == cls; });
    if (fitted) {
      ++k;
      continue;
    }
    for (std::size_t j = k; j < val.size();) {
      if (val[j]->class_id == cls) {
        fit.push_back(*val[j]);
        val.erase(val.begin() + static_cast<std::ptrdiff_t>(j));
      } else {
        ++j;
      }
    }
  }
  if (fit.empty() || val.empty()) {
    set_err(err, "cascade: the validation split left no fitting or no validation patches");
    return {};
  }
  rep.fit_patches = static_cast<std::int32_t>(fit.size());
  rep.validation_patches = static_cast<std::int32_t>(val.size());
  std::fprintf(stderr, "cascade: %zu fitting patches, %zu validation patches (by group)\n", fit.size(), val.size());
  const std::vector<std::uint8_t> texton = train_from_patches(fit, cfg, err, &rep.texton);
  if (texton.empty()) return {};
  GroundClassifier full;
  if (!full.load(texton, err)) return {};
  const std::int32_t classes = full.classifier.class_count();
  CascadeMeta meta;
  meta.channels = cascade_channels(full.classifier.meta().features);
  meta.class_count = classes;
  meta.stage_count = cc.stages;
  meta.final_cost_fixed_units = cc.final_cost_fixed;
  meta.final_cost_units_per_pixel = cc.final_cost_per_pixel;

  // Cheap stages: fitted on a deterministic subsample of the fitting patches.
  std::vector<const TrainPatch*> fit_ptr;
  const std::size_t step = std::max<std::size_t>(1, (fit.size() + cc.max_softmax_samples - 1) /
                                                        static_cast<std::size_t>(cc.max_softmax_samples));
  for (std::size_t i = 0; i < fit.size(); i += step) fit_ptr.push_back(&fit[i]);
  std::vector<std::int32_t> y;
  for (const TrainPatch* p : fit_ptr) y.push_back(p->class_id);
  for (std::int32_t s = 0; s < cc.stages; ++s) {
    CascadeStage& st = meta.stages[s];
    st.blocks = kStageBlocks[s];
    st.length = terrain::cheap_length(st.blocks, meta.channels);
    st.cost_fixed_units = cc.cost_fixed[s];
    st.cost_units_per_pixel = cc.cost_per_pixel[s];
    FeatureTable t;
    if (!cheap_table(fit_ptr, st.blocks, meta.channels, t, err)) return {};
    fit_softmax(t, y, classes, cc, st);
  }

  // Validation: every stage's answer and risk, and the texton model's answer.
  std::vector<ValRow> rows(val.size());
  FeatureTable tables[kMaxCheapStages];
  for (std::int32_t s = 0; s < cc.stages; ++s) {
    if (!cheap_table(val, meta.stages[s].blocks, meta.channels, tables[s], err)) return {};
  }
  std::int64_t right[kMaxCheapStages + 1] = {};
  for (std::size_t i = 0; i < val.size(); ++i) {
    const TrainPatch& p = *val[i];
    ValRow& r = rows[i];
    r.truth = p.class_id;
    const float pixels = static_cast<float>(p.image.cols * p.image.rows);
    for (std::int32_t s = 0; s < cc.stages; ++s) {
      ClassDistribution d;
      terrain::stage_distribution(meta.stages[s], classes, &tables[s].x[i * static_cast<std::size_t>(tables[s].len)], d);
      r.pred[s] = d.best;
      r.risk[s] = 1.0f - d.confidence;
      r.cost[s] = meta.stages[s].cost_fixed_units + meta.stages[s].cost_units_per_pixel * pixels;
      right[s] += d.best == r.truth ? 1 : 0;
    }
    ClassDistribution d;
    const std::int32_t band = std::isfinite(p.range_m) ? full.classifier.band_of(p.range_m) : 0;
    if (full.classifier.classify_band(mat_view(p.image), band, d) != Status::Ok) d.best = -1;
    r.pred[cc.stages] = d.best;
    r.cost[cc.stages] = meta.final_cost_fixed_units + meta.final_cost_units_per_pixel * pixels;
    right[cc.stages] += d.best == r.truth ? 1 : 0;
  }
  const double nval = static_cast<double>(rows.size());
  for (std::int32_t s = 0; s <= cc.stages; ++s) {  // each stage alone (the texton stage: the full classifier)
    rep.stage_accuracy[s] = static_cast<double>(right[s]) / nval;
    double c = 0.0;
    for (const ValRow& r : rows) {
      for (std::int32_t q = (s == cc.stages ? s : 0); q <= s; ++q) c += r.cost[q];
    }
    rep.stage_cost[s] = c / nval;
  }
  rep.cost_limit = cc.cost_limit_units > 0.0 ? cc.cost_limit_units : cc.limit_fraction * rep.stage_cost[cc.stages];
  const Choice best = search(rows, cc.stages, rep.cost_limit);
  for (std::int32_t s = 0; s < cc.stages; ++s) {
    meta.stages[s].threshold = best.t[s];
    rep.thresholds[s] = best.t[s];
  }
  rep.cascade_accuracy = 1.0 - static_cast<double>(best.errors) / nval;
  rep.cascade_cost = best.cost;
  for (std::int32_t s = 0; s <= cc.stages; ++s) rep.exit_fraction[s] = static_cast<double>(best.exits[s]) / nval;

  std::vector<std::uint8_t> out(terrain::cascade_file_bytes(meta, texton.size()));
  if (terrain::serialise_cascade(meta, texton.data(), texton.size(), out.data(), out.size()) != out.size()) {
    set_err(err, "cascade: serialisation failed");
    return {};
  }
  rep.model_bytes = out.size();
  if (report != nullptr) *report = rep;
  return out;
}

bool GroundCascade::load(const std::vector<std::uint8_t>& bytes, std::string* err, int max_patch_side) {
  terrain::CascadeMeta meta;
  const std::uint8_t* texton = nullptr;
  std::size_t texton_bytes = 0;
  char why[256] = {};
  if (terrain::parse_cascade(bytes.data(), bytes.size(), meta, &texton, &texton_bytes, why, sizeof why) != Status::Ok) {
    set_err(err, why);
    return false;
  }
  terrain::ModelMeta tm;
  if (terrain::parse_model(texton, texton_bytes, tm, nullptr, nullptr, nullptr, why, sizeof why) != Status::Ok) {
    set_err(err, why);
    return false;
  }
  const terrain::TerrainCapacities caps = ground_capacities(tm, max_patch_side);
  const std::size_t plane = static_cast<std::size_t>(max_patch_side + 4) * static_cast<std::size_t>(max_patch_side + 4);
  return init_ground(arena, terrain::TerrainClassifier::arena_bytes(caps, tm) + plane + 128, err,
                     [&](char* why_out, std::size_t n) {
                       return classifier.init(arena, caps, bytes.data(), bytes.size(), why_out, n);
                     });
}

}  // namespace slipnav::terrain_tools
