#include "sim_io/replay/Replay.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <map>
#include <memory>
#include <vector>

#include "components/auto_terrain/AutoTerrain.hpp"
#include "components/flight/FlightSystem.hpp"
#include "components/map/SlopeScoring.hpp"
#include "components/terrain/TerrainClassifier.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/app/Version.hpp"
#include "sim_io/flight_setup/FlightSetup.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/replay/Evaluation.hpp"
#include "sim_io/replay/ReplayFigures.hpp"
#include "sim_io/replay/Truth.hpp"
#include "sim_io/stream/StreamPlayer.hpp"

namespace slipnav::replay {

namespace {

constexpr std::int64_t kTickNs = 10000000;
constexpr std::size_t kSlots = 4;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

bool file_exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

class Sink final : public stream::ReplaySink {
 public:
  explicit Sink(FlightSystem& sys) : sys_(sys) {}
  void on_can_frame(const CanFrame&) override {}  // CAN goes through the StreamCanBus backend
  void on_stereo(stream::StereoSlot& slot) override {
    (void)sys_.on_stereo_pair(slot.stamp_ns, slot.left, slot.right);  // refusals are counted there
    slot.state = stream::StereoSlot::State::Free;
  }

 private:
  FlightSystem& sys_;
};

std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

void progress(double done_s, double total_s, bool final_line) {
  const int width = 40;
  const double f = total_s > 0 ? std::min(1.0, done_s / total_s) : 1.0;
  const int filled = static_cast<int>(f * width);
  std::fprintf(stdout, "\r  replay [");
  for (int i = 0; i < width; ++i) std::fputc(i < filled ? '#' : '.', stdout);
  std::fprintf(stdout, "] %3d%%  %.1f / %.1f s", static_cast<int>(f * 100.0), done_s, total_s);
  if (final_line) std::fputc('\n', stdout);
  std::fflush(stdout);
}

// The truth step ending at stamp (the simulator's steps end at the stereo frames), or nullptr.
const TruthStep* truth_step_at(const std::vector<TruthStep>& steps, std::int64_t end_ns) {
  auto it = std::lower_bound(steps.begin(), steps.end(), end_ns,
                             [](const TruthStep& s, std::int64_t t) { return s.end_ns < t; });
  if (it == steps.end() || it->end_ns != end_ns) return nullptr;
  return &*it;
}

// Linear position between the bracketing poses (for scoring the estimate's end point).
bool interpolate_truth(const std::vector<Pose3>& poses, std::int64_t stamp_ns, Pose3& out) {
  auto it = std::lower_bound(poses.begin(), poses.end(), stamp_ns,
                             [](const Pose3& p, std::int64_t t) { return p.stamp_ns < t; });
  if (it == poses.end()) return false;
  if (it == poses.begin() || it->stamp_ns == stamp_ns) {
    out = *it;
    return it->stamp_ns == stamp_ns;
  }
  const Pose3& a = *(it - 1);
  const double f = static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(it->stamp_ns - a.stamp_ns);
  out = a;
  out.t = a.t + f * (it->t - a.t);
  return true;
}


// Every file a replay writes into OUT goes first, so a re-run over an existing folder (for
// example one with figures, replayed now with --no-figures) leaves nothing stale behind.
bool clear_outputs(const std::string& out_dir, std::string& why) {
  const char* const kOutputs[] = {"events.log",    "telemetry.csv",     "slip_predictions.csv",
                                  "measured_steps.csv", "summary.json", "slip_map.png",
                                  "terrain_overlay.png", "slip_vs_truth.png", "disparity_last_frame.png",
                                  "error_by_range.png"};
  for (const char* name : kOutputs) {
    const std::string p = out_dir + "/" + name;
    if (std::remove(p.c_str()) != 0 && errno != ENOENT) {
      why = "cannot clear " + p + " from an earlier run";
      return false;
    }
  }
  return true;
}

// The models a replay flies: the terrain model (texton or cascade), and when MODELS holds one, the
// terrain learned from automatic supervision (`slipnav learn-auto`), whose vision-only posterior
// over the texton features answers P(T|A) and whose per-component curves answer the slip.
struct ReplayModels {
  std::unique_ptr<setup::FlightTerrain> terrain = std::make_unique<setup::FlightTerrain>();
  std::unique_ptr<auto_terrain::AutoTerrainModel> auto_model = std::make_unique<auto_terrain::AutoTerrainModel>();
  std::unique_ptr<auto_terrain::AutoTerrainClassifier> auto_classifier;
  std::unique_ptr<auto_terrain::AutoSlipModel> auto_slip;
  PatchClassifier* flown = nullptr;
  std::string terrain_path;
};

bool load_terrain(const std::string& models_dir, ReplayModels& m, std::string& why) {
  m.terrain_path = models_dir + "/terrain.model";
  if (models_dir.empty() || !file_exists(m.terrain_path)) {
    why = "no terrain model at " + m.terrain_path + " (train one: slipnav train-sim-terrain)";
    return false;
  }
  if (!setup::load_flight_terrain(m.terrain_path, *m.terrain, why)) return false;
  m.flown = &m.terrain->flown();
  return true;
}

bool load_auto_terrain(const std::string& models_dir, ReplayModels& m, FlightConfig& fc, std::string& why) {
  const std::string auto_path = models_dir + "/auto_terrain.model";
  if (!file_exists(auto_path)) return true;
  std::vector<std::uint8_t> auto_buf(auto_terrain::kMaxAutoModelBytes);
  char auto_why[200] = {};
  if (auto_terrain::load_auto_model(auto_path.c_str(), auto_buf.data(), auto_buf.size(), *m.auto_model, auto_why,
                                    sizeof auto_why) != Status::Ok) {
    why = auto_path + ": " + auto_why;
    return false;
  }
  terrain::TerrainClassifier& classifier = m.terrain->texton();
  m.auto_classifier = std::make_unique<auto_terrain::AutoTerrainClassifier>(classifier, *m.auto_model);
  if (m.auto_classifier->check() != Status::Ok || m.auto_model->components != classifier.class_count()) {
    why = auto_path + ": does not match " + m.terrain_path + " (feature length or class count)";
    return false;
  }
  m.auto_slip = std::make_unique<auto_terrain::AutoSlipModel>(*m.auto_model);
  m.flown = m.auto_classifier.get();
  fc.slip_model = m.auto_slip.get();
  return true;
}

// Stereo slots: the I/O side decodes PNGs into them.
class StereoSlots {
 public:
  explicit StereoSlots(const FlightConfig& fc) : buffers_(2 * kSlots) {
    const std::size_t plane = static_cast<std::size_t>(fc.image_width) * static_cast<std::size_t>(fc.image_height) *
                              static_cast<std::size_t>(fc.image_channels);
    for (std::size_t i = 0; i < kSlots; ++i) {
      for (int k = 0; k < 2; ++k) {
        buffers_[2 * i + static_cast<std::size_t>(k)].assign(plane, 0);
        ImageU8& im = k == 0 ? slots_[i].left : slots_[i].right;
        im.data = buffers_[2 * i + static_cast<std::size_t>(k)].data();
        im.width = fc.image_width;
        im.height = fc.image_height;
        im.channels = fc.image_channels;
        im.stride = fc.image_width * fc.image_channels;
      }
    }
  }
  stream::StereoSlot* slots() { return slots_; }

