// Simulator: determinism (byte-identical streams), self-consistency of slip, encoders, commands,
// IMU and poses against truth/ (recomputed from can.log and pose.txt only), and allocation-free
// replay of a simulated stream through the player.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "platform/rover_can/RoverMessages.hpp"
#include "sim_io/sim/SimRover.hpp"
#include "sim_io/sim/Simulator.hpp"
#include "sim_io/stream/StreamIo.hpp"

using namespace slipnav;

namespace {
// Removes this process's temporary stream directories when the tests end.
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    const std::string cmd = "rm -rf /tmp/slipnav_test_sim_" + std::to_string(::getpid()) + "_*";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "cleanup failed: %s\n", cmd.c_str());
  }
};
const ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);
}  // namespace

namespace {

std::string temp_dir(const std::string& name) {
  const std::string d = "/tmp/slipnav_test_sim_" + std::to_string(::getpid()) + "_" + name;
  const std::string cmd = "rm -rf '" + d + "'";
  if (std::system(cmd.c_str()) != 0) ADD_FAILURE() << cmd;
  return d;
}

std::uint64_t fnv1a_file(const std::string& path, bool& found) {
  std::ifstream in(path, std::ios::binary);
  found = static_cast<bool>(in);
  std::uint64_t h = 1469598103934665603ull;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ull;
    }
  }
  return h;
}

// Every file of a stream: the fixed ones plus every PNG listed in images.csv.
std::map<std::string, std::uint64_t> hash_stream(const std::string& dir) {
  std::vector<std::string> files{"stream.yaml",           "can.log",           "images.csv",        "calibration.yaml",
                                 "pose.txt",              "truth/steps.csv",   "truth/slopes.csv",  "truth/classes.csv",
                                 "truth/class_map.png",   "truth/height.png",  "truth/terrain.yaml", "truth/waypoints.csv"};
  std::ifstream idx(dir + "/images.csv");
  std::string line;
  std::getline(idx, line);
  while (std::getline(idx, line)) {
    std::stringstream ss(line);
    std::string a, l, r;
    std::getline(ss, a, ',');
    std::getline(ss, l, ',');
    std::getline(ss, r, ',');
    files.push_back(l);
    files.push_back(r);
  }
  std::map<std::string, std::uint64_t> out;
  for (const std::string& f : files) {
    bool found = false;
    const std::uint64_t h = fnv1a_file(dir + "/" + f, found);
    EXPECT_TRUE(found) << dir << "/" << f;
    out[f] = h;
  }
  return out;
}

sim::SimConfig small_config(const std::string& scenario, std::uint64_t seed, double duration_s, const std::string& out) {
  sim::SimConfig c;
  c.scenario = scenario;
  c.seed = seed;
  c.duration_s = duration_s;
  c.out_dir = out;
  return c;
}

struct TruthStep {
  std::int64_t start_ns, end_ns;
  bool valid;
  double cmd, slip[3], model[3], pitch, roll;
};

std::vector<TruthStep> read_steps(const std::string& path) {
  std::vector<TruthStep> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    std::string tok;
    while (std::getline(ss, tok, ',')) c.push_back(tok);
    if (c.size() != 23) {
      ADD_FAILURE() << "bad steps.csv line: " << line;
      continue;
    }
    TruthStep s;
    s.start_ns = std::stoll(c[1]);
    s.end_ns = std::stoll(c[2]);
    s.valid = c[3] == "1";
    s.pitch = std::stod(c[7]);
    s.roll = std::stod(c[8]);
    s.cmd = std::stod(c[10]);
    for (int k = 0; k < 3; ++k) {
      s.slip[k] = std::stod(c[17 + k]);
      s.model[k] = std::stod(c[20 + k]);
    }
    out.push_back(s);
  }
  return out;
}

double wrap_pi(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a < -M_PI) a += 2 * M_PI;
  return a;
}

}  // namespace

TEST(Simulator, SameSeedGivesByteIdenticalStreams) {
  const std::string a = temp_dir("det_a"), b = temp_dir("det_b"), c = temp_dir("det_c");
  sim::SimResult ra, rb, rc;
  ASSERT_TRUE(sim::simulate(small_config("mars-yard", 5, 3.0, a), ra)) << ra.error;
  ASSERT_TRUE(sim::simulate(small_config("mars-yard", 5, 3.0, b), rb)) << rb.error;
  ASSERT_TRUE(sim::simulate(small_config("mars-yard", 6, 3.0, c), rc)) << rc.error;
  EXPECT_EQ(ra.images, 7u);
  const auto ha = hash_stream(a), hb = hash_stream(b), hc = hash_stream(c);
  EXPECT_EQ(ha.size(), 12u + 14u);
  for (const auto& kv : ha) EXPECT_EQ(kv.second, hb.at(kv.first)) << kv.first << " differs between identical runs";
  EXPECT_NE(ha.at("can.log"), hc.at("can.log"));
  EXPECT_NE(ha.at("truth/height.png"), hc.at("truth/height.png"));
  EXPECT_NE(ha.at("images/left/000004.png"), hc.at("images/left/000004.png"));
}

