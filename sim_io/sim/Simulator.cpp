#include "sim_io/sim/Simulator.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "platform/rover_can/RoverMessages.hpp"
#include "sim_io/sim/Prng.hpp"
#include "sim_io/sim/SimRover.hpp"
#include "sim_io/stream/StreamIo.hpp"

namespace slipnav::sim {

namespace {
constexpr std::int64_t kTickNs = SimRover::kTickNs;
constexpr int kCommandDivider = 5;          // 20 Hz drive commands
constexpr int kPoseDivider = 10;            // 10 Hz pose.txt (plus every image stamp)
constexpr double kPi = 3.14159265358979323846;

double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

void write_u16_png(const std::string& path, const Terrain& t) {
  cv::Mat m(t.ny, t.nx, CV_16U);
  for (int j = 0; j < t.ny; ++j) {
    for (int i = 0; i < t.nx; ++i) {
      const double v = std::lround(t.height[static_cast<std::size_t>(j) * t.nx + i] * 1000.0) + 32768.0;
      m.at<std::uint16_t>(j, i) = static_cast<std::uint16_t>(std::clamp(v, 0.0, 65535.0));
    }
  }
  cv::imwrite(path, m);
}

}  // namespace

bool write_truth_terrain(const std::string& dir, const Scenario& sc, const std::vector<ClassTexture>& tex) {
  const Terrain& t = sc.terrain;
  write_u16_png(dir + "/height.png", t);
  cv::Mat cls(t.ny, t.nx, CV_8U, const_cast<std::uint8_t*>(t.cls.data()));
  cv::imwrite(dir + "/class_map.png", cls);
  std::FILE* f = std::fopen((dir + "/terrain.yaml").c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "# truth terrain (docs/formats.md)\nformat_version: 1\nscenario: %s\n", sc.name.c_str());
  std::fprintf(f, "cells_x: %d\ncells_y: %d\nresolution_m: %.17g\norigin_x_m: %.17g\norigin_y_m: %.17g\n", t.nx, t.ny,
               t.res_m, t.origin_x, t.origin_y);
  std::fprintf(f, "height_png: height.png\nheight_scale_m: 0.001\nheight_offset: 32768\n");
  std::fprintf(f, "class_png: class_map.png\nslopes: slopes.csv\nslope_cell_m: 0.4\n");
  std::fprintf(f, "# pixel (col i, row j) = cell centre (origin_x + (i+0.5) res, origin_y + (j+0.5) res); row 0 = min y\n");
  std::fclose(f);
  f = std::fopen((dir + "/classes.csv").c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "id,name,soil,phi_deg,c_kpa,K_mm,n,kc,kphi,p50_deg,width_deg,flat_pct,down_k,lat_k,yaw_k,noise_pct,texture\n");
  for (std::size_t c = 0; c < t.classes.size(); ++c) {
    const TerrainClass& k = t.classes[c];
    std::fprintf(f, "%zu,%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6f,%.6f,%.6g,%.6f,%.6f,%.6f,%.6g,%s\n", c, k.name.c_str(),
                 k.soil.name.c_str(), k.soil.phi_deg, k.soil.c_kpa, k.soil.K_mm, k.soil.n, k.soil.kc, k.soil.kphi,
                 k.slip.p50_deg, k.slip.width_deg, k.slip.flat_pct, k.slip.down_k, k.slip.lat_k, k.slip.yaw_k,
                 k.slip.noise_pct, tex[c].source.c_str());
  }
  std::fclose(f);
  // Slopes per 0.4 m cell: gradient over the cell's rover-sized neighbourhood, majority class.
  f = std::fopen((dir + "/slopes.csv").c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "ix,iy,x_m,y_m,class,dzdx,dzdy,slope_deg,height_m\n");
  const double cell = 0.4;
  const int n = static_cast<int>(std::lround(t.size_x() / cell));
  const int per = static_cast<int>(std::lround(cell / t.res_m));
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      const double x = t.origin_x + (ix + 0.5) * cell, y = t.origin_y + (iy + 0.5) * cell;
      int count[256] = {};
      for (int j = iy * per; j < (iy + 1) * per && j < t.ny; ++j) {
        for (int i = ix * per; i < (ix + 1) * per && i < t.nx; ++i) ++count[t.cls[static_cast<std::size_t>(j) * t.nx + i]];
      }
      const int best = static_cast<int>(std::max_element(count, count + 256) - count);
      double gx, gy;
      t.gradient(x, y, cell, gx, gy);
      std::fprintf(f, "%d,%d,%.3f,%.3f,%d,%.6f,%.6f,%.4f,%.4f\n", ix, iy, x, y, best, gx, gy,
                   std::atan(std::hypot(gx, gy)) * 180.0 / kPi, t.height_at(x, y));
    }
  }
  std::fclose(f);
  f = std::fopen((dir + "/waypoints.csv").c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "x_m,y_m\n");
  for (std::size_t k = 0; k < sc.waypoints_x.size(); ++k) std::fprintf(f, "%.6f,%.6f\n", sc.waypoints_x[k], sc.waypoints_y[k]);
  std::fclose(f);
  return true;
}