 private:
  std::vector<std::vector<std::uint8_t>> buffers_;
  stream::StereoSlot slots_[kSlots];
};

// Geometry of the map against the truth height map, by range band (every 4th stereo frame).
class GeometryScore {
 public:
  explicit GeometryScore(const StreamTruth& truth, bool has_truth) {
    if (!has_truth || truth.height_m.empty()) return;
    grid_.z = truth.height_m.data();
    grid_.width = truth.cells_x;
    grid_.height = truth.cells_y;
    grid_.origin_x_m = truth.origin_x_m + 0.5 * truth.res_m;
    grid_.origin_y_m = truth.origin_y_m + 0.5 * truth.res_m;
    grid_.resolution_m = truth.res_m;
  }
  void after_tick(const FlightSystem& sys) {
    const std::uint64_t frames = sys.perception().frames_completed();
    if (grid_.z == nullptr || frames == scored_frame_ || frames % 4 != 0 || !sys.poses().has_pose() ||
        sys.map().slopes_pending() != 0) {
      return;
    }
    scored_frame_ = frames;
    const Pose3& rp = sys.poses().latest();
    const SlopeScore sc = score_slopes(sys.map(), grid_, rp.t.x(), rp.t.y(), rp.yaw_rad());
    for (int b = 0; b < kRangeBands; ++b) {
      slope_abs_sum_[b] += sc.band[b].mean_abs_pitch_deg * sc.band[b].known;
      slope_n_[b] += sc.band[b].known;
    }
    const ElevationMap& em = sys.map();
    for (std::int32_t c = 0; c < em.cell_count(); ++c) {
      if (!em.has_height(c)) continue;
      double cx = 0, cy = 0, tz = 0;
      em.cell_centre(c, cx, cy);
      if (!grid_.at(cx, cy, tz)) continue;
      const int b = range_band(static_cast<float>(std::hypot(cx - rp.t.x(), cy - rp.t.y())));
      height_abs_sum_[b] += std::fabs(em.cell(c).mean_z - tz);
      ++height_n_[b];
    }
  }
  void add_to(ground::JsonObject& j) const {
    ground::JsonObject slope_err, height_err;
    for (int b = 0; b < kRangeBands; ++b) {
      add_mean(slope_err, band_name(b), slope_abs_sum_[b], slope_n_[b]);
      add_mean(height_err, band_name(b), height_abs_sum_[b], height_n_[b]);
    }
    j.add_raw("slope_pitch_abs_error_deg_by_range", slope_err.str(0));
    j.add_raw("height_abs_error_m_by_range", height_err.str(0));
  }