TEST(Simulator, UnknownScenarioIsRefused) {
  sim::SimResult r;
  EXPECT_FALSE(sim::simulate(small_config("moon-base", 1, 1.0, temp_dir("bad")), r));
  EXPECT_NE(r.error.find("moon-base"), std::string::npos);
}

// The command line's --scenario choices (scenario_list) are exactly the scenarios make_scenario knows.
TEST(Scenarios, EveryListedNameIsAScenario) {
  const std::vector<std::string> names = sim::scenario_list();
  ASSERT_GE(names.size(), 3u) << sim::scenario_names();
  for (const std::string& n : names) {
    sim::Scenario sc;
    EXPECT_TRUE(sim::make_scenario(n, 1, sc)) << "'" << n << "' listed by scenario_names() but unknown";
  }
}

// Measured slip recomputed from the CAN log (decoded with the rover codecs) and pose.txt must equal
// truth/steps.csv; the truth must follow the class slip model; the IMU must agree with the pose.
void check_against_truth(const std::string& scenario, std::uint64_t seed, double duration_s, bool dd) {
  const std::string dir = temp_dir(scenario + "_truth" + (dd ? "_dd" : ""));
  sim::SimConfig cfg = small_config(scenario, seed, duration_s, dir);
  cfg.render_images = false;
  if (dd) cfg.rover.kind = RoverModel::Kind::DifferentialDrive;
  sim::SimResult res;
  ASSERT_TRUE(sim::simulate(cfg, res)) << res.error;
  stream::StreamData d;
  ASSERT_TRUE(stream::read_stream(dir, d));
  for (const auto& f : d.faults) {
    EXPECT_TRUE(f.file == "images.csv") << f.str();  // no images in this run; nothing else may be wrong
  }
  const RoverModel& rover = d.meta.rover;
  const int wheels = rover.wheel_count;
  ASSERT_EQ(wheels, dd ? 2 : 6);
  // Decode everything.
  struct EncSample {
    std::int64_t stamp;
    std::uint32_t ticks;
  };
  std::vector<EncSample> enc[kMaxWheels];
  std::vector<std::pair<std::int64_t, double>> cmds;
  std::vector<std::pair<std::int64_t, Eigen::Vector3d>> gravity;
  std::size_t undecoded = 0;
  for (const CanFrame& f : d.can) {
    rover_can::WheelEncoderMsg w;
    rover_can::DriveCommandMsg c;
    rover_can::ImuGravityMsg g;
    if (ok(rover_can::decode_wheel_encoder(f, w))) {
      ASSERT_LT(w.wheel, wheels);
      enc[w.wheel].push_back({f.stamp_ns, w.ticks});
    } else if (ok(rover_can::decode_drive_command(f, c))) {
      cmds.emplace_back(f.stamp_ns, c.forward_mps);
    } else if (ok(rover_can::decode_imu_gravity(f, g))) {
      gravity.emplace_back(f.stamp_ns, Eigen::Vector3d(g.gravity_dir[0], g.gravity_dir[1], g.gravity_dir[2]));
    } else if (rover_can::classify(f.id) != rover_can::MessageKind::ImuAccel &&
               rover_can::classify(f.id) != rover_can::MessageKind::ImuGyro) {
      ++undecoded;
    }
  }
  EXPECT_EQ(undecoded, 0u);
  ASSERT_FALSE(cmds.empty());
  const std::size_t n_enc = enc[0].size();
  for (int w = 0; w < wheels; ++w) ASSERT_EQ(enc[w].size(), n_enc);
  std::map<std::int64_t, const Pose3*> pose_at;
  for (const Pose3& p : d.poses) pose_at[p.stamp_ns] = &p;
  const std::uint64_t modulus = dd ? (1ull << 32) : rover_can::kRb6TickModulus;
  const double tick_m = 2 * M_PI / rover.ticks_per_rev * rover.wheel_radius_m;
  auto first_at_or_after = [&](std::int64_t t) {
    std::size_t lo = 0, hi = n_enc;
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (enc[0][mid].stamp < t) lo = mid + 1; else hi = mid;
    }
    return lo;
  };
  const std::vector<TruthStep> steps = read_steps(dir + "/truth/steps.csv");
  ASSERT_GT(steps.size(), 10u);
  double max_err[3] = {0, 0, 0}, model_abs = 0, max_slip = 0;
  int checked = 0;
  for (const TruthStep& s : steps) {
    if (!s.valid) continue;
    ASSERT_TRUE(pose_at.count(s.start_ns) && pose_at.count(s.end_ns));
    const Pose3& p0 = *pose_at[s.start_ns];
    const Pose3& p1 = *pose_at[s.end_ns];
    // commanded distance: each 10 ms interval uses the latest command stamped at or before its start
    double cmd = 0;
    std::size_t ci = 0;
    for (std::int64_t t = s.start_ns; t < s.end_ns; t += 10000000) {
      while (ci + 1 < cmds.size() && cmds[ci + 1].first <= t) ++ci;
      if (cmds[ci].first <= t) cmd += cmds[ci].second * 0.01;
    }
    // encoder odometry between the samples describing the state at the step's start and end
    const std::size_t e0 = first_at_or_after(s.start_ns), e1 = first_at_or_after(s.end_ns);
    ASSERT_LT(e1, n_enc);
    double x = 0, y = 0, yaw = 0;
    for (std::size_t e = e0 + 1; e <= e1; ++e) {
      double dl = 0, dr = 0;
      for (int w = 0; w < wheels; ++w) {
        const std::int64_t dt = static_cast<std::int64_t>((enc[w][e].ticks - enc[w][e - 1].ticks + modulus) % modulus);
        const bool left = dd ? w == 0 : w < 3;
        (left ? dl : dr) += static_cast<double>(dt) * tick_m / (wheels / 2);
      }
      const double ds = 0.5 * (dl + dr), dpsi = (dr - dl) / rover.track_width_m;
      x += ds * std::cos(yaw + 0.5 * dpsi);
      y += ds * std::sin(yaw + 0.5 * dpsi);
      yaw += dpsi;
    }
    const Eigen::Vector3d act = p0.q.conjugate() * (p1.t - p0.t);
    const double act_yaw = wrap_pi(p1.yaw_rad() - p0.yaw_rad());
    const double slip[3] = {100 * (x - act.x()) / cmd, 100 * (y - act.y()) / cmd, 100 * (yaw - act_yaw) / cmd};
    EXPECT_NEAR(cmd, s.cmd, 1e-9);
    for (int k = 0; k < 3; ++k) {
      max_err[k] = std::max(max_err[k], std::fabs(slip[k] - s.slip[k]));
    }
    model_abs += std::fabs(s.slip[0] - s.model[0]);
    max_slip = std::max(max_slip, s.slip[0]);
    // encoders count commanded wheel motion: odometry equals the command to within the tick size
    EXPECT_NEAR(x, cmd, 3 * tick_m);
    ++checked;
  }
  ASSERT_GT(checked, 10);
  EXPECT_LT(max_err[0], 0.02) << "slip X recomputed from can.log + pose.txt differs from truth";
  EXPECT_LT(max_err[1], 0.02) << "slip Y";
  EXPECT_LT(max_err[2], 0.05) << "slip yaw";
  // Measured slip follows the applied model (noise included in both). The measured value also sees
  // the terrain's roughness under the rover (rocks, 3-D path vs the start attitude): a few percent.
  EXPECT_LT(model_abs / checked, 2.0);
  std::printf("%s: %d steps, mean |measured - model| slip X %.2f%%, max slip X %.1f%%\n", scenario.c_str(), checked,
              model_abs / checked, max_slip);
  if (scenario == "sandy-slope") {
    EXPECT_GT(max_slip, 40.0) << "the sandy slope should make the rover slip heavily";
  }
  // IMU gravity direction agrees with the attitude in pose.txt.
  int g_checked = 0;
  for (const auto& g : gravity) {
    const std::int64_t t = g.first - 700000;  // IMU frames are stamped 0.6-0.7 ms after the state time
    auto it = pose_at.find(t);
    if (it == pose_at.end()) continue;
    const Eigen::Vector3d expect = it->second->q.conjugate() * Eigen::Vector3d(0, 0, -1);
    EXPECT_LT((expect - g.second).norm(), 0.02);
    ++g_checked;
  }
  EXPECT_GT(g_checked, 10);
}

