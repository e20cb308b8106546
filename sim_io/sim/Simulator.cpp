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
#include "sim_io/stream/StreamIo.hpp"

namespace slipnav::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;
constexpr std::int64_t kTickNs = 10000000;  // 100 Hz physics, encoders and IMU
constexpr int kCommandDivider = 5;          // 20 Hz drive commands
constexpr int kPoseDivider = 10;            // 10 Hz pose.txt (plus every image stamp)

double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

Eigen::Matrix3d attitude(double yaw, double pitch_up, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-pitch_up, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

struct RoverTruthState {
  double x = 0, y = 0, yaw = 0;
  double pitch = 0, roll = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

// Ground contact: height averaged over the footprint, attitude from the rover-sized gradient.
void settle(const Terrain& t, RoverTruthState& s) {
  double gx, gy;
  t.gradient(s.x, s.y, 0.3, gx, gy);
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  s.pitch = std::atan(gx * c + gy * sn);
  s.roll = std::atan(-gx * sn + gy * c);
  const double z = 0.2 * (t.height_at(s.x, s.y) + t.height_at(s.x + 0.3, s.y) + t.height_at(s.x - 0.3, s.y) +
                          t.height_at(s.x, s.y + 0.3) + t.height_at(s.x, s.y - 0.3));
  s.p = Eigen::Vector3d(s.x, s.y, z);
  s.R = attitude(s.yaw, s.pitch, s.roll);
}

struct StepStart {
  std::int64_t stamp_ns = 0;
  RoverTruthState state;
  double cmd_forward_m = 0;   // cumulative at the start
  double pred_x = 0, pred_y = 0, pred_yaw = 0;  // step-local encoder odometry
  double w_sum = 0, sx_sum = 0, sy_sum = 0, syaw_sum = 0;
  int cls = 0;
};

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

}  // namespace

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
  stream::StereoCalibration cal;
  cal.width = cam.width;
  cal.height = cam.height;
  const double K[9] = {cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1};
  std::copy(K, K + 9, cal.K1);
  std::copy(K, K + 9, cal.K2);
  cal.T[0] = -cfg.rig.baseline_m;
  cal.rover_from_left = cfg.rig.rover_from_left();
  cal.rover_from_right = cfg.rig.rover_from_right();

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
  std::fprintf(steps,
               "step,start_ns,end_ns,valid,x_m,y_m,yaw_rad,pitch_rad,roll_rad,class,cmd_forward_m,pred_x_m,pred_y_m,"
               "pred_yaw_rad,act_x_m,act_y_m,act_yaw_rad,slip_x_pct,slip_y_pct,slip_yaw_pct,model_slip_x_pct,"
               "model_slip_y_pct,model_slip_yaw_pct\n");

  Rng rng(cfg.seed ^ 0xA5A5A5A5DEADBEEFull);
  Rng img_noise(cfg.seed * 31 + 7);
  // IMU biases (constant per run).
  double accel_bias[3], gyro_bias[3];
  for (int i = 0; i < 3; ++i) {
    accel_bias[i] = rng.normal(0, 0.03);
    gyro_bias[i] = rng.normal(0, 0.002);
  }
  RoverTruthState st;
  st.x = sc.start_x;
  st.y = sc.start_y;
  st.yaw = sc.start_yaw;
  settle(sc.terrain, st);
  Eigen::Matrix3d R_prev = st.R;

  const int wheels = rover.wheel_count;
  double wheel_angle[kMaxWheels] = {};
  std::int64_t ticks_prev[kMaxWheels] = {};
  std::uint8_t enc_counter[kMaxWheels] = {};
  std::uint8_t imu_counter = 0, cmd_counter = 0;
  const double tick_rad = 2 * kPi / rover.ticks_per_rev;
  const auto ticks_of = [&](double angle) { return static_cast<std::int64_t>(std::floor(angle / tick_rad)); };
  const auto is_left = [&](int w) { return wheels == 2 ? w == 0 : w < 3; };

  double v_cmd = 0, w_cmd = 0;
  std::size_t wp = 0;
  bool stopped = false;
  double cmd_cum = 0;
  double stuck_cmd = 0, stuck_act = 0;  // commanded and achieved distance over the recent window
  double noise_x = 0, noise_y = 0, noise_yaw = 0;
  const double ar = std::exp(-0.01 / 0.5);
  const double ar_s = std::sqrt(1 - ar * ar);
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  std::size_t step_index = 0;
  StepStart step;
  bool step_open = false;
  double slip_sum = 0;
  std::size_t slip_n = 0;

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
      double v = 0, w = 0;
      if (!stopped && !sc.waypoints_x.empty()) {
        double dx = sc.waypoints_x[wp] - st.x, dy = sc.waypoints_y[wp] - st.y;
        // A rover that makes no progress for 5 s (slip above 85%) gives up on this waypoint.
        const bool stuck = stuck_cmd > 0.5 && stuck_act < 0.15 * stuck_cmd;
        if (stuck) {
          stuck_cmd = 0;
          stuck_act = 0;
        }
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
        v_cmd = q.forward_mps;
        w_cmd = q.yaw_rate_rad_s;
      } else {
        ++enc_errors;
      }
    }
    // ---- wheel encoders (100 Hz), state at t_ns
    for (int wi = 0; wi < wheels; ++wi) {
      rover_can::WheelEncoderMsg m;
      m.kind = rover.kind;
      m.wheel = static_cast<std::uint8_t>(wi);
      const std::int64_t ticks = ticks_of(wheel_angle[wi]);
      const std::uint64_t modulus = wheels == 2 ? (1ull << 32) : rover_can::kRb6TickModulus;
      m.ticks = static_cast<std::uint32_t>(static_cast<std::uint64_t>(ticks) % modulus);
      m.speed_rad_s = (v_cmd + (is_left(wi) ? -1 : 1) * w_cmd * rover.track_width_m / 2) / rover.wheel_radius_m;
      m.motor_current_a = wheels == 2 ? 0.0 : std::clamp(0.8 + 6.0 * std::max(0.0, std::sin(st.pitch)), 0.0, 12.0);
      m.counter = enc_counter[wi];
      enc_counter[wi] = static_cast<std::uint8_t>((enc_counter[wi] + 1) & 0x0F);
      CanFrame f;
      if (ok(rover_can::encode_wheel_encoder(m, f))) {
        f.stamp_ns = t_ns + 200000 + 50000 * wi;
        rec.record_can(f);
      } else {
        ++enc_errors;
      }
    }
    // ---- IMU (100 Hz)
    {
      const Eigen::Matrix3d Rt = st.R.transpose();
      const Eigen::Vector3d f_body = Rt * Eigen::Vector3d(0, 0, kG);
      const Eigen::AngleAxisd daa(R_prev.transpose() * st.R);
      const Eigen::Vector3d omega = k == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(daa.axis() * daa.angle() / 0.01);
      const Eigen::Vector3d gdir = Rt * Eigen::Vector3d(0, 0, -1);
      rover_can::ImuMsg m;
      for (int i = 0; i < 3; ++i) {
        m.accel_mps2[i] = f_body[i] + accel_bias[i] + rng.normal(0, 0.02);
        m.gyro_rad_s[i] = omega[i] + gyro_bias[i] + rng.normal(0, 0.001);
        m.gravity_dir[i] = std::clamp(gdir[i] + rng.normal(0, 0.002), -1.0, 1.0);
      }
      m.temperature_c = 20.0 + 0.5 * std::sin(static_cast<double>(k) * 0.0001);
      m.counter = imu_counter;
      imu_counter = static_cast<std::uint8_t>((imu_counter + 1) & 0x0F);
      CanFrame fr[3];
      if (ok(rover_can::encode_imu(m, fr))) {
        for (int i = 0; i < 3; ++i) {
          fr[i].stamp_ns = t_ns + 600000 + 50000 * i;
          rec.record_can(fr[i]);
        }
      } else {
        ++enc_errors;
      }
    }
    // ---- stereo pair and slip step boundary
    const bool image_now = k % cam_div == 0;
    if (image_now) {
      if (step_open) {
        const Eigen::Vector3d d = step.state.R.transpose() * (st.p - step.state.p);
        const double act_yaw = wrap_pi(yaw_of(st.R) - yaw_of(step.state.R));
        const double cmd = cmd_cum - step.cmd_forward_m;
        const bool valid = cmd > 1e-3;
        double sx = 0, sy = 0, syaw = 0;
        if (valid) {
          sx = 100.0 * (step.pred_x - d.x()) / cmd;
          sy = 100.0 * (step.pred_y - d.y()) / cmd;
          syaw = 100.0 * (step.pred_yaw - act_yaw) / cmd;
          slip_sum += sx;
          ++slip_n;
          res.max_slip_x_pct = std::max(res.max_slip_x_pct, sx);
        }
        const double wsum = step.w_sum > 0 ? step.w_sum : 1;
        std::fprintf(steps,
                     "%zu,%" PRId64 ",%" PRId64 ",%d,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f,"
                     "%.6f,%.6f,%.6f,%.6f\n",
                     step_index, step.stamp_ns, t_ns, valid ? 1 : 0, st.x, st.y, st.yaw,
                     0.5 * (step.state.pitch + st.pitch), 0.5 * (step.state.roll + st.roll), step.cls, cmd, step.pred_x, step.pred_y, step.pred_yaw, d.x(), d.y(), act_yaw, sx, sy, syaw,
                     step.sx_sum / wsum, step.sy_sum / wsum, step.syaw_sum / wsum);
        ++step_index;
      }
      step = StepStart{};
      step.stamp_ns = t_ns;
      step.state = st;
      step.cmd_forward_m = cmd_cum;
      step.cls = sc.terrain.class_at(st.x, st.y);
      step_open = true;
      if (cfg.render_images) {
        Pose3 wr;
        wr.q = Eigen::Quaterniond(st.R);
        wr.t = st.p;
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
    if (image_now || k % kPoseDivider == 0) {
      Pose3 p;
      p.stamp_ns = t_ns;
      p.q = Eigen::Quaterniond(st.R);
      p.t = st.p + drift;
      rec.record_pose(p);
    }
    if (k == n_ticks) break;
    // ---- physics: t_ns -> t_ns + 10 ms with the command in effect
    const double dt = 0.01;
    const int cls = sc.terrain.class_at(st.x, st.y);
    const ClassSlip& cs = sc.terrain.classes[static_cast<std::size_t>(cls)].slip;
    const SlipPct ms = model_slip(cs, st.pitch, st.roll);
    noise_x = ar * noise_x + ar_s * rng.normal(0, cs.noise_pct);
    noise_y = ar * noise_y + ar_s * rng.normal(0, 0.5 * cs.noise_pct);
    noise_yaw = ar * noise_yaw + ar_s * rng.normal(0, 0.5 * cs.noise_pct);
    const double sx = std::clamp(ms.x + noise_x, -40.0, 100.0) / 100.0;
    const double sy = (ms.y + noise_y) / 100.0;
    const double syaw = (ms.yaw + noise_yaw) / 100.0;
    const double ds_cmd = v_cmd * dt;
    const double fwd = ds_cmd * (1 - sx);
    const double lat = -ds_cmd * sy;
    const double dyaw = w_cmd * dt - syaw * ds_cmd;
    const double ym = st.yaw + 0.5 * dyaw;
    const double hf = fwd * std::cos(st.pitch), hl = lat * std::cos(st.roll);
    st.x += hf * std::cos(ym) - hl * std::sin(ym);
    st.y += hf * std::sin(ym) + hl * std::cos(ym);
    st.yaw = wrap_pi(st.yaw + dyaw);
    R_prev = st.R;
    settle(sc.terrain, st);
    res.distance_m += std::fabs(fwd);
    if (cfg.vo_drift_pct > 0) {
      for (int i = 0; i < 2; ++i) drift[i] += rng.normal(0, cfg.vo_drift_pct / 100.0 * std::sqrt(std::fabs(fwd) * 0.1));
    }
    cmd_cum += ds_cmd;
    stuck_cmd = stuck_cmd * (1 - 0.01 / 5.0) + ds_cmd;
    stuck_act = stuck_act * (1 - 0.01 / 5.0) + std::fabs(fwd);
    step.w_sum += ds_cmd;
    step.sx_sum += (ms.x + noise_x) * ds_cmd;
    step.sy_sum += (ms.y + noise_y) * ds_cmd;
    step.syaw_sum += (ms.yaw + noise_yaw) * ds_cmd;
    // wheels turn as commanded; the encoder odometry of the step integrates the tick counts
    double dl = 0, dr = 0;
    int nl = 0, nr = 0;
    for (int wi = 0; wi < wheels; ++wi) {
      const double rate = (v_cmd + (is_left(wi) ? -1 : 1) * w_cmd * rover.track_width_m / 2) / rover.wheel_radius_m;
      wheel_angle[wi] += rate * dt;
      const std::int64_t tk = ticks_of(wheel_angle[wi]);
      const double dist = static_cast<double>(tk - ticks_prev[wi]) * tick_rad * rover.wheel_radius_m;
      ticks_prev[wi] = tk;
      if (is_left(wi)) {
        dl += dist;
        ++nl;
      } else {
        dr += dist;
        ++nr;
      }
    }
    dl /= nl;
    dr /= nr;
    const double ds = 0.5 * (dl + dr), dpsi = (dr - dl) / rover.track_width_m;
    step.pred_x += ds * std::cos(step.pred_yaw + 0.5 * dpsi);
    step.pred_y += ds * std::sin(step.pred_yaw + 0.5 * dpsi);
    step.pred_yaw += dpsi;
  }
  std::fclose(steps);
  res.can_frames = rec.can_frames_written();
  res.steps = step_index;
  res.mean_slip_x_pct = slip_n > 0 ? slip_sum / static_cast<double>(slip_n) : 0;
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
