#include "sim_io/flight_setup/FlightSetup.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstring>

namespace slipnav::setup {

bool load_terrain_classifier(const std::string& path, InitArena& arena, terrain::TerrainClassifier& classifier,
                             std::string& why) {
  const terrain::TerrainCapacities caps;
  if (!arena.reserve(terrain::TerrainClassifier::arena_bytes_max(caps, true))) {
    why = "cannot reserve the terrain classifier arena";
    return false;
  }
  char reason[256] = {};
  if (classifier.init_from_file(arena, caps, path.c_str(), reason, sizeof(reason)) != Status::Ok) {
    why = path + ": " + reason;
    return false;
  }
  arena.seal();
  return true;
}

bool load_flight_terrain(const std::string& path, FlightTerrain& t, std::string& why) {
  std::uint8_t magic[4] = {};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  const bool read = f != nullptr && std::fread(magic, 1, 4, f) == 4;
  if (f != nullptr) std::fclose(f);
  t.is_cascade = read && terrain::is_cascade_image(magic, 4);
  if (!t.is_cascade) return load_terrain_classifier(path, t.arena, t.plain, why);
  const terrain::TerrainCapacities caps;
  if (!t.arena.reserve(terrain::CascadeClassifier::arena_bytes_max(caps, true))) {
    why = "cannot reserve the terrain classifier arena";
    return false;
  }
  char reason[256] = {};
  if (t.cascade.init_from_file(t.arena, caps, path.c_str(), reason, sizeof(reason)) != Status::Ok) {
    why = path + ": " + reason;
    return false;
  }
  t.arena.seal();
  return true;
}

void configure_flight(FlightConfig& fc, const RoverModel& rover, const stream::StereoCalibration& cal,
                      std::int32_t channels, const terrain::TerrainClassifier& classifier,
                      StereoCalibration& rectify_storage) {
  fc.rover = rover;
  fc.estimator.rover = rover;
  fc.image_width = cal.width;
  fc.image_height = cal.height;
  fc.image_channels = channels;
  fc.camera.fx = cal.K1[0];
  fc.camera.fy = cal.K1[4];
  fc.camera.cx = cal.K1[2];
  fc.camera.cy = cal.K1[5];
  fc.camera.width = cal.width;
  fc.camera.height = cal.height;
  fc.baseline_m = cal.baseline_m();
  fc.rover_from_left = cal.rover_from_left;
  bool rectified = true;
  for (double d : cal.D1) rectified = rectified && d == 0.0;
  for (double d : cal.D2) rectified = rectified && d == 0.0;
  for (int i = 0; i < 9; ++i) rectified = rectified && cal.R[i] == (i % 4 == 0 ? 1.0 : 0.0);
  fc.calibration = nullptr;
  if (!rectified) {
    std::memcpy(rectify_storage.k1, cal.K1, sizeof(cal.K1));
    std::memcpy(rectify_storage.k2, cal.K2, sizeof(cal.K2));
    for (int i = 0; i < 5; ++i) {
      rectify_storage.d1[i] = cal.D1[i];
      rectify_storage.d2[i] = cal.D2[i];
    }
    std::memcpy(rectify_storage.r, cal.R, sizeof(cal.R));
    std::memcpy(rectify_storage.t, cal.T, sizeof(cal.T));
    rectify_storage.image_width = cal.width;
    rectify_storage.image_height = cal.height;
    fc.calibration = &rectify_storage;
  }
  fc.ring.max_width = fc.image_width;
  fc.ring.max_height = fc.image_height;
  fc.ring.max_channels = fc.image_channels;
  fc.index.patch_channels = static_cast<std::int32_t>(classifier.meta().features.channels);
  fc.regressor.class_count = classifier.class_count();
}

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
}  // namespace

