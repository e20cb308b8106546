// `slipnav simulate --scenario NAME --seed N --out DIR [--duration-s S] [--textures DIR] ...`
// (`slipnav simulate --help` lists every option with its default and range.)
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "sim_io/app/Commands.hpp"
#include "sim_io/sim/Simulator.hpp"

namespace slipnav::app {

namespace {

int simulate_job(const sim::SimConfig& c) {
  const auto t0 = std::chrono::steady_clock::now();
  sim::SimResult r;
  if (!sim::simulate(c, r)) {
    std::fprintf(stderr, "slipnav simulate: %s\n", r.error.c_str());
    return kExitFailed;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "simulated %s seed %llu: %.1f s, %.2f m driven, %zu stereo pairs, %zu CAN frames, %zu slip steps "
      "(mean slip X %.1f%%, max %.1f%%) -> %s\n"
      "wall %.2f s (rendering %.2f s, %.1f march steps/pixel): %.2f simulated s per wall s\n",
      c.scenario.c_str(), static_cast<unsigned long long>(c.seed), c.duration_s, r.distance_m, r.images, r.can_frames,
      r.steps, r.mean_slip_x_pct, r.max_slip_x_pct, c.out_dir.c_str(), wall, r.render_s, r.mean_march_steps,
      c.duration_s / wall);
  return kExitOk;
}

}  // namespace

Job declare_simulate(CLI::App& cmd) {
  struct Options {
    sim::SimConfig sim;
    std::string rover = "rb6";
    bool no_images = false;
  };
  auto o = std::make_shared<Options>();
  sim::SimConfig& c = o->sim;
  cmd.add_option("--scenario", c.scenario, "terrain and route")->check(one_of(sim::scenario_list()));
  cmd.add_option("--seed", c.seed, "random seed (terrain, route, noise)");
  cmd.add_option("--out", c.out_dir, "stream directory to write (docs/formats.md)")->required();
  cmd.add_option("--duration-s", c.duration_s, "rover time to simulate")->check(CLI::Range(0.1, 86400.0));
  cmd.add_option("--textures", c.textures_dir, "photo textures per class (empty: procedural)");
  cmd.add_option("--width", c.rig.width, "stereo image width, px (640 for full size)")->check(CLI::Range(16, 4096));
  cmd.add_option("--height", c.rig.height, "stereo image height, px (480 for full size)")->check(CLI::Range(16, 4096));
  cmd.add_option("--camera-hz", c.camera_hz, "stereo pairs per second = slip steps")->check(CLI::Range(0.01, 100.0));
  cmd.add_option("--rover", o->rover, "six-wheel rocker-bogie or differential drive")->check(one_of({"rb6", "dd"}));
  cmd.add_option("--speed-mps", c.speed_mps, "drive speed (0: the scenario's, 0.2-0.3)")->check(CLI::Range(0.0, 5.0));
  cmd.add_option("--mast-height-m", c.rig.mast_height_m, "camera height above ground")->check(CLI::Range(0.05, 10.0));
  cmd.add_option("--baseline-m", c.rig.baseline_m, "stereo baseline")->check(CLI::Range(0.01, 2.0));
  cmd.add_option("--pitch-down-deg", c.rig.pitch_down_deg, "camera pitch below horizontal")->check(CLI::Range(-30.0, 89.0));
  cmd.add_option("--hfov-deg", c.rig.hfov_deg, "horizontal field of view")->check(CLI::Range(5.1, 169.9));
  cmd.add_option("--noise-sigma", c.rig.noise_sigma, "image noise, grey levels per channel")->check(CLI::Range(0.0, 100.0));
  cmd.add_option("--vo-drift-pct", c.vo_drift_pct, "pose.txt with VO-like drift (percent of distance; 0: truth)")
      ->check(CLI::Range(0.0, 100.0));
  cmd.add_flag("--no-images", o->no_images, "kinematics, CAN and truth only");
  return [o] {
    sim::SimConfig cfg = o->sim;
    cfg.render_images = !o->no_images;
    if (o->rover == "dd") cfg.rover.kind = RoverModel::Kind::DifferentialDrive;
    return simulate_job(cfg);
  };
}

}  // namespace slipnav::app