TEST(Simulator, SlipEncodersAndPosesAgreeWithTruthSandySlope) { check_against_truth("sandy-slope", 1, 80.0, false); }
TEST(Simulator, SlipEncodersAndPosesAgreeWithTruthMarsYard) { check_against_truth("mars-yard", 2, 40.0, false); }
TEST(Simulator, SlipEncodersAndPosesAgreeWithTruthDifferentialDrive) {
  check_against_truth("lagr-offroad", 3, 30.0, true);
}


namespace {

void mean_bgr(const sim::ClassTexture& t, double out[3]) {
  const sim::MipLevel& m = t.levels.front();
  double s[3] = {0, 0, 0};
  for (std::size_t i = 0; i < m.bgr.size(); ++i) s[i % 3] += m.bgr[i];
  for (int c = 0; c < 3; ++c) out[c] = s[c] / (m.bgr.size() / 3.0);
}

}  // namespace

// Thesis Fig. 3.7: loose-sand and crusted-sand look alike but slip differently; gravel looks
// nothing like soil but slips exactly alike; all four classes lie on the route.
TEST(Scenario, AutoSupervisionLookAlikesSlipDifferently) {
  sim::Scenario sc;
  ASSERT_TRUE(sim::make_scenario("auto-supervision", 3, sc));
  ASSERT_EQ(sc.terrain.classes.size(), 4u);
  const auto& k = sc.terrain.classes;
  EXPECT_EQ(k[1].name, "loose-sand");
  EXPECT_EQ(k[2].name, "crusted-sand");
  constexpr double kRad = 3.14159265358979323846 / 180.0;
  const double loose = sim::model_slip(k[1].slip, 10 * kRad, 0).x, crusted = sim::model_slip(k[2].slip, 10 * kRad, 0).x;
  EXPECT_GT(loose - crusted, 10.0) << loose << " vs " << crusted;
  for (double p : {-8.0, 0.0, 8.0, 16.0}) {
    EXPECT_EQ(sim::model_slip(k[0].slip, p * kRad, 0).x, sim::model_slip(k[3].slip, p * kRad, 0).x) << p;
  }
  const std::vector<sim::ClassTexture> tex = sim::make_textures(sc, "", 3, nullptr);
  double c[4][3];
  for (int i = 0; i < 4; ++i) mean_bgr(tex[static_cast<std::size_t>(i)], c[i]);
  double sand_gap = 0, soil_gravel_gap = 0;
  for (int ch = 0; ch < 3; ++ch) {
    sand_gap = std::max(sand_gap, std::fabs(c[1][ch] - c[2][ch]));
    soil_gravel_gap = std::max(soil_gravel_gap, std::fabs(c[0][ch] - c[3][ch]));
  }
  EXPECT_GT(sand_gap, 2.0);  // a cast is there ...
  EXPECT_LT(sand_gap, 10.0);  // ... but faint
  EXPECT_GT(soil_gravel_gap, 25.0) << soil_gravel_gap;
  // Every class lies on the route: sample the waypoint loop.
  std::vector<int> seen(4, 0);
  const std::size_t n = sc.waypoints_x.size();
  for (std::size_t w = 0; w < n; ++w) {
    for (int s = 0; s < 20; ++s) {
      const double t = s / 20.0, x = sc.waypoints_x[w] + t * (sc.waypoints_x[(w + 1) % n] - sc.waypoints_x[w]);
      const double y = sc.waypoints_y[w] + t * (sc.waypoints_y[(w + 1) % n] - sc.waypoints_y[w]);
      ++seen[static_cast<std::size_t>(sc.terrain.class_at(x, y))];
    }
  }
  for (int i = 0; i < 4; ++i) EXPECT_GT(seen[static_cast<std::size_t>(i)], 5) << sc.terrain.classes[static_cast<std::size_t>(i)].name;
}