 private:
  static void add_mean(ground::JsonObject& j, const char* key, double sum, std::uint64_t n) {
    if (n > 0) {
      j.add(key, sum / static_cast<double>(n));
    } else {
      j.add_null(key);
    }
  }
  TruthHeightGrid grid_;
  double slope_abs_sum_[kRangeBands] = {}, height_abs_sum_[kRangeBands] = {};
  std::uint64_t slope_n_[kRangeBands] = {}, height_n_[kRangeBands] = {};
  std::uint64_t scored_frame_ = 0;
};

// The flight record in the evaluation's units (degrees), truth columns filled later by score().
PredictionRecord to_scored_record(const slipnav::PredictionRecord& r) {
  PredictionRecord e;
  e.stamp_ns = r.stamp_ns;
  e.cell_x_m = r.cell_x_m;
  e.cell_y_m = r.cell_y_m;
  e.range_m = r.range_m;
  for (int c = 0; c < kMaxTerrainClasses; ++c) e.p[static_cast<std::size_t>(c)] = r.p[c];
  e.class_count = r.class_count;
  e.best_class = r.best_class;
  e.pitch_deg = r.pitch_rad * kRadToDeg;
  e.roll_deg = r.roll_rad * kRadToDeg;
  e.gradient_x = r.gradient_x;
  e.gradient_y = r.gradient_y;
  e.slip_x_pct = r.slip_x_pct;
  e.slip_yaw_pct = r.slip_yaw_pct;
  e.sigma_x_pct = r.sigma_x_pct;
  e.known = r.known;
  return e;
}

// What the flight loop collects on the ground side, from the record channels.
struct ReplayOutputs {
  std::vector<PredictionRecord> records;
  std::vector<MeasuredStep> measured;
  std::vector<Pose3> path;
  std::uint64_t heap_after_init = 0;
};

struct LoopContext {
  const ReplayOptions& opt;
  const stream::StreamData& data;
  stream::StreamPlayer& player;
  FlightSystem& sys;
  SimClock& clock;
  StereoSlots& slots;
  GeometryScore& geometry;
  ground::TelemetryCsv& telemetry_csv;
  std::FILE* events_file;
  std::int64_t t0, t_end;
};

void collect_outputs(setup::OutputDrain& drain, FlightSystem& sys, ReplayOutputs& out) {
  (void)drain.drain(sys);  // every tick: the buffers hold a full channel
  for (const slipnav::PredictionRecord& r : drain.records()) out.records.push_back(to_scored_record(r));
  out.measured.insert(out.measured.end(), drain.steps().begin(), drain.steps().end());
  drain.clear();
  if (sys.scheduler().ticks() % 10 == 0 && sys.poses().has_pose()) out.path.push_back(sys.poses().latest());
}

// The flight loop: I/O side disarmed (decode due images, hand over due poses), flight side armed
// (deliveries and the tick), ground side disarmed (outputs, figures' inputs, telemetry, events).
void fly(const LoopContext& c, ReplayOutputs& out) {
  stream::ReplayPacer pacer(c.opt.rate, c.player.start_ns());
  Sink sink(c.sys);
  std::size_t pose_cursor = c.opt.pose_source == PoseSourceMode::Stream ? 0 : c.data.poses.size();
  const bool show_progress = c.opt.progress && isatty(STDOUT_FILENO) != 0;
  const double total_s = static_cast<double>(c.t_end - c.t0) * 1e-9;
  int last_pct = -1;
  heap::reset_counts_for_tests();
  const std::uint64_t heap_before = heap::armed_allocations_total();
  setup::OutputDrain drain(SlipPredictionStage::kRecordQueue, SlipLearning::kOutput);
  while (c.sys.scheduler().next_tick_ns() <= c.t_end) {
    const std::int64_t t = c.sys.scheduler().next_tick_ns();
    (void)c.player.prefetch(t, c.slots.slots(), kSlots);
    while (pose_cursor < c.data.poses.size() && c.data.poses[pose_cursor].stamp_ns <= t) {
      if (!c.sys.pose_input().push(c.data.poses[pose_cursor])) break;  // queue full: the rest next tick
      ++pose_cursor;
    }
    pacer.pace(t);
    heap::arm_this_thread();
    (void)c.player.deliver(t, sink, c.slots.slots(), kSlots);
    c.sys.scheduler().run_next_tick();
    heap::disarm_this_thread();
    collect_outputs(drain, c.sys, out);
    c.geometry.after_tick(c.sys);
    if (c.sys.scheduler().ticks() % 100 == 0) c.telemetry_csv.snapshot(c.sys.telemetry(), c.clock.now_ns());
    ground::drain_events(c.sys.events(), c.sys.topology(), c.events_file);
    if (show_progress) {
      const double done = static_cast<double>(t - c.t0) * 1e-9;
      const int pct = static_cast<int>(100.0 * done / std::max(total_s, 1e-9));
      if (pct != last_pct) {
        progress(done, total_s, false);
        last_pct = pct;
      }
    }
  }
  if (show_progress) progress(total_s, total_s, true);
  out.heap_after_init = heap::armed_allocations_total() - heap_before;
}

bool write_text(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  return std::fclose(f) == 0 && wrote;
}

std::string predictions_csv(const std::vector<PredictionRecord>& records, const terrain::TerrainClassifier& classifier) {
  std::string csv = setup::prediction_csv_header(classifier) +
                    ",true_class,true_slip_x_pct,true_slip_yaw_pct,driven_heading_deg,driven_slip_x_pct\n";
  char buf[64];
  for (const PredictionRecord& e : records) {
    setup::PredictionFields f;
    f.stamp_ns = e.stamp_ns;
    f.cell_x_m = e.cell_x_m;
    f.cell_y_m = e.cell_y_m;
    f.range_m = e.range_m;
    f.p = e.p.data();
    f.best_class = e.best_class;
    f.pitch_deg = e.pitch_deg;
    f.roll_deg = e.roll_deg;
    f.known = e.known;
    f.slip_x_pct = e.slip_x_pct;
    f.slip_yaw_pct = e.slip_yaw_pct;
    f.sigma_x_pct = e.sigma_x_pct;
    setup::append_prediction_fields(csv, f, classifier);
    csv += ",";
    if (e.true_class >= 0) csv += classifier.class_name(e.true_class);
    if (e.has_true_slip) {
      std::snprintf(buf, sizeof(buf), ",%.3f,%.3f", e.true_slip_x_pct, e.true_slip_yaw_pct);
    } else {
      std::snprintf(buf, sizeof(buf), ",,");
    }
    csv += buf;
    // The prediction from afar at the heading the arrival step was driven on (frozen models only).
    if (std::isfinite(e.driven_heading_rad)) {
      std::snprintf(buf, sizeof(buf), ",%.2f,", e.driven_heading_rad * kRadToDeg);
      csv += buf;
    } else {
      csv += ",,";
    }
    if (e.driven_known) {
      std::snprintf(buf, sizeof(buf), "%.3f", e.driven_slip_x_pct);
      csv += buf;
    }
    csv += "\n";
  }
  return csv;
}

// The rover's measured steps with the pose source and the truth for the same step beside them;
// the VO-backed valid ones are scored against the truth (squared error summed into err2, count n).
std::string measured_steps_csv(const std::vector<MeasuredStep>& measured, const StreamTruth* truth,
                               PoseSourceMode pose_source, const terrain::TerrainClassifier& classifier,
                               double& err2, std::uint64_t& n) {
  std::string steps = setup::measured_steps_csv_header();
  steps.pop_back();
  steps += ",pose_source,true_slip_x_pct\n";
  for (const MeasuredStep& m : measured) {
    setup::append_measured_step(steps, m, classifier);
    steps.pop_back();
    const TruthStep* ts = truth != nullptr ? truth_step_at(truth->steps, m.measurement.end_ns) : nullptr;
    char col[96];
    if (ts != nullptr) {
      std::snprintf(col, sizeof(col), ",%s,%.3f\n", to_string(pose_source), ts->slip_x_pct);
      if (m.vo_backed && m.measurement.valid) {
        const double e = m.measurement.slip_pct[0] - ts->slip_x_pct;
        err2 += e * e;
        ++n;
      }
    } else {
      std::snprintf(col, sizeof(col), ",%s,\n", to_string(pose_source));
    }
    steps += col;
  }
  return steps;
}

ground::JsonObject vo_summary(const FlightSystem& sys, const stream::StreamData& data) {
  const vo::VoCounters& vc = sys.vo().engine().counters();
  ground::JsonObject v;
  v.add("pairs_offered", sys.vo().pairs_offered())
      .add("pairs_dropped", sys.vo().pairs_dropped())
      .add("poses_vo", sys.vo().poses_vo())
      .add("poses_dead_reckoned", sys.vo().poses_dead_reckoned())
      .add("vo_failures", vc.failures)
      .add("vo_rejected", vc.rejected)
      .add("final_sigma_m", sys.vo().sigma_m());
  if (!data.poses.empty() && sys.poses().has_pose()) {
    Pose3 truth_end;
    const Pose3& est = sys.poses().latest();
    if (interpolate_truth(data.poses, est.stamp_ns, truth_end)) {
      v.add("final_position_error_m", (est.t - truth_end.t).head<2>().norm());
    }
  }
  return v;
}

void add_counters(ground::JsonObject& j, const ReplayOptions& opt, const ReplayModels& models, FlightSystem& sys,
                  const ReplaySummary& sum, const Scores& scores) {
  j.add("version", app::build_version())
      .add("stream", opt.stream_dir)
      .add("cycles", sum.cycles)
      .add("deadline_overruns", sum.deadline_overruns)
      .add("heap_allocations_after_init", sum.heap_allocations_after_init)
      .add("heap_counting_active", heap::counting_works())
      .add("images_received", sum.images_received)
      .add("images_processed", sum.images_processed)
      .add("patches_classified", sum.patches_classified)
      .add("terrain_model", models.terrain->kind())
      .add("patch_cost_overflow_units", sys.index().cost_overflow_units())
      .add("index_projection_units", sys.index().projection_units())
      .add("index_patch_units", sys.index().patch_units())
      .add("index_scan_units", sys.index().scan_units())
      .add("index_relooks", sys.index().relooks())
      .add("cells_classified", sum.cells_classified)
      .add("stereo_frames", sys.perception().frames_completed())
      .add("steps_measured", sum.steps_measured)
      .add("examples_paired", sys.learning().examples_paired())
      .add("examples_learned", sum.examples_learned)
      .add("learning", opt.learn)
      .add("slip_model_fields", static_cast<std::uint64_t>(sys.regressor().total_fields()))
      .add("predictions_logged", sum.predictions_logged)
      .add("predictions_scored", scores.slip_pairs)
      .add("static_memory_bytes", static_cast<std::uint64_t>(sys.topology().static_memory_bytes()))
      .add("arena_bytes_used", static_cast<std::uint64_t>(sys.topology().arena().used_bytes()))
      .add("program", "flight (replay)")
      .add("terrain_classifier_bytes", static_cast<std::uint64_t>(models.terrain->arena.used_bytes()))
      .add("events", sys.events().emitted())
      .add("warnings_or_worse", sys.events().count_at_least(Severity::Warning))
      .add("pose_source", to_string(opt.pose_source))
      .add("steps_without_vo", sys.learning().steps_without_vo())
      .add("steps_weak_vo", sys.learning().steps_weak_vo());
}

// One pairing's slip figure, overall and within 6 m (null when it scored nothing).
void add_slip_rmse(ground::JsonObject& j, const char* key, const char* key_6m, bool scored, double rmse_pct,
                   double rmse_6m_pct, std::uint64_t pairs, double& sum_rmse_pct, std::uint64_t& sum_pairs) {
  if (!scored) {
    j.add_null(key);
    return;
  }
  sum_rmse_pct = rmse_pct;
  sum_pairs = pairs;
  j.add(key, rmse_pct);
  j.add(key_6m, rmse_6m_pct);
}

void add_scores(ground::JsonObject& j, ReplaySummary& sum, const Scores& scores, bool has_truth) {
  if (has_truth && scores.class_cells > 0) {
    sum.terrain_accuracy = scores.terrain_accuracy;
    j.add("terrain_accuracy", scores.terrain_accuracy);
  } else {
    j.add_null("terrain_accuracy");
  }
  add_slip_rmse(j, "slip_x_rmse_pct", "slip_x_rmse_within_6m_pct", has_truth && scores.slip_pairs > 0,
                scores.slip_x_rmse_pct, scores.slip_x_rmse_within_6m_pct, scores.slip_pairs, sum.slip_x_rmse_pct,
                sum.slip_pairs);
  // The same evidence asked at the heading driven on arrival; null when the models learned during
  // the replay (the model that made a prediction is gone by the time it is scored).
  add_slip_rmse(j, "slip_x_rmse_driven_heading_pct", "slip_x_rmse_driven_heading_within_6m_pct",
                has_truth && scores.has_driven && scores.driven_slip_pairs > 0, scores.driven_slip_x_rmse_pct,
                scores.driven_slip_x_rmse_within_6m_pct, scores.driven_slip_pairs, sum.driven_slip_x_rmse_pct,
                sum.driven_slip_pairs);
  j.add("predictions_scored_driven_heading", scores.driven_slip_pairs);
}

// A per-band figure, null where the band scored nothing.
void add_band_value(ground::JsonObject& o, int band, bool scored, double value) {
  if (scored) {
    o.add(band_name(band), value);
  } else {
    o.add_null(band_name(band));
  }
}

void add_bands(ground::JsonObject& j, const Scores& scores, bool has_truth) {
  ground::JsonObject bands_rmse, bands_driven, bands_acc, bands_n;
  for (int b = 0; b < kRangeBands; ++b) {
    const BandScore& bs = scores.by_band[static_cast<std::size_t>(b)];
    add_band_value(bands_rmse, b, has_truth && bs.slip_pairs > 0, bs.slip_x_rmse_pct);
    add_band_value(bands_driven, b, has_truth && bs.driven_slip_pairs > 0, bs.driven_slip_x_rmse_pct);
    add_band_value(bands_acc, b, has_truth && bs.class_cells > 0, bs.terrain_accuracy);
    bands_n.add(band_name(b), bs.slip_pairs);
  }
  j.add_raw("slip_x_rmse_pct_by_range", bands_rmse.str(0));
  j.add_raw("slip_x_rmse_driven_heading_pct_by_range", bands_driven.str(0));
  j.add_raw("terrain_accuracy_by_range", bands_acc.str(0));
  j.add_raw("scored_pairs_by_range", bands_n.str(0));
}

ReplaySummary summarise(FlightSystem& sys, const ReplayOutputs& out, const std::string& digest) {
  ReplaySummary sum;
  sum.cycles = sys.scheduler().ticks();
  sum.deadline_overruns = sys.scheduler().deadline_overruns();
  sum.heap_allocations_after_init = out.heap_after_init;
  sum.images_received = sys.index().images_received();
  sum.images_processed = sys.index().images_processed();
  sum.cells_classified = sys.index().cells_classified();
  sum.patches_classified = sys.index().patches_classified();
  sum.steps_measured = sys.learning().steps_measured();
  sum.examples_learned = sys.learning().examples_learned();
  sum.predictions_logged = out.records.size();
  sum.steps_without_vo = sys.learning().steps_without_vo();
  sum.steps_weak_vo = sys.learning().steps_weak_vo();
  sum.output_digest = digest;
  return sum;
}

// Truth class id → model class index, by name.
std::vector<std::int32_t> truth_classes_in_model(const StreamTruth& truth, const terrain::TerrainClassifier& classifier) {
  std::vector<std::int32_t> truth_to_model(truth.class_names.size(), kNoClass);
  for (std::size_t t = 0; t < truth.class_names.size(); ++t) {
    for (std::int32_t c = 0; c < classifier.class_count(); ++c) {
      if (truth.class_names[t] == classifier.class_name(c)) truth_to_model[t] = c;
    }
  }
  return truth_to_model;
}

Scores score_outputs(ReplayOutputs& out, const StreamTruth& truth, bool has_truth,
                     const std::vector<std::int32_t>& truth_to_model, const DrivenHeadingPredictor* driven) {
  struct TruthCtx {
    const StreamTruth* truth;
    const std::vector<std::int32_t>* map;
  } tctx{&truth, &truth_to_model};
  auto truth_class = [](const void* user, double x, double y) -> std::int32_t {
    const auto* c = static_cast<const TruthCtx*>(user);
    const std::int32_t t = c->truth->class_at(x, y);
    if (t < 0 || static_cast<std::size_t>(t) >= c->map->size()) return kNoClass;
    // Only cells that are one class (an honest label for a 0.4 m patch) are scored.
    const double cell = 0.4;
    const double x0 = std::floor(x / cell) * cell, y0 = std::floor(y / cell) * cell;
    if (c->truth->purity(x0, y0, cell, t) < 0.75) return kNoClass;
    return (*c->map)[static_cast<std::size_t>(t)];
  };
  return score(out.records, has_truth ? truth.steps : std::vector<TruthStep>{}, 0.4,
               has_truth ? +truth_class : nullptr, &tctx, driven);
}

}  // namespace

int run_replay(const ReplayOptions& opt, ReplaySummary* out_summary, std::string* err) {
  std::string why;
  auto fail = [&](const std::string& m) {
    if (err) *err = m;
    return 1;
  };
  if (!app::make_dirs(opt.out_dir)) return fail("cannot create " + opt.out_dir);
  if (!clear_outputs(opt.out_dir, why)) return fail(why);

  // ---- init (may allocate) ----
  stream::StreamPlayer player;
  stream::PlayerOptions popts;
  popts.deliver_can = false;
  if (!player.open(opt.stream_dir, popts)) {
    std::string m = "stream " + opt.stream_dir + " cannot be replayed";
    for (const auto& f : player.faults()) m += "\n  " + f.str();
    return fail(m);
  }
  const stream::StreamData& data = player.data();
  for (const auto& f : player.faults()) std::fprintf(stderr, "slipnav: replay: %s\n", f.str().c_str());
  if (!data.has_calibration) return fail(opt.stream_dir + "/calibration.yaml: missing or unreadable");

  ReplayModels models;
  if (!load_terrain(opt.models_dir, models, why)) return fail(why);
  terrain::TerrainClassifier& classifier = models.terrain->texton();  // names, features
  FlightConfig fc;
  StereoCalibration stereo_cal;
  setup::configure_flight(fc, data.meta.rover, data.calibration, data.meta.camera.channels, classifier, stereo_cal);
  if (fc.image_width != data.meta.camera.width || fc.image_height != data.meta.camera.height) {
    return fail(opt.stream_dir + ": calibration.yaml image size differs from stream.yaml's camera size");
  }
  const std::string slip_model_in = opt.models_dir + "/slip.model";
  if (file_exists(slip_model_in)) fc.regressor.model_path = slip_model_in.c_str();
  fc.learning = opt.learn;
  fc.pose_source = opt.pose_source;
  if (opt.max_step_slip_sigma_pct >= 0.0) fc.max_step_slip_sigma_pct = opt.max_step_slip_sigma_pct;
  fc.regressor.min_class_probability = opt.learn_min_class_p;
  if (!load_auto_terrain(opt.models_dir, models, fc, why)) return fail(why);

  SimClock clock(0);
  stream::StreamCanBus bus(data.can);
  auto sys = std::make_unique<FlightSystem>(clock, bus, *models.flown, fc);
  const Status init = sys->init(96u << 20);
  if (init != Status::Ok) return fail(setup::init_failure_message(*sys, init));

  StreamTruth truth;
  std::string truth_err;
  const bool has_truth = load_truth(opt.stream_dir, truth, &truth_err);
  StereoSlots slots(fc);
  std::FILE* events_file = std::fopen((opt.out_dir + "/events.log").c_str(), "w");
  if (events_file == nullptr) return fail("cannot write " + opt.out_dir + "/events.log");
  ground::TelemetryCsv telemetry_csv;
  if (!telemetry_csv.open(opt.out_dir + "/telemetry.csv", sys->telemetry())) {
    std::fclose(events_file);
    return fail("cannot write telemetry.csv");
  }
  const std::int64_t t0 = player.start_ns() / kTickNs * kTickNs;
  std::int64_t t_end = player.end_ns();
  if (opt.max_duration_s > 0) t_end = std::min<std::int64_t>(t_end, t0 + static_cast<std::int64_t>(opt.max_duration_s * 1e9));
  clock.set_ns(t0);
  sys->scheduler().start(t0);
  // VO / wheel: the rover is told where it starts (pose.txt's first pose), nothing after that.
  if (opt.pose_source != PoseSourceMode::Stream && !data.poses.empty()) sys->set_start_pose(data.poses[0]);

  // ---- the flight loop ----
  GeometryScore geometry(truth, has_truth);
  ReplayOutputs out;
  fly(LoopContext{opt, data, player, *sys, clock, slots, geometry, telemetry_csv, events_file, t0, t_end}, out);
  telemetry_csv.snapshot(sys->telemetry(), clock.now_ns());
  telemetry_csv.close();
  ground::drain_events(sys->events(), sys->topology(), events_file);
  std::fclose(events_file);

  // ---- scoring and outputs ----
  // Frozen models are the ones every prediction was made with: the driven-heading score asks them
  // again. A learning replay changed them since (no driven-heading score).
  const DrivenHeadingPredictor driven(sys->prediction().model(), sys->prediction().predictor_config());
  const Scores scores =
      score_outputs(out, truth, has_truth, truth_classes_in_model(truth, classifier), opt.learn ? nullptr : &driven);
  const std::string csv = predictions_csv(out.records, classifier);
  if (!write_text(opt.out_dir + "/slip_predictions.csv", csv)) return fail("cannot write slip_predictions.csv");
  double measured_err2 = 0;
  std::uint64_t measured_n = 0;
  const std::string steps = measured_steps_csv(out.measured, has_truth ? &truth : nullptr, opt.pose_source,
                                               classifier, measured_err2, measured_n);
  if (!write_text(opt.out_dir + "/measured_steps.csv", steps)) return fail("cannot write measured_steps.csv");
  if (!opt.save_models_dir.empty()) {
    if (!app::make_dirs(opt.save_models_dir)) return fail("cannot create " + opt.save_models_dir);
    const std::string p = opt.save_models_dir + "/slip.model";
    if (sys->regressor().save(p.c_str()) != Status::Ok) return fail(p + ": " + sys->regressor().last_error());
  }

  char digest[32];
  std::snprintf(digest, sizeof(digest), "%016" PRIx64, fnv1a(csv));
  ReplaySummary sum = summarise(*sys, out, digest);
  ground::JsonObject j;
  add_counters(j, opt, models, *sys, sum, scores);
  if (opt.pose_source != PoseSourceMode::Stream) j.add_raw("vo", vo_summary(*sys, data).str(0));
  if (measured_n > 0) {
    sum.measured_slip_x_rmse_pct = std::sqrt(measured_err2 / static_cast<double>(measured_n));
    j.add("measured_slip_x_rmse_pct", sum.measured_slip_x_rmse_pct);
    j.add("measured_steps_scored", measured_n);
  } else {
    j.add_null("measured_slip_x_rmse_pct");
  }
  add_scores(j, sum, scores, has_truth);
  geometry.add_to(j);
  add_bands(j, scores, has_truth);
  j.add("output_digest", sum.output_digest);
  ground::add_component_memory(j, sys->topology());
  ground::add_schedule_stats(j, sys->scheduler());
  if (!j.write(opt.out_dir + "/summary.json")) return fail("cannot write summary.json");

  if (opt.figures) {
    FigureInputs fin;
    fin.records = &out.records;
    fin.measured = &out.measured;
    fin.path = &out.path;
    fin.truth = has_truth ? &truth : nullptr;
    fin.scores = &scores;
    fin.class_count = classifier.class_count();
    for (std::int32_t c = 0; c < classifier.class_count(); ++c) fin.class_names.push_back(classifier.class_name(c));
    fin.system = sys.get();
    fin.t0_ns = t0;
    std::string ferr;
    if (!write_figures(opt.out_dir, fin, &ferr)) std::fprintf(stderr, "slipnav: replay: figures: %s\n", ferr.c_str());
  }
  if (out_summary) *out_summary = sum;
  return 0;
}

}  // namespace slipnav::replay
