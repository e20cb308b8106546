#include "sim_io/sitl/Sitl.hpp"

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "components/flight/FlightSystem.hpp"
#include "components/terrain/TerrainClassifier.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "platform/can/LoopbackCanBus.hpp"
#include "platform/rover_can/RoverMessages.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/app/Version.hpp"
#include "sim_io/flight_setup/FlightSetup.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/sim/Renderer.hpp"
#include "sim_io/sim/SimRover.hpp"
#include "sim_io/sim/Simulator.hpp"
#include "sim_io/stream/StreamIo.hpp"

namespace slipnav::sitl {

namespace {

constexpr std::int64_t kTickNs = sim::SimRover::kTickNs;
constexpr std::int64_t kStartNs = 1767225600LL * 1000000000LL;  // 2026-01-01T00:00:00Z, as simulate
constexpr double kStuckSlipPct = 80.0;
constexpr double kStuckDistanceM = 1.0;
constexpr double kNoProgressS = 30.0;
constexpr double kNoPathEndS = 20.0;

bool file_exists(const std::string& p) {
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (f == nullptr) return false;
  std::fclose(f);
  return true;
}

// The oracle: the simulator's own slip curves, for the model's classes (by name).
class OracleSlipModel final : public SlipModel {
 public:
  OracleSlipModel(const sim::Scenario& sc, const terrain::TerrainClassifier& classifier) {
    for (std::int32_t c = 0; c < classifier.class_count() && c < kMaxTerrainClasses; ++c) {
      for (std::size_t k = 0; k < sc.terrain.classes.size(); ++k) {
        if (sc.terrain.classes[k].name == classifier.class_name(c)) curve_[c] = &sc.terrain.classes[k].slip;
      }
    }
  }
  bool predict(std::int32_t c, SlipAxis axis, double pitch, double roll, double& slip, double& sigma) const override {
    if (c < 0 || c >= kMaxTerrainClasses || curve_[c] == nullptr) return false;
    const sim::SlipPct s = sim::model_slip(*curve_[c], pitch, roll);
    slip = axis == SlipAxis::X ? s.x : (axis == SlipAxis::Y ? s.y : s.yaw);
    sigma = 0.0;
    return true;
  }