stream::StereoCalibration rig_calibration(const StereoRig& rig) {
  const PinholeCamera cam = rig.camera();
  stream::StereoCalibration cal;
  cal.width = cam.width;
  cal.height = cam.height;
  const double K[9] = {cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1};
  std::copy(K, K + 9, cal.K1);
  std::copy(K, K + 9, cal.K2);
  cal.T[0] = -rig.baseline_m;
  cal.rover_from_left = rig.rover_from_left();
  cal.rover_from_right = rig.rover_from_right();
  return cal;
}

const char* steps_csv_header() {
  return "step,start_ns,end_ns,valid,x_m,y_m,yaw_rad,pitch_rad,roll_rad,class,cmd_forward_m,pred_x_m,pred_y_m,"
         "pred_yaw_rad,act_x_m,act_y_m,act_yaw_rad,slip_x_pct,slip_y_pct,slip_yaw_pct,model_slip_x_pct,"
         "model_slip_y_pct,model_slip_yaw_pct\n";
}

namespace {

// Shifts every texel of the full-resolution level and rebuilds the mips.
void apply_tint(ClassTexture& t, const double tint_bgr[3]) {
  if (t.levels.empty()) return;
  std::vector<std::uint8_t>& px = t.levels[0].bgr;
  for (std::size_t i = 0; i < px.size(); ++i) {
    const double v = px[i] + tint_bgr[i % 3];
    px[i] = static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
  }
  t.levels.resize(1);
  build_mips(t);
}

}  // namespace

std::vector<ClassTexture> make_textures(const Scenario& sc, const std::string& textures_dir, std::uint64_t seed,
                                        std::string* log) {
  std::vector<ClassTexture> out;
  for (std::size_t c = 0; c < sc.terrain.classes.size(); ++c) {
    const TerrainClass& k = sc.terrain.classes[c];
    ClassTexture t;
    std::string why;
    if (!textures_dir.empty() && make_photo_texture(textures_dir, k.name, seed + c, t, &why)) {
      out.push_back(std::move(t));
      continue;
    }
    if (!textures_dir.empty() && log != nullptr) *log += "textures: " + why + "; using procedural\n";
    out.push_back(make_procedural_texture(k.style, seed + c * 101));
    if (k.tint_bgr[0] != 0 || k.tint_bgr[1] != 0 || k.tint_bgr[2] != 0) apply_tint(out.back(), k.tint_bgr);
  }
  return out;
}