// No slope on the auto-supervision terrain steeper than 15° (over the rover's 0.6 m footprint):
// beyond it loose sand stalls, and the held-out traverse's steep stretches lay outside every
// class's training slopes, so one curve beat the true classes (docs/slip.md §7). mars-yard keeps
// its 28° relief.
TEST(Scenario, AutoSupervisionSlopesStayBelowFifteenDegrees) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  for (const char* name : {"auto-supervision", "mars-yard"}) {
    for (std::uint64_t seed : {3u, 7u, 11u}) {
      sim::Scenario sc;
      ASSERT_TRUE(sim::make_scenario(name, seed, sc));
      const sim::Terrain& t = sc.terrain;
      double steepest = 0;
      for (double y = t.origin_y + 0.5; y < t.origin_y + t.size_y() - 0.5; y += 0.1) {
        for (double x = t.origin_x + 0.5; x < t.origin_x + t.size_x() - 0.5; x += 0.1) {
          double gx = 0, gy = 0;
          t.gradient(x, y, 0.3, gx, gy);
          steepest = std::max(steepest, std::atan(std::hypot(gx, gy)) * kDeg);
        }
      }
      if (std::string(name) == "auto-supervision") {
        EXPECT_LE(steepest, 15.2) << "seed " << seed;
      } else {
        EXPECT_GT(steepest, 20.0) << "seed " << seed;  // unchanged: up to 28°
      }
    }
  }
}