std::string prediction_csv_header(const terrain::TerrainClassifier& classifier) {
  std::string h = "stamp_ns,cell_x_m,cell_y_m,range_m";
  for (std::int32_t c = 0; c < classifier.class_count(); ++c) h += std::string(",p_") + classifier.class_name(c);
  return h + ",best_class,pitch_deg,roll_deg,pred_slip_x_pct,pred_slip_yaw_pct,sigma_x_pct,known";
}

void append_prediction_fields(std::string& out, const PredictionFields& f, const terrain::TerrainClassifier& classifier) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%" PRId64 ",%.2f,%.2f,%.3f", f.stamp_ns, f.cell_x_m, f.cell_y_m, f.range_m);
  out += buf;
  for (std::int32_t c = 0; c < classifier.class_count(); ++c) {
    std::snprintf(buf, sizeof(buf), ",%.4f", f.p != nullptr ? static_cast<double>(f.p[c]) : 0.0);
    out += buf;
  }
  const char* best = f.best_class >= 0 ? classifier.class_name(f.best_class) : "";
  std::snprintf(buf, sizeof(buf), ",%s,%.3f,%.3f,", best, f.pitch_deg, f.roll_deg);
  out += buf;
  if (f.known) {
    std::snprintf(buf, sizeof(buf), "%.3f,%.3f,%.3f,1", f.slip_x_pct, f.slip_yaw_pct, f.sigma_x_pct);
  } else {
    std::snprintf(buf, sizeof(buf), ",,,0");
  }
  out += buf;
}

const char* measured_steps_csv_header() {
  return "start_ns,end_ns,x_m,y_m,pitch_deg,roll_deg,slip_x_pct,slip_y_pct,slip_yaw_pct,commanded_m,paired,"
         "learned,seen_range_m,seen_class,vo_backed,vo_sigma_mm\n";
}

void append_measured_step(std::string& out, const MeasuredStep& m, const terrain::TerrainClassifier& classifier) {
  const SlipMeasurement& s = m.measurement;
  char buf[320];
  std::snprintf(buf, sizeof(buf), "%" PRId64 ",%" PRId64 ",%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%d,%d,%.2f,%s,%d,%.2f\n",
                s.start_ns, s.end_ns, s.x_world_m, s.y_world_m, s.pitch_rad * kRadToDeg, s.roll_rad * kRadToDeg,
                s.slip_pct[0], s.slip_pct[1], s.slip_pct[2], s.commanded_forward_m, m.paired ? 1 : 0, m.learned ? 1 : 0,
                static_cast<double>(m.paired ? m.example.seen_range_m : 0.0f),
                m.paired && m.example.classes.best >= 0 ? classifier.class_name(m.example.classes.best) : "",
                m.vo_backed ? 1 : 0, m.vo_sigma_m * 1000.0);
  out += buf;
}

OutputDrain::OutputDrain(std::size_t max_records, std::size_t max_steps, std::size_t max_poses) {
  records_.reserve(max_records);
  steps_.reserve(max_steps);
  vo_poses_.reserve(max_poses);
}

bool OutputDrain::drain(FlightSystem& system) {
  PredictionRecord r;
  while (records_.size() < records_.capacity() && system.prediction_records().pop(r)) records_.push_back(r);
  MeasuredStep m;
  while (steps_.size() < steps_.capacity() && system.measured_steps().pop(m)) steps_.push_back(m);
  Pose3 p;
  while (vo_poses_.size() < vo_poses_.capacity() && system.vo_pose_records().pop(p)) vo_poses_.push_back(p);
  return records_.size() < records_.capacity() && steps_.size() < steps_.capacity() &&
         vo_poses_.size() < vo_poses_.capacity();
}

void OutputDrain::clear() {
  records_.clear();
  steps_.clear();
  vo_poses_.clear();
}

std::string init_failure_message(FlightSystem& system, Status status) {
  const Component* f = system.topology().failed_component();
  std::string m = std::string("flight topology init failed in ") + (f ? f->name() : "wiring") + ": " + to_string(status);
  if (f == &system.regressor()) m += std::string(" (") + system.regressor().last_error() + ")";
  return m;
}

}  // namespace slipnav::setup
