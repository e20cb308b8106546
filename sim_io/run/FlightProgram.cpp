// The "flight" program of `slipnav run`: FlightSystem (components/flight) on SocketCAN, fed by the
// configured camera source, recording the run in the stream format (docs/formats.md) plus the
// slip predictions and measured steps. See OnboardRun.hpp for the loop around it.
//
// Threads: the flight thread (run_onboard's loop: before_tick + scheduler ticks, armed: no heap)
// and the camera thread (ImageDirCamera: PNG decoding, image/pose recording). They share only the
// StereoHandoff, the PoseSource queue and the CanAnchor, all lock-free single-producer.
// Record directory: stream.yaml, calibration.yaml, can.log (every frame received, candump -L),
// images.csv + images/, pose.txt, slip_predictions.csv, measured_steps.csv, slip.model (learned,
// when online learning is on) and run_onboard's telemetry.csv, events.log, summary.json.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "components/camera_link/CameraLinkMonitor.hpp"
#include "components/flight/FlightSystem.hpp"
#include "components/terrain/TerrainClassifier.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "platform/can/CanLogRecorder.hpp"
#include "platform/can/SocketCanBus.hpp"
#include "sim_io/flight_setup/FlightSetup.hpp"
#include "sim_io/run/AravisRunCamera.hpp"
#include "sim_io/run/CameraSource.hpp"
#include "sim_io/run/ImageDirCamera.hpp"
#include "sim_io/run/OnboardRun.hpp"
#include "sim_io/stream/StreamIo.hpp"

namespace slipnav::run {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr std::size_t kBufferedRecords = 16384;  // predictions between two on_period() writes
constexpr std::size_t kBufferedSteps = 1024;
constexpr std::size_t kCanLogBufferBytes = 256 * 1024;

class FlightSystemProgram final : public FlightProgram {
 public:
  explicit FlightSystemProgram(Clock& clock) : clock_(clock), socket_bus_(clock) {}
  ~FlightSystemProgram() override {
    if (camera_) camera_->stop();
    if (aravis_) aravis_->stop();
  }
  const char* name() const override { return "flight"; }
  Topology& topology() override { return system_->topology(); }
  Scheduler& scheduler() override { return system_->scheduler(); }
  EventLog& events() override { return system_->events(); }
  TelemetryTable& telemetry() override { return system_->telemetry(); }

  bool init(const OnboardContext& ctx, std::string& why) override;
  bool start(const OnboardContext& ctx, std::string& why) override;
  void before_tick(const OnboardContext& ctx) override;
  void on_period(const OnboardContext& ctx) override;
  void on_stop(const OnboardContext& ctx) override;
  void summarize(ground::JsonObject& summary) const override;

 private:
  bool open_outputs(const OnboardContext& ctx, std::string& why);
  void write_outputs();
  void add_aravis_summary(ground::JsonObject& j) const;