// The look-alikes must be driven over the same slopes, or slope alone explains their slip and
// neither vision, slip nor labels can matter (docs/slip.md §7: with eight sectors each class sat
// on one or two hillsides). Along the first half of the waypoint loop (what a 90 s traverse
// drives), per seed: every class appears in at least two separate stretches, and the up-slopes
// under the two sands overlap by at least 2° (the middle 80 % of each one's samples; 4° before the
// relief was capped at 15°, when the bands were about twice as wide).
TEST(Scenario, AutoSupervisionClassesShareTheSlopes) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  for (std::uint64_t seed : {3u, 7u, 11u}) {
    sim::Scenario sc;
    ASSERT_TRUE(sim::make_scenario("auto-supervision", seed, sc));
    const std::size_t n = sc.waypoints_x.size();
    std::vector<int> stretches(4, 0);
    std::vector<std::vector<double>> up(4);
    int last = -1;
    for (std::size_t w = 0; w < n / 2; ++w) {
      const double x0 = sc.waypoints_x[w], y0 = sc.waypoints_y[w];
      const double dx = sc.waypoints_x[(w + 1) % n] - x0, dy = sc.waypoints_y[(w + 1) % n] - y0;
      const double len = std::hypot(dx, dy);
      for (int s = 0; s < static_cast<int>(len / 0.1); ++s) {
        const double x = x0 + 0.1 * s * dx / len, y = y0 + 0.1 * s * dy / len;
        const int c = sc.terrain.class_at(x, y);
        if (c != last) ++stretches[static_cast<std::size_t>(c)];
        last = c;
        double gx = 0, gy = 0;
        sc.terrain.gradient(x, y, 0.3, gx, gy);
        up[static_cast<std::size_t>(c)].push_back(std::atan((gx * dx + gy * dy) / len) * kDeg);
      }
    }
    for (int c = 0; c < 4; ++c) EXPECT_GE(stretches[static_cast<std::size_t>(c)], 2) << "seed " << seed << " class " << c;
    const auto band = [&](int c, double& lo, double& hi) {
      std::vector<double> v = up[static_cast<std::size_t>(c)];
      std::sort(v.begin(), v.end());
      lo = v.empty() ? 0 : v[v.size() / 10];
      hi = v.empty() ? 0 : v[v.size() - 1 - v.size() / 10];
    };
    double lo1 = 0, hi1 = 0, lo2 = 0, hi2 = 0;
    band(1, lo1, hi1);
    band(2, lo2, hi2);
    EXPECT_GE(std::min(hi1, hi2) - std::max(lo1, lo2), 2.0)
        << "seed " << seed << ": loose-sand " << lo1 << ".." << hi1 << ", crusted-sand " << lo2 << ".." << hi2;
  }
}

// Slip follows the slope along the direction of travel: on the sand slope of sandy-slope, where
// the rover climbing it slips over 30 %, the same rover backing down it (facing uphill, a
// negative command) skids as one driving downhill: it moves about as far as commanded (the
// horizontal distance is the commanded one times cos(pitch), 0.97 at 13 degrees).
TEST(SimRover, BackingDownASlopeSlipsAsDrivingDownIt) {
  sim::Scenario sc;
  ASSERT_TRUE(sim::make_scenario("sandy-slope", 2, sc));
  sc.start_x = -5.1;
  sc.start_y = -0.2;
  sc.start_yaw = 0.1;
  RoverModel rover;
  rover.wheel_count = 6;
  double moved_m[2] = {0.0, 0.0};
  for (int reverse = 0; reverse < 2; ++reverse) {
    sim::SimRover rov(sc, rover, 7);
    const double x0 = rov.state().x, y0 = rov.state().y;
    rov.set_command(reverse != 0 ? -0.2 : 0.2, 0.0);
    for (int k = 0; k < 200; ++k) rov.advance(0.0);  // 2 s: 0.4 m commanded
    moved_m[reverse] = std::hypot(rov.state().x - x0, rov.state().y - y0);
  }
  EXPECT_LT(moved_m[0], 0.4 * 0.7) << moved_m[0];   // uphill: slip over 30 %
  EXPECT_GE(moved_m[1], 0.4 * 0.95) << moved_m[1];  // backing down: no forward slip (noise: 2 %)
}