bool simulate(const SimConfig& cfg, SimResult& res) {
  res = SimResult{};
  Scenario sc;
  if (!make_scenario(cfg.scenario, cfg.seed, sc)) {
    res.error = "unknown scenario '" + cfg.scenario + "' (known: " + scenario_names() + ")";
    return false;
  }
  if (!(cfg.duration_s > 0) || cfg.duration_s > 3600 || !(cfg.camera_hz > 0) || cfg.camera_hz > 100) {
    res.error = "duration_s must be in (0, 3600] and camera_hz in (0, 100]";
    return false;
  }
  const int cam_div = std::max(1, static_cast<int>(std::lround(100.0 / cfg.camera_hz)));
  RoverModel rover = cfg.rover;
  if (rover.kind == RoverModel::Kind::DifferentialDrive) rover.wheel_count = 2;
  else rover.wheel_count = 6;
  const double speed = cfg.speed_mps > 0 ? cfg.speed_mps : sc.speed_mps;

  std::string tex_log;
  const std::vector<ClassTexture> textures = make_textures(sc, cfg.textures_dir, cfg.seed, &tex_log);
  if (!tex_log.empty()) std::fprintf(stderr, "%s", tex_log.c_str());
  Renderer renderer(sc.terrain, textures, sc.earth, cfg.seed);

  stream::StreamMeta meta;
  meta.source = "simulator";
  meta.scenario = sc.name;
  meta.seed = cfg.seed;
  meta.start_ns = cfg.start_ns;
  meta.pose_source = cfg.vo_drift_pct > 0 ? "vo_like_drift" : "ground_truth";
  meta.rover = rover;
  meta.camera.rate_hz = 100.0 / cam_div;
  meta.camera.width = cfg.rig.width;
  meta.camera.height = cfg.rig.height;
  meta.camera.channels = 3;
  meta.imu.rate_hz = 100;
  meta.encoders.rate_hz = 100;
  meta.has_goal = sc.has_goal;
  meta.goal_x_m = sc.goal_x;
  meta.goal_y_m = sc.goal_y;
  meta.has_truth = true;
  for (const TerrainClass& c : sc.terrain.classes) meta.class_names.push_back(c.name);

  const PinholeCamera cam = cfg.rig.camera();
  const stream::StereoCalibration cal = rig_calibration(cfg.rig);

  stream::StreamRecorder rec;
  rec.set_png_compression(cfg.png_compression);
  if (!rec.open(cfg.out_dir, meta, cal, &res.error)) return false;
  const std::string truth_dir = cfg.out_dir + "/truth";
  if (::mkdir(truth_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    res.error = "cannot create " + truth_dir;
    return false;
  }
  if (!write_truth_terrain(truth_dir, sc, textures)) {
    res.error = "cannot write " + truth_dir;
    return false;
  }
  std::FILE* steps = std::fopen((truth_dir + "/steps.csv").c_str(), "w");
  if (steps == nullptr) {
    res.error = "cannot write truth/steps.csv";
    return false;
  }
  std::fprintf(steps, "%s", steps_csv_header());

  Rng img_noise(cfg.seed * 31 + 7);
  SimRover sim(sc, rover, cfg.seed);
  std::uint8_t cmd_counter = 0;
  std::size_t wp = 0;
  bool stopped = false;
  std::size_t step_index = 0;

  std::vector<std::uint8_t> left_buf(static_cast<std::size_t>(cam.width) * cam.height * 3),
      right_buf(left_buf.size());
  const ImageU8 left{left_buf.data(), cam.width, cam.height, cam.width * 3, 3};
  const ImageU8 right{right_buf.data(), cam.width, cam.height, cam.width * 3, 3};

  const std::int64_t n_ticks = static_cast<std::int64_t>(std::llround(cfg.duration_s * 100.0));
  std::size_t enc_errors = 0;
  double march_sum = 0;
  for (std::int64_t k = 0; k <= n_ticks; ++k) {
    const std::int64_t t_ns = cfg.start_ns + k * kTickNs;
    // ---- drive command (20 Hz), from the state now; quantised by the codec as the rover gets it
    if (k % kCommandDivider == 0 && k < n_ticks) {
      const RoverTruthState& st = sim.state();
      double v = 0, w = 0;
      if (!stopped && !sc.waypoints_x.empty()) {
        double dx = sc.waypoints_x[wp] - st.x, dy = sc.waypoints_y[wp] - st.y;
        // A rover that makes no progress for 5 s (slip above 85%) gives up on this waypoint.
        const bool stuck = sim.making_no_progress();
        if (stuck) sim.reset_progress();
        if (std::hypot(dx, dy) < 0.6 || stuck) {
          if (wp + 1 < sc.waypoints_x.size()) ++wp;
          else if (sc.loop) wp = 0;
          else stopped = true;
          dx = sc.waypoints_x[wp] - st.x;
          dy = sc.waypoints_y[wp] - st.y;
        }
        if (!stopped) {
          const double e = wrap_pi(std::atan2(dy, dx) - st.yaw);
          w = std::clamp(0.8 * e, -0.25, 0.25);
          v = speed * std::clamp(std::cos(e), 0.25, 1.0);
        }
      }
      rover_can::DriveCommandMsg m;
      m.forward_mps = v;
      m.yaw_rate_rad_s = w;
      m.step_id = static_cast<std::uint16_t>(step_index & 0xFFFF);
      m.mode = stopped ? rover_can::DriveMode::Stop : rover_can::DriveMode::Drive;
      m.counter = cmd_counter;
      cmd_counter = static_cast<std::uint8_t>((cmd_counter + 1) & 0x0F);
      CanFrame f;
      rover_can::DriveCommandMsg q;
      if (ok(rover_can::encode_drive_command(m, f)) && ok(rover_can::decode_drive_command(f, q))) {
        f.stamp_ns = t_ns;
        rec.record_can(f);
        sim.set_command(q.forward_mps, q.yaw_rate_rad_s);
      } else {
        ++enc_errors;
      }
    }
    CanFrame frames[SimRover::kMaxFrames];
    const int nf = sim.sensor_frames(k, t_ns, frames);
    for (int i = 0; i < nf; ++i) rec.record_can(frames[i]);
    // ---- stereo pair and slip step boundary
    const bool image_now = k % cam_div == 0;
    if (image_now) {
      sim.image_boundary(t_ns, steps);
      step_index = sim.steps();
      if (cfg.render_images) {
        const Pose3 wr = sim.true_pose(t_ns);
        const auto t0 = std::chrono::steady_clock::now();
        renderer.render(wr.compose(cal.rover_from_left), cam, left, img_noise, cfg.rig.noise_sigma);
        march_sum += renderer.mean_steps();
        renderer.render(wr.compose(cal.rover_from_right), cam, right, img_noise, cfg.rig.noise_sigma);
        march_sum += renderer.mean_steps();
        res.render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!rec.record_images(t_ns, left, right)) {
          res.error = "cannot write images in " + cfg.out_dir;
          std::fclose(steps);
          return false;
        }
        ++res.images;
      }
    }
    if (image_now || k % kPoseDivider == 0) rec.record_pose(sim.drifted_pose(t_ns));
    if (k == n_ticks) break;
    sim.advance(cfg.vo_drift_pct);
  }
  std::fclose(steps);
  enc_errors += sim.encode_errors();
  res.distance_m = sim.distance_m();
  res.max_slip_x_pct = sim.max_slip_x_pct();
  res.can_frames = rec.can_frames_written();
  res.steps = sim.steps();
  res.mean_slip_x_pct = sim.mean_slip_x_pct();
  res.mean_march_steps = res.images > 0 ? march_sum / (2.0 * static_cast<double>(res.images)) : 0;
  if (enc_errors > 0) {
    res.error = std::to_string(enc_errors) + " CAN messages failed to encode (value out of range)";
    return false;
  }
  rec.meta().duration_ns = n_ticks * kTickNs;
  if (!rec.close()) {
    res.error = "failed to finish writing " + cfg.out_dir;
    return false;
  }
  return true;
}

}  // namespace slipnav::sim