 private:
  const sim::ClassSlip* curve_[kMaxTerrainClasses] = {};
};

struct Planned {
  std::vector<float> x, y;
};

// plans.csv: one row a replan (ground side, for diagnosis): when, where the rover truly was, what
// the planner published (state, cost, length, where the path ends) and the path itself.
constexpr const char* kPlansCsvHeader =
    "t_s,plan_id,rover_x_m,rover_y_m,rover_yaw_rad,state,cost,length_m,reaches_goal,points,end_x_m,end_y_m,path_xy\n";

void write_plan_row(std::FILE* f, double t_s, const sim::SimRover& rov, const PlannedPath& pp) {
  const std::int32_t n = pp.count < 0 ? 0 : (pp.count > PlannedPath::kMaxPoints ? PlannedPath::kMaxPoints : pp.count);
  const float ex = n > 0 ? pp.x_m[n - 1] : 0.0f, ey = n > 0 ? pp.y_m[n - 1] : 0.0f;
  std::fprintf(f, "%.2f,%u,%.3f,%.3f,%.4f,%d,%.3f,%.3f,%d,%d,%.3f,%.3f,", t_s, pp.plan_id, rov.state().x, rov.state().y,
               rov.state().yaw, static_cast<int>(pp.state), static_cast<double>(pp.cost), static_cast<double>(pp.length_m),
               pp.reaches_goal ? 1 : 0, n, static_cast<double>(ex), static_cast<double>(ey));
  for (std::int32_t i = 0; i < n; ++i) {
    std::fprintf(f, "%s%.2f %.2f", i > 0 ? ";" : "", static_cast<double>(pp.x_m[i]), static_cast<double>(pp.y_m[i]));
  }
  std::fprintf(f, "\n");
}

// path.png: terrain classes shaded by slope over the area driven, planned paths (thin blue), the
// driven path (thick: green reached, red otherwise), start and goal.
void write_path_png(const std::string& path, const sim::Scenario& sc, const std::vector<double>& px,
                    const std::vector<double>& py, const std::vector<Planned>& plans, double gx, double gy,
                    const std::string& caption, bool reached) {
  double x0 = std::min(sc.start_x, gx), x1 = std::max(sc.start_x, gx);
  double y0 = std::min(sc.start_y, gy), y1 = std::max(sc.start_y, gy);
  for (std::size_t i = 0; i < px.size(); ++i) {
    x0 = std::min(x0, px[i]);
    x1 = std::max(x1, px[i]);
    y0 = std::min(y0, py[i]);
    y1 = std::max(y1, py[i]);
  }
  x0 -= 4;
  x1 += 4;
  y0 -= 6;
  y1 += 6;
  const double ppm = 20.0;  // pixels a metre
  const int w = static_cast<int>(std::ceil((x1 - x0) * ppm)), h = static_cast<int>(std::ceil((y1 - y0) * ppm));
  cv::Mat img(h + 60, w, CV_8UC3, cv::Scalar(255, 255, 255));
  static const cv::Scalar kClass[] = {{70, 110, 160}, {120, 210, 240}, {150, 150, 150}, {90, 90, 90}, {60, 60, 60},
                                      {80, 80, 80}, {60, 120, 100}, {60, 160, 60}};
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const double x = x0 + (i + 0.5) / ppm, y = y1 - (j + 0.5) / ppm;
      if (!sc.terrain.inside(x, y)) continue;
      double ddx = 0, ddy = 0;
      sc.terrain.gradient(x, y, 0.3, ddx, ddy);
      const double shade = 1.0 - std::min(0.6, std::atan(std::hypot(ddx, ddy)) * 57.2958 / 40.0);
      const cv::Scalar c = kClass[static_cast<std::size_t>(sc.terrain.class_at(x, y)) % 8] * shade;
      img.at<cv::Vec3b>(j, i) = cv::Vec3b(static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]),
                                          static_cast<std::uint8_t>(c[2]));
    }
  }
  auto P = [&](double x, double y) { return cv::Point(static_cast<int>((x - x0) * ppm), static_cast<int>((y1 - y) * ppm)); };
  for (const Planned& p : plans) {
    for (std::size_t k = 1; k < p.x.size(); ++k) {
      cv::line(img, P(p.x[k - 1], p.y[k - 1]), P(p.x[k], p.y[k]), cv::Scalar(200, 120, 40), 1, cv::LINE_AA);
    }
  }
  const cv::Scalar driven = reached ? cv::Scalar(0, 160, 0) : cv::Scalar(0, 0, 220);
  for (std::size_t k = 1; k < px.size(); ++k) cv::line(img, P(px[k - 1], py[k - 1]), P(px[k], py[k]), driven, 3, cv::LINE_AA);
  cv::circle(img, P(sc.start_x, sc.start_y), 6, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  cv::drawMarker(img, P(gx, gy), cv::Scalar(0, 0, 0), cv::MARKER_CROSS, 16, 2);
  cv::putText(img, caption, {8, h + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, driven, 1, cv::LINE_AA);
  cv::putText(img, "closed loop (perceived terrain); blue: planned paths; soil brown, sand yellow, gravel grey, darker = steeper",
              {8, h + 46}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  try {
    cv::imwrite(path, img);
  } catch (const cv::Exception&) {
  }
}

}  // namespace

int run_sitl(const SitlOptions& o, SitlSummary* out_summary, std::string* err) {
  auto fail = [&](int code, const std::string& m) {
    if (err) *err = m;
    return code;
  };
  // ---- refusals (nothing written) ----
  sim::Scenario sc;
  if (!sim::make_scenario(o.scenario, o.seed, sc)) return fail(2, "unknown scenario " + o.scenario);
  PoseSourceMode pose_mode = PoseSourceMode::Stream;
  if (!parse_pose_source(o.pose_source.c_str(), &pose_mode) || pose_mode == PoseSourceMode::Wheel) {
    return fail(2, "--pose-source " + o.pose_source + ": stream (the true pose) or vo (the rover's own stereo VO)");
  }
  if (o.planner != "geometric" && o.planner != "slip" && o.planner != "oracle") {
    return fail(2, "--planner " + o.planner + ": geometric, slip or oracle");
  }
  if (!o.save_models_dir.empty() && !o.learn) return fail(2, "--save-models needs --learn (a frozen model learns nothing)");
  if (o.learn && o.planner == "oracle") return fail(2, "--learn with --planner oracle: the oracle's curves are not learned");
  if (!o.has_goal && !sc.has_goal) return fail(2, "scenario " + o.scenario + " has no goal: give --goal X,Y");
  const double goal_x = o.has_goal ? o.goal_x_m : sc.goal_x, goal_y = o.has_goal ? o.goal_y_m : sc.goal_y;
  const double margin = 1.0;
  if (!std::isfinite(goal_x) || !std::isfinite(goal_y) || goal_x < sc.terrain.origin_x + margin ||
      goal_y < sc.terrain.origin_y + margin || goal_x > sc.terrain.origin_x + sc.terrain.size_x() - margin ||
      goal_y > sc.terrain.origin_y + sc.terrain.size_y() - margin) {
    return fail(2, "goal outside the map (the terrain spans x, y in [" + std::to_string(sc.terrain.origin_x) + ", " +
                       std::to_string(sc.terrain.origin_x + sc.terrain.size_x()) + "] m, 1 m margin)");
  }
  const std::string terrain_path = o.models_dir + "/terrain.model";
  if (o.models_dir.empty() || !file_exists(terrain_path)) return fail(2, "no terrain model at " + terrain_path);
  const double speed = sc.speed_mps;
  const double straight = std::hypot(goal_x - sc.start_x, goal_y - sc.start_y);
  const double duration_s = o.duration_s > 0 ? o.duration_s : 2.0 * straight / speed + 60.0;

  // ---- init (may allocate) ----
  auto flight_terrain = std::make_unique<setup::FlightTerrain>();
  std::string why;
  if (!setup::load_flight_terrain(terrain_path, *flight_terrain, why)) return fail(1, why);
  terrain::TerrainClassifier& classifier = flight_terrain->texton();  // names, features
  sim::StereoRig rig;
  const stream::StereoCalibration cal = sim::rig_calibration(rig);
  const PinholeCamera cam = rig.camera();
  RoverModel rover;  // six-wheel rocker-bogie, as simulate's default
  rover.wheel_count = 6;

  OracleSlipModel oracle(sc, classifier);
  FlightConfig fc;
  StereoCalibration stereo_cal;
  setup::configure_flight(fc, rover, cal, 3, classifier, stereo_cal);
  const std::string slip_model_in = o.models_dir + "/slip.model";
  if (file_exists(slip_model_in)) fc.regressor.model_path = slip_model_in.c_str();
  fc.learning = o.learn;
  fc.pose_source = pose_mode;
  fc.command_drive = true;
  fc.navigation.enabled = true;
  fc.navigation.planner.has_goal = true;
  fc.navigation.planner.goal_x_m = goal_x;
  fc.navigation.planner.goal_y_m = goal_y;
  fc.navigation.planner.use_slip = o.planner != "geometric";
  fc.navigation.planner.memory_side = o.planner_memory ? 64 : 0;
  fc.navigation.planner.cost.no_answer_nearest = o.no_answer_nearest;
  fc.navigation.planner.cost.no_answer_unlearned_worst = o.no_answer_unlearned_worst;
  fc.navigation.planner.cost.unlearned_floor_cost = o.unlearned_floor_cost;
  fc.navigation.follower.max_speed_mps = speed;
  if (o.planner == "oracle") fc.navigation.planner_model = &oracle;
  if (o.slip_check_pct >= 0.0) {
    fc.navigation.slip_check.limit_pct = o.slip_check_pct;
  } else if (o.planner == "geometric") {
    fc.navigation.slip_check.limit_pct = 0.0;
  }

  SimClock clock(0);
  LoopbackCanBus bus(&clock);
  bus.set_echo(true);  // as SocketCAN: the flight computer hears its own DRIVE_CMD (slip normaliser)
  auto sys = std::make_unique<FlightSystem>(clock, bus, flight_terrain->flown(), fc);
  const Status init = sys->init(96u << 20);
  if (init != Status::Ok) {
    const std::string m = setup::init_failure_message(*sys, init);
    return fail(1, m);
  }

  if (!app::make_dirs(o.out_dir)) return fail(1, "cannot create " + o.out_dir);
  const std::vector<sim::ClassTexture> textures = sim::make_textures(sc, "", o.seed, nullptr);
  sim::Renderer renderer(sc.terrain, textures, sc.earth, o.seed);
  stream::StreamMeta meta;
  meta.source = "sitl";
  meta.scenario = sc.name;
  meta.seed = o.seed;
  meta.start_ns = kStartNs;
  meta.pose_source = "ground_truth";
  meta.rover = rover;
  const int cam_div = std::max(1, static_cast<int>(std::lround(100.0 / o.camera_hz)));
  meta.camera.rate_hz = 100.0 / cam_div;
  meta.camera.width = cam.width;
  meta.camera.height = cam.height;
  meta.camera.channels = 3;
  meta.imu.rate_hz = 100;
  meta.encoders.rate_hz = 100;
  meta.has_goal = true;
  meta.goal_x_m = goal_x;
  meta.goal_y_m = goal_y;
  meta.has_truth = true;
  for (const sim::TerrainClass& c : sc.terrain.classes) meta.class_names.push_back(c.name);
  stream::StreamRecorder rec;
  std::string rec_err;
  if (!rec.open(o.out_dir, meta, cal, &rec_err)) return fail(1, rec_err);
  const std::string truth_dir = o.out_dir + "/truth";
  if (!app::make_dirs(truth_dir) || !sim::write_truth_terrain(truth_dir, sc, textures)) {
    return fail(1, "cannot write " + truth_dir);
  }
  std::FILE* steps = std::fopen((truth_dir + "/steps.csv").c_str(), "w");
  std::FILE* events_file = std::fopen((o.out_dir + "/events.log").c_str(), "w");
  std::FILE* plans_file = std::fopen((o.out_dir + "/plans.csv").c_str(), "w");
  if (steps == nullptr || events_file == nullptr || plans_file == nullptr) {
    return fail(1, "cannot write truth/steps.csv, events.log or plans.csv");
  }
  std::fprintf(steps, "%s", sim::steps_csv_header());
  std::fprintf(plans_file, "%s", kPlansCsvHeader);

  sim::SimRover rov(sc, rover, o.seed);
  sim::Rng img_noise(o.seed * 31 + 7);
  std::vector<std::uint8_t> left_buf(static_cast<std::size_t>(cam.width) * cam.height * 3), right_buf(left_buf.size());
  const ImageU8 left{left_buf.data(), cam.width, cam.height, cam.width * 3, 3};
  const ImageU8 right{right_buf.data(), cam.width, cam.height, cam.width * 3, 3};
  setup::OutputDrain drain(SlipPredictionStage::kRecordQueue, SlipLearning::kOutput);

  std::vector<double> px, py;
  std::vector<Planned> plans;
  std::uint32_t plan_seen = 0;
  double stuck_run_m = 0;
  std::vector<double> progress_x, progress_y, progress_cmd;  // per second: position, commanded metres
  double cmd_this_second = 0;
  std::uint32_t trips_seen = 0;
  bool stuck = false, reached = false;
  std::string end_reason = "duration";
  std::int64_t reached_tick = -1, no_path_since = -1;
  std::uint64_t decode_errors = 0;

  const std::int64_t n_ticks = static_cast<std::int64_t>(std::llround(duration_s * 100.0));
  clock.set_ns(kStartNs);
  sys->scheduler().start(kStartNs);
  // VO: the rover is told where it starts, nothing after that (as replay).
  if (pose_mode == PoseSourceMode::Vo) sys->set_start_pose(rov.true_pose(kStartNs));
  // Counted for this thread only (the flight side runs on it): drives may run side by side
  // (`make demo` flies two), and a process-wide count would mix them.
  const std::uint64_t heap_before = heap::this_thread_allocations();
  std::int64_t k = 0;
  for (; k <= n_ticks; ++k) {
    const std::int64_t t = sys->scheduler().next_tick_ns();
    // Simulator side (disarmed): the sensors of this tick, the pose, the stereo pair.
    CanFrame frames[sim::SimRover::kMaxFrames];
    const int nf = rov.sensor_frames(k, t, frames);
    for (int i = 0; i < nf; ++i) {
      (void)rec.record_can(frames[i]);
      (void)bus.inject(frames[i]);
    }
    const bool image_now = k % cam_div == 0;
    if (image_now || k % 10 == 0) {
      const Pose3 p = rov.true_pose(t);
      (void)rec.record_pose(p);
      if (pose_mode == PoseSourceMode::Stream) (void)sys->pose_input().push(p);
    }
    if (image_now) {
      rov.image_boundary(t, steps);
      const Pose3 wr = rov.true_pose(t);
      renderer.render(wr.compose(cal.rover_from_left), cam, left, img_noise, rig.noise_sigma);
      renderer.render(wr.compose(cal.rover_from_right), cam, right, img_noise, rig.noise_sigma);
      if (o.write_images && !rec.record_images(t, left, right)) return fail(1, "cannot write images in " + o.out_dir);
    }
    // Flight side (armed).
    heap::arm_this_thread();
    if (image_now) (void)sys->on_stereo_pair(t, left, right);  // refusals are counted there
    sys->scheduler().run_next_tick();
    heap::disarm_this_thread();
    // The bus: what the flight software sent drives the rover for the next 10 ms.
    CanFrame sent;
    while (bus.pop_sent(sent)) {
      (void)rec.record_can(sent);
      if (sent.id != rover_can::can_id::kDriveCommand) continue;
      rover_can::DriveCommandMsg m;
      if (rover_can::decode_drive_command(sent, m) != Status::Ok) {
        ++decode_errors;
        continue;
      }
      const bool drive = m.mode == rover_can::DriveMode::Drive;
      rov.set_command(drive ? m.forward_mps : 0.0, drive ? m.yaw_rate_rad_s : 0.0);
    }
    // Ground side: outputs.
    (void)drain.drain(*sys);
    drain.clear();
    ground::drain_events(sys->events(), sys->topology(), events_file);
    const PlannedPath& pp = sys->planner().latest_path();
    if (pp.plan_id != plan_seen) write_plan_row(plans_file, static_cast<double>(k) * 0.01, rov, pp);
    if (pp.plan_id != plan_seen && pp.count > 0) {
      plans.push_back(Planned{std::vector<float>(pp.x_m, pp.x_m + pp.count), std::vector<float>(pp.y_m, pp.y_m + pp.count)});
    }
    plan_seen = pp.plan_id;
    if (k % 10 == 0) {
      px.push_back(rov.state().x);
      py.push_back(rov.state().y);
    }
    if (k == n_ticks) break;
    rov.advance(0.0);
    // The simulator's stuck rule.
    if (rov.last_commanded_m() > 0) {
      stuck_run_m = rov.last_slip_x_pct() >= kStuckSlipPct ? stuck_run_m + rov.last_commanded_m() : 0.0;
    }
    cmd_this_second += rov.last_commanded_m();
    // A slip-check trip starts a deliberate reversal (back out, replan): the no-progress window
    // starts afresh then, as the planner's own does; the check gives up by itself after its trips.
    if (sys->slip_check().trips() != trips_seen) {
      trips_seen = sys->slip_check().trips();
      progress_x.clear();
      progress_y.clear();
      progress_cmd.clear();
    }
    if (k % 100 == 99) {
      progress_x.push_back(rov.state().x);
      progress_y.push_back(rov.state().y);
      progress_cmd.push_back(cmd_this_second);
      cmd_this_second = 0;
      const std::size_t n = progress_x.size(), win = static_cast<std::size_t>(kNoProgressS);
      if (n > win) {
        double cmd = 0;
        for (std::size_t i = n - win; i < n; ++i) cmd += progress_cmd[i];
        const double moved = std::hypot(progress_x[n - 1] - progress_x[n - 1 - win], progress_y[n - 1] - progress_y[n - 1 - win]);
        if (cmd > 1.0 && moved < 0.5) {
          stuck = true;
          end_reason = "stuck: no progress (moved < 0.5 m in 30 s while driving)";
        }
      }
    }
    if (stuck_run_m >= kStuckDistanceM) {
      stuck = true;
      end_reason = "stuck: slip >= 80 % over 1 m";
    }
    if (stuck) break;
    const PlanState ps = sys->planner().state();
    if (sys->slip_check().gave_up()) {
      end_reason = "the flight software stopped: slip check tripped " + std::to_string(sys->slip_check().trips()) +
                   " times (slip_check.gave_up)";
      break;
    }
    if (sys->planner().gave_up()) {
      end_reason = "the flight software stopped: no progress (planner.no_progress)";
      break;
    }
    if (ps == PlanState::GoalReached && reached_tick < 0) reached_tick = k;
    if (reached_tick >= 0 && k - reached_tick >= 100) {  // one second to come to a stop
      reached = true;
      end_reason = "goal reached";
      break;
    }
    if (ps == PlanState::NoPath) {
      if (no_path_since < 0) no_path_since = k;
      if (static_cast<double>(k - no_path_since) * 0.01 >= kNoPathEndS) {
        end_reason = "no path for 20 s";
        break;
      }
    } else {
      no_path_since = -1;
    }
    if (ps == PlanState::NoGoal) {
      end_reason = "goal refused by the planner";
      break;
    }
  }
  const std::uint64_t heap_after = heap::this_thread_allocations() - heap_before;
  ground::drain_events(sys->events(), sys->topology(), events_file);
  std::fclose(events_file);
  std::fclose(plans_file);
  std::fclose(steps);
  rec.meta().duration_ns = k * kTickNs;
  if (!rec.close()) return fail(1, "failed to finish writing " + o.out_dir);
  if (!o.save_models_dir.empty()) {
    if (!app::make_dirs(o.save_models_dir)) return fail(1, "cannot create " + o.save_models_dir);
    const std::string p = o.save_models_dir + "/slip.model";
    if (sys->regressor().save(p.c_str()) != Status::Ok) return fail(1, p + ": " + sys->regressor().last_error());
  }

  SitlSummary s;
  s.reached_goal = reached;
  s.stuck = stuck;
  s.time_s = static_cast<double>(reached_tick >= 0 ? reached_tick : k) * 0.01;
  s.distance_m = rov.distance_m();
  s.mean_slip_x_pct = rov.mean_slip_x_pct();
  s.max_slip_x_pct = rov.max_slip_x_pct();
  s.replans = sys->planner().replans();
  s.deadline_overruns = sys->scheduler().deadline_overruns();
  s.heap_allocations_after_init = heap_after;
  s.end_reason = end_reason;
  const double end_d = std::hypot(goal_x - rov.state().x, goal_y - rov.state().y);
  ground::JsonObject j;
  j.add("version", app::build_version())
      .add("program", "sitl (flight topology closed loop on the simulator)")
      .add("scenario", o.scenario)
      .add("seed", o.seed)
      .add("planner", o.planner)
      .add("pose_source", o.pose_source)
      .add("learning", o.learn)
      .add("planner_memory", o.planner_memory)
      .add("no_answer_nearest", o.no_answer_nearest)
      .add("no_answer_unlearned_worst", o.no_answer_unlearned_worst)
      .add("unlearned_floor_cost", o.unlearned_floor_cost)
      .add("goal_x_m", goal_x)
      .add("goal_y_m", goal_y)
      .add("reached_goal", s.reached_goal)
      .add("stuck", s.stuck)
      .add("end_reason", s.end_reason)
      .add("time_s", s.time_s)
      .add("distance_m", s.distance_m)
      .add("final_distance_to_goal_m", end_d)
      .add("mean_slip_x_pct", s.mean_slip_x_pct)
      .add("max_slip_x_pct", s.max_slip_x_pct)
      .add("replans", s.replans)
      .add("no_path_replans", sys->planner().no_path_plans())
      .add("moves_slip_predicted", sys->planner().moves_predicted())
      .add("moves_slip_lethal", sys->planner().moves_lethal())
      .add("moves_slip_no_answer", sys->planner().moves_no_answer())
      .add("moves_slip_no_answer_bounded", sys->planner().moves_bounded())
      .add("moves_slip_no_answer_bounded_lethal", sys->planner().moves_bounded_lethal())
      .add("moves_slip_no_answer_unlearned", sys->planner().moves_unlearned())
      .add("exits_priced_by_memory", sys->planner().exits_remembered())
      .add("memory_places", static_cast<std::uint64_t>(sys->planner().memory().places()))
      .add("slip_check_limit_pct", fc.navigation.slip_check.limit_pct)
      .add("slip_check_trips", static_cast<std::uint64_t>(sys->slip_check().trips()))
      .add("slip_check_back_outs", sys->slip_check().back_outs())
      .add("slip_check_back_out_timeouts", sys->slip_check().back_out_timeouts())
      .add("cells_priced_slip_hazard", sys->planner().cells_slip_hazard())
      .add("deadline_overruns", s.deadline_overruns)
      .add("heap_allocations_after_init", s.heap_allocations_after_init)
      .add("heap_counting_active", heap::counting_works())
      .add("drive_commands_sent", sys->drive_publisher().stats().commands_sent)
      .add("drive_command_decode_errors", decode_errors)
      .add("stereo_frames", sys->perception().frames_completed())
      .add("steps_measured", sys->learning().steps_measured())
      .add("examples_learned", sys->learning().examples_learned())
      .add("events", sys->events().emitted())
      .add("warnings_or_worse", sys->events().count_at_least(Severity::Warning))
      .add("duration_limit_s", duration_s);
  if (!j.write(o.out_dir + "/summary.json")) return fail(1, "cannot write summary.json");
  char caption[256];
  std::snprintf(caption, sizeof(caption), "%s seed %llu, %s planner: %s, %.0f s, %.1f m, mean slip %.0f%%",
                o.scenario.c_str(), static_cast<unsigned long long>(o.seed), o.planner.c_str(), end_reason.c_str(),
                s.time_s, s.distance_m, s.mean_slip_x_pct);
  write_path_png(o.out_dir + "/path.png", sc, px, py, plans, goal_x, goal_y, caption, reached);
  if (out_summary != nullptr) *out_summary = s;
  return 0;
}

}  // namespace slipnav::sitl