  Clock& clock_;
  std::string iface_;
  SocketCanBus socket_bus_;
  CanLogRecorder can_recorder_;
  std::vector<char> can_log_buffer_;
  std::unique_ptr<RecordingCanBus> recording_bus_;
  CanAnchor anchor_;
  std::unique_ptr<AnchoringCanBus> anchoring_bus_;
  setup::FlightTerrain terrain_;  // a texton model or a cascade (thesis ch. 5)
  stream::StereoCalibration calibration_;
  RoverModel rover_;
  StereoCalibration rectify_;
  std::string slip_model_path_;
  std::unique_ptr<FlightSystem> system_;
  StereoHandoff handoff_;
  std::unique_ptr<ImageDirCamera> camera_;
  std::unique_ptr<AravisRunCamera> aravis_;  // camera.source aravis
  CameraLinkMonitor camera_link_;            // its flight-side health (in the topology with aravis)
  WorkBudget camera_link_budget_{0};
  bool camera_stopped_ = false;
  stream::StreamRecorder stream_recorder_;
  stream::PoseWriter own_pose_file_;  // pose.txt from the VoStage's poses (pose.source vo | wheel)
  std::uint64_t pose_write_errors_ = 0;
  bool recording_ = false;
  bool learning_ = true;
  bool navigation_ = false;
  PoseSourceMode pose_source_ = PoseSourceMode::Vo;
  std::string record_dir_;
  std::string startup_note_;
  std::FILE* predictions_csv_ = nullptr;
  std::FILE* steps_csv_ = nullptr;
  setup::OutputDrain outputs_{kBufferedRecords, kBufferedSteps};
  std::string text_;  // output lines being written (ground side)
  std::int64_t start_ns_ = 0;
  std::uint64_t pairs_delivered_ = 0, pairs_unusable_ = 0;
  std::uint64_t predictions_written_ = 0, steps_written_ = 0, output_overflows_ = 0;
  std::uint64_t drain_ticks_ = 0;
  bool slip_model_saved_ = false;
};

bool FlightSystemProgram::init(const OnboardContext& ctx, std::string& why) {
  const config::RoverConfig& cfg = ctx.config;
  if (cfg.tick_hz != 100) {
    why = "key 'tick_hz': the flight topology's rate groups are laid out for a 100 Hz master tick";
    return false;
  }
  if (cfg.can.backend != "socketcan") {
    why = "key 'can.backend': the flight program flies SocketCAN (a recorded log replays with `slipnav replay`)";
    return false;
  }
  if (cfg.camera.source == "v4l2") {
    why = "key 'camera.source': no V4L2 source in this build (GigE Vision cameras: camera.source aravis; "
          "another camera plugs in as a CameraSource, sim_io/run/CameraSource.hpp; docs/deploy.md)";
    return false;
  }
  if (cfg.navigation.enabled && cfg.camera.source == "none") {
    // The planner prices the map the cameras build: without one it would drive blind.
    why = "key 'navigation.enabled': the planner needs a camera (camera.source image_dir or aravis) to map the terrain";
    return false;
  }
  if (cfg.camera.source == "image_dir" && dynamic_cast<MonotonicClock*>(&clock_) == nullptr) {
    why = "key 'camera.source': image_dir plays on the monotonic clock (simulated time: `slipnav replay`)";
    return false;
  }
  if (cfg.models.terrain.empty()) {
    why = "key 'models.terrain': the flight topology needs a terrain classifier model";
    return false;
  }
  if (cfg.models.stereo_calibration.empty()) {
    why = "key 'models.stereo_calibration': the flight topology needs the stereo calibration";
    return false;
  }
  std::string reason;
  if (!setup::load_flight_terrain(cfg.model_path(cfg.models.terrain), terrain_, reason)) {
    why = "key 'models.terrain': " + reason;
    return false;
  }
  std::vector<stream::StreamFault> faults;
  const std::string cal_path = cfg.model_path(cfg.models.stereo_calibration);
  if (!stream::read_calibration(cal_path, calibration_, faults) || calibration_.width <= 0 || calibration_.height <= 0) {
    why = "key 'models.stereo_calibration': " + (faults.empty() ? cal_path + ": unusable" : faults.front().str());
    return false;
  }

  RoverModel& rover = rover_;
  rover.kind = cfg.rover.kind == "differential_drive" ? RoverModel::Kind::DifferentialDrive : RoverModel::Kind::RockerBogie6;
  rover.wheel_count = cfg.rover.wheel_count;
  rover.wheel_radius_m = cfg.rover.wheel_radius_m;
  rover.track_width_m = cfg.rover.track_width_m;
  rover.wheelbase_m = cfg.rover.wheelbase_m;
  rover.ticks_per_rev = static_cast<std::uint32_t>(cfg.rover.ticks_per_rev);
  FlightConfig fc;
  setup::configure_flight(fc, rover, calibration_, cfg.camera.channels, terrain_.texton(), rectify_);
  if (!cfg.models.slip.empty()) {
    slip_model_path_ = cfg.model_path(cfg.models.slip);
    fc.regressor.model_path = slip_model_path_.c_str();
  }
  learning_ = cfg.models.learn_online;
  (void)parse_pose_source(cfg.pose.source.c_str(), &fc.pose_source);  // validated: vo | wheel | stream
  pose_source_ = fc.pose_source;
  fc.learning = learning_;
  // navigation: the planner plans to the goal, the follower's commands leave as DRIVE_CMD.
  const config::NavigationKeys& nav = cfg.navigation;
  navigation_ = nav.enabled;
  fc.command_drive = nav.enabled;
  fc.navigation.enabled = nav.enabled;
  if (nav.enabled) {
    fc.navigation.planner.has_goal = true;
    fc.navigation.planner.goal_x_m = nav.goal_x_m;
    fc.navigation.planner.goal_y_m = nav.goal_y_m;
    fc.navigation.follower.max_speed_mps = nav.max_speed_mps;
    fc.navigation.slip_check.limit_pct = nav.slip_check_pct;
  }

  // CAN: SocketCAN, then (recording) every received frame to can.log, then the playback anchor.
  iface_ = cfg.can.interface;
  SocketCanConfig sc;
  sc.iface = iface_.c_str();
  sc.rcvbuf_bytes = 1 << 20;  // ~2 s of the rover bus: a stalled tick never overflows the socket
  const Status opened = socket_bus_.open(sc);
  if (opened == Status::IoError || opened == Status::Unsupported) {
    startup_note_ = "can.interface: " +
                    (opened == Status::Unsupported ? "this kernel has no SocketCAN (can module) yet"
                                                   : "interface " + iface_ + " is not there yet") +
                    ": the bus stays down and is reopened when it appears";
  } else if (opened != Status::Ok) {
    why = "key 'can.interface': cannot open SocketCAN interface '" + iface_ + "': " + to_string(opened);
    return false;
  }
  record_dir_ = ctx.record_dir;
  recording_ = !record_dir_.empty();
  CanBus* bus = &socket_bus_;
  if (recording_) {
    can_log_buffer_.assign(kCanLogBufferBytes, 0);
    const std::string can_log = record_dir_ + "/can.log";
    if (can_recorder_.open(can_log.c_str(), can_log_buffer_.data(), can_log_buffer_.size()) != Status::Ok) {
      why = "key 'record.out_dir': cannot write " + can_log;
      return false;
    }
    recording_bus_ = std::make_unique<RecordingCanBus>(*bus, can_recorder_, iface_.c_str());
    bus = recording_bus_.get();
  }
  anchoring_bus_ = std::make_unique<AnchoringCanBus>(*bus, anchor_);

  system_ = std::make_unique<FlightSystem>(clock_, *anchoring_bus_, terrain_.flown(), fc);
  if (cfg.camera.source == "aravis") {
    aravis_ = AravisRunCamera::make(clock_, handoff_);
    if (!aravis_) {
      why = "key 'camera.source': this build has no Aravis (GigE Vision) camera source (built without libaravis-dev)";
      return false;
    }
    // Stale after five frame periods without a pair (at least half a second).
    const double stale_s = std::max(0.5, 5.0 / cfg.camera.frame_rate_hz);
    camera_link_.watch(&aravis_->status(), static_cast<std::int64_t>(stale_s * 1e9));
    if (system_->topology().add(camera_link_) != Status::Ok) {
      why = "camera link monitor wiring failed";
      return false;
    }
  }
  const Status init = system_->init(static_cast<std::size_t>(cfg.arena_bytes));
  if (init != Status::Ok) {
    const Component* failed = system_->topology().failed_component();
    why = std::string("init failed in ") + (failed != nullptr ? failed->name() : "wiring") + ": " + to_string(init);
    if (failed == &system_->regressor()) {
      why = "key 'models.slip': " + why + " (" + system_->regressor().last_error() + ")";
    } else if (init == Status::CapacityExceeded) {
      why += " (key 'arena_bytes' is " + std::to_string(cfg.arena_bytes) + ")";
    }
    return false;
  }
  if (!handoff_.init(fc.image_width, fc.image_height, fc.image_channels)) {
    why = "key 'models.stereo_calibration': image size " + std::to_string(fc.image_width) + "x" +
          std::to_string(fc.image_height) + " unusable";
    return false;
  }
  if (cfg.camera.source == "image_dir") {
    camera_ = std::make_unique<ImageDirCamera>(clock_, handoff_, system_->pose_input(), anchor_);
    const auto sync = cfg.camera.sync == "none" ? ImageDirCamera::Sync::None : ImageDirCamera::Sync::FirstCanFrame;
    if (!camera_->open(cfg.camera.image_dir, sync, reason)) {
      why = "key 'camera.image_dir': " + reason;
      return false;
    }
    if (fc.pose_source != PoseSourceMode::Stream) {
      camera_->set_publish_poses(false);
      // The rover is told where it starts (the stream's first pose), then makes its own poses.
      if (camera_->first_pose() != nullptr) system_->set_start_pose(*camera_->first_pose());
    }
  }
  if (aravis_) {
    std::string note;
    if (!aravis_->open(cfg.camera, why, note)) return false;
    if (!note.empty()) startup_note_ += (startup_note_.empty() ? "" : "; ") + note;
  }
  return !recording_ || open_outputs(ctx, why);
}

bool FlightSystemProgram::open_outputs(const OnboardContext& ctx, std::string& why) {
  stream::StreamMeta meta;
  meta.source = camera_ ? "rover (image_dir playback)" : (aravis_ ? "rover (aravis gige vision)" : "rover");
  meta.start_ns = clock_.now_ns();
  // pose.source vo | wheel: the recording's pose.txt is the rover's own poses (the VoStage's, written
  // here from the flight thread's drain), not the camera's playback.
  const bool own_poses = pose_source_ != PoseSourceMode::Stream;
  if (own_poses) {
    meta.pose_source = pose_source_ == PoseSourceMode::Vo ? "visual_odometry" : "wheel_odometry";
  } else {
    meta.pose_source = camera_ ? "playback" : "visual_odometry";
  }
  meta.rover = rover_;
  meta.can_interface = iface_;
  meta.camera.rate_hz = aravis_ ? ctx.config.camera.frame_rate_hz : ctx.config.camera.rate_hz;
  meta.camera.width = handoff_.width();
  meta.camera.height = handoff_.height();
  meta.camera.channels = handoff_.channels();
  stream_recorder_.set_external_can_log(true);
  stream_recorder_.set_external_pose_file(own_poses);
  std::string err;
  if (!stream_recorder_.open(record_dir_, meta, calibration_, &err)) {
    why = "key 'record.out_dir': " + err;
    return false;
  }
  if (own_poses && !own_pose_file_.open(record_dir_ + "/pose.txt", meta.pose_source)) {
    why = "key 'record.out_dir': cannot write pose.txt in " + record_dir_;
    return false;
  }
  if (camera_) camera_->set_recorder(&stream_recorder_);
  if (aravis_) aravis_->set_recorder(&stream_recorder_);
  predictions_csv_ = std::fopen((record_dir_ + "/slip_predictions.csv").c_str(), "w");
  steps_csv_ = std::fopen((record_dir_ + "/measured_steps.csv").c_str(), "w");
  if (predictions_csv_ == nullptr || steps_csv_ == nullptr) {
    why = "key 'record.out_dir': cannot write slip_predictions.csv / measured_steps.csv in " + record_dir_;
    return false;
  }
  // The columns of `slipnav replay`'s files (slip_predictions.csv without its truth columns).
  std::fprintf(predictions_csv_, "%s\n", setup::prediction_csv_header(terrain_.texton()).c_str());
  std::fputs(setup::measured_steps_csv_header(), steps_csv_);
  return true;
}

bool FlightSystemProgram::start(const OnboardContext& ctx, std::string& why) {
  (void)ctx;
  start_ns_ = clock_.now_ns();
  if (!startup_note_.empty()) std::fprintf(stderr, "slipnav run: %s\n", startup_note_.c_str());
  if (aravis_ && !aravis_->start(why)) return false;
  return !camera_ || camera_->start(why);
}

void FlightSystemProgram::before_tick(const OnboardContext& ctx) {
  (void)ctx;
  int slot = -1;
  std::int64_t stamp_ns = 0;
  while (handoff_.take(slot, stamp_ns)) {
    if (stamp_ns >= 0) {
      ++pairs_delivered_;
      if (aravis_) camera_link_.on_pair(stamp_ns, clock_.now_ns());
      (void)system_->on_stereo_pair(stamp_ns, handoff_.left_view(slot), handoff_.right_view(slot));  // refusals counted there
    } else {
      ++pairs_unusable_;
    }
    handoff_.release(slot);
  }
  if (aravis_ && !camera_stopped_) {  // after stop() the silence is ours, not the link's
    CycleContext cc;
    cc.tick = system_->scheduler().ticks();
    cc.now_ns = clock_.now_ns();
    cc.budget = &camera_link_budget_;
    camera_link_.step(cc);
  }
  if (!outputs_.drain(*system_)) ++output_overflows_;
}

void FlightSystemProgram::write_outputs() {
  // Ground side (disarmed): the text is built in a reused string and written in one go.
  text_.clear();
  for (const PredictionRecord& e : outputs_.records()) {
    setup::PredictionFields f;
    f.stamp_ns = e.stamp_ns;
    f.cell_x_m = e.cell_x_m;
    f.cell_y_m = e.cell_y_m;
    f.range_m = e.range_m;
    f.p = e.p;
    f.best_class = e.best_class;
    f.pitch_deg = static_cast<double>(e.pitch_rad) * kRadToDeg;
    f.roll_deg = static_cast<double>(e.roll_rad) * kRadToDeg;
    f.known = e.known;
    f.slip_x_pct = e.slip_x_pct;
    f.slip_yaw_pct = e.slip_yaw_pct;
    f.sigma_x_pct = e.sigma_x_pct;
    setup::append_prediction_fields(text_, f, terrain_.texton());
    text_ += '\n';
  }
  if (predictions_csv_ != nullptr) {
    std::fwrite(text_.data(), 1, text_.size(), predictions_csv_);
    std::fflush(predictions_csv_);
    predictions_written_ += outputs_.records().size();
  }
  text_.clear();
  for (const MeasuredStep& m : outputs_.steps()) setup::append_measured_step(text_, m, terrain_.texton());
  if (steps_csv_ != nullptr) {
    std::fwrite(text_.data(), 1, text_.size(), steps_csv_);
    std::fflush(steps_csv_);
    steps_written_ += outputs_.steps().size();
  }
  for (const Pose3& p : outputs_.vo_poses()) {
    if (own_pose_file_.is_open() && !own_pose_file_.write(p)) ++pose_write_errors_;
  }
  outputs_.clear();
}

void FlightSystemProgram::on_period(const OnboardContext& ctx) {
  (void)ctx;
  write_outputs();
  if (recording_) (void)can_recorder_.flush();
}

void FlightSystemProgram::on_stop(const OnboardContext& ctx) {
  if (camera_) camera_->stop();
  if (aravis_) aravis_->stop();
  camera_stopped_ = true;
  // Drain: every pair already published and every CAN frame already in the socket is processed
  // (ticks keep running, armed) until perception has made no progress for one second, at most 10 s.
  Scheduler& sched = system_->scheduler();
  const auto hz = static_cast<std::uint64_t>(ctx.config.tick_hz);
  const std::uint64_t first = sched.ticks();
  std::uint64_t last_progress = first;
  std::uint64_t progress = ~0ull;
  heap::arm_this_thread();
  while (sched.ticks() - first < 10 * hz) {
    before_tick(ctx);
    sched.run_next_tick();
    const std::uint64_t p = system_->perception().frames_completed() + system_->perception().pairs_dropped() +
                            pairs_delivered_ + socket_bus_.stats().rx_frames;
    if (p != progress) {
      progress = p;
      last_progress = sched.ticks();
    }
    if (sched.ticks() - last_progress >= hz) break;
    if (outputs_.records().size() > kBufferedRecords / 2) {
      heap::disarm_this_thread();
      write_outputs();
      heap::arm_this_thread();
    }
  }
  heap::disarm_this_thread();
  drain_ticks_ = sched.ticks() - first;
  write_outputs();
  if (predictions_csv_ != nullptr) std::fclose(predictions_csv_);
  if (steps_csv_ != nullptr) std::fclose(steps_csv_);
  predictions_csv_ = steps_csv_ = nullptr;
  if (recording_) {
    (void)can_recorder_.close();
    stream_recorder_.meta().duration_ns = clock_.now_ns() - stream_recorder_.meta().start_ns;
    (void)stream_recorder_.close();
    if (own_pose_file_.is_open() && !own_pose_file_.close()) ++pose_write_errors_;
    if (learning_) {
      slip_model_saved_ = system_->regressor().save((record_dir_ + "/slip.model").c_str()) == Status::Ok;
    }
  }
  socket_bus_.close();
}

void FlightSystemProgram::summarize(ground::JsonObject& j) const {
  FlightSystem& s = *system_;
  const CanBusStats& bus = socket_bus_.stats();
  j.add("can_interface", iface_)
      .add("can_rx_frames", bus.rx_frames)
      .add("can_rx_dropped", bus.rx_dropped)
      .add("can_rx_errors", bus.rx_errors)
      .add("can_kernel_drops", socket_bus_.socket_stats().kernel_drops)
      .add("can_reopens", socket_bus_.socket_stats().reopens)
      .add("can_stamps_clamped", socket_bus_.socket_stats().stamps_clamped)
      .add("can_frames_recorded", can_recorder_.stats().frames)
      .add("can_frames_record_lost", can_recorder_.stats().frames_lost);
  if (camera_) {
    const CameraStats& c = camera_->stats();
    j.add("camera_source", camera_->name())
        .add("camera_images_in_stream", static_cast<std::uint64_t>(camera_->images_in_stream()))
        .add("camera_poses_in_stream", static_cast<std::uint64_t>(camera_->poses_in_stream()))
        .add("camera_anchored", camera_->anchored())
        .add("camera_offset_ns", camera_->offset_ns())
        .add("camera_pairs_published", c.pairs_published.load())
        .add("camera_pairs_dropped", c.pairs_dropped.load())
        .add("camera_decode_errors", c.decode_errors.load())
        .add("camera_poses_published", c.poses_published.load())
        .add("camera_poses_dropped", c.poses_dropped.load())
        .add("camera_pairs_recorded", c.pairs_recorded.load())
        .add("camera_record_errors", c.record_errors.load())
        .add("camera_finished", c.finished.load());
  } else if (aravis_) {
    add_aravis_summary(j);
  } else {
    j.add("camera_source", "none");
  }
  j.add("pairs_delivered", pairs_delivered_)
      .add("pairs_unusable", pairs_unusable_)
      .add("pairs_without_pose", s.pairs_without_pose())
      .add("pairs_rejected", s.pairs_rejected())
      .add("stereo_frames", s.perception().frames_completed())
      .add("perception_pairs_dropped", s.perception().pairs_dropped())
      .add("images_received", s.index().images_received())
      .add("images_processed", s.index().images_processed())
      .add("cells_classified", s.index().cells_classified())
      .add("steps_measured", s.learning().steps_measured())
      .add("steps_without_vo", s.learning().steps_without_vo())
      .add("steps_weak_vo", s.learning().steps_weak_vo())
      .add("examples_learned", s.learning().examples_learned())
      .add("learning", learning_)
      .add("pose_source", to_string(pose_source_));
  if (pose_source_ != PoseSourceMode::Stream) {
    j.add("vo_pairs_offered", s.vo().pairs_offered())
        .add("vo_poses", s.vo().poses_vo())
        .add("vo_poses_dead_reckoned", s.vo().poses_dead_reckoned())
        .add("vo_poses_recorded", static_cast<std::uint64_t>(own_pose_file_.written()))
        .add("vo_pose_records_dropped", s.vo_pose_records().dropped())
        .add("vo_pose_write_errors", pose_write_errors_)
        .add("vo_failures", s.vo().engine().counters().failures);
  }
  j.add("navigation", navigation_);
  if (navigation_) {
    const DrivePublisherStats& d = s.drive_publisher().stats();
    j.add("planner_replans", s.planner().replans())
        .add("planner_no_path_plans", s.planner().no_path_plans())
        .add("drive_commands_sent", d.commands_sent)
        .add("drive_send_failures", d.send_failures)
        .add("drive_timeouts", d.timeouts)
        .add("slip_check_trips", static_cast<std::uint64_t>(s.slip_check().trips()));
  }
  j.add("slip_model_fields", static_cast<std::uint64_t>(system_->regressor().total_fields()))
      .add("slip_model_saved", slip_model_saved_)
      .add("predictions_logged", predictions_written_)
      .add("measured_steps_logged", steps_written_)
      .add("output_buffer_overflows", output_overflows_)
      .add("drain_ticks", drain_ticks_)
      .add("arena_bytes_used", static_cast<std::uint64_t>(system_->topology().arena().used_bytes()))
      .add("terrain_classifier_bytes", static_cast<std::uint64_t>(terrain_.arena.used_bytes()));
}

void FlightSystemProgram::add_aravis_summary(ground::JsonObject& j) const {
  const CameraStats& c = aravis_->stats();
  const camera::StereoStatus& st = aravis_->status();
  j.add("camera_source", aravis_->name())
      .add("camera_pairs_published", c.pairs_published.load())
      .add("camera_pairs_dropped", st.pairs_dropped.load())
      .add("camera_pairs_recorded", c.pairs_recorded.load())
      .add("camera_record_errors", c.record_errors.load())
      .add("camera_pair_max_skew_ns", st.max_abs_skew_ns.load())
      .add("camera_pairs_handed_over", camera_link_.pairs())
      .add("camera_stamps_not_rising", camera_link_.stamps_not_rising())
      .add("camera_stale_events", camera_link_.stale_events())
      .add("camera_recoveries", camera_link_.recoveries())
      .add("camera_longest_outage_ns", camera_link_.longest_outage_ns())
      .add("camera_max_pair_gap_ns", camera_link_.max_gap_ns())
      .add("camera_stale_at_end", camera_link_.stale())
      .add("camera_latency_p50_ns", camera_link_.latency_quantile_ns(0.5))
      .add("camera_latency_p95_ns", camera_link_.latency_quantile_ns(0.95))
      .add("camera_latency_max_ns", camera_link_.latency_max_ns())
      .add("camera_latency_mean_ns", camera_link_.latency_mean_ns());
  const char* side_name[2] = {"left", "right"};
  for (int i = 0; i < 2; ++i) {
    const camera::SideStatus& s = st.side[i];
    const std::string p = std::string("camera_") + side_name[i] + "_";
    j.add(p + "state", camera::to_string(static_cast<camera::LinkState>(s.state.load())))
        .add(p + "connects", s.connects.load())
        .add(p + "losses", s.losses.load())
        .add(p + "connect_failures", s.connect_failures.load())
        .add(p + "frames", s.frames.load())
        .add(p + "frames_incomplete", s.frames_incomplete.load())
        .add(p + "format_mismatches", s.format_mismatches.load())
        .add(p + "packets_resent", s.packets_resent.load())
        .add(p + "packets_missing", s.packets_missing.load())
        .add(p + "buffer_underruns", s.buffer_underruns.load())
        .add(p + "host_stamped", s.host_stamped.load())
        .add(p + "clock_resets", s.clock_resets.load())
        .add(p + "clock_offset_ns", s.clock_offset_ns.load())
        .add(p + "unpaired", st.unpaired[i].load())
        .add(p + "stamp_regressions", st.stamp_regressions[i].load());
  }
}

}  // namespace

std::unique_ptr<FlightProgram> make_flight_program(const config::RoverConfig& config, Clock& clock) {
  (void)config;
  return std::make_unique<FlightSystemProgram>(clock);
}

}  // namespace slipnav::run
