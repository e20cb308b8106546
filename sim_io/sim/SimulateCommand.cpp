// `slipnav simulate --scenario NAME --seed N --out DIR [--duration-s S] [--textures DIR] ...`
#include <chrono>
#include <cstdio>
#include <string>

#include "sim_io/app/CliArgs.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/sim/Simulator.hpp"

namespace slipnav::app {

namespace {
void simulate_usage() {
  std::fprintf(stderr,
               "usage: slipnav simulate --scenario NAME --seed N --out DIR [--duration-s S] [--textures DIR]\n"
               "  scenarios: %s\n"
               "  --width W --height H     stereo image size (default 320x240; 640x480 for full size)\n"
               "  --camera-hz F            stereo pairs per second = slip steps (default 2)\n"
               "  --rover rb6|dd           six-wheel rocker-bogie (default) or differential drive\n"
               "  --speed-mps V            drive speed (default: scenario's, 0.2-0.3)\n"
               "  --mast-height-m H --baseline-m B --pitch-down-deg P --hfov-deg F --noise-sigma S\n"
               "  --vo-drift-pct D         pose.txt with VO-like drift instead of ground truth\n"
               "  --no-images              kinematics, CAN and truth only\n",
               sim::scenario_names());
}
}  // namespace

int run_simulate(int argc, char** argv) {
  CliArgs a(argc, argv);
  if (a.has("--help") || a.has("-h")) {
    simulate_usage();
    return 0;
  }
  sim::SimConfig c;
  c.scenario = a.get("--scenario", "mars-yard");
  c.seed = static_cast<std::uint64_t>(a.get_int("--seed", 1));
  c.out_dir = a.require("--out");
  c.duration_s = a.get_double("--duration-s", 60.0);
  c.textures_dir = a.get("--textures", "");
  c.rig.width = static_cast<int>(a.get_int("--width", c.rig.width));
  c.rig.height = static_cast<int>(a.get_int("--height", c.rig.height));
  c.camera_hz = a.get_double("--camera-hz", c.camera_hz);
  c.speed_mps = a.get_double("--speed-mps", 0.0);
  c.rig.mast_height_m = a.get_double("--mast-height-m", c.rig.mast_height_m);
  c.rig.baseline_m = a.get_double("--baseline-m", c.rig.baseline_m);
  c.rig.pitch_down_deg = a.get_double("--pitch-down-deg", c.rig.pitch_down_deg);
  c.rig.hfov_deg = a.get_double("--hfov-deg", c.rig.hfov_deg);
  c.rig.noise_sigma = a.get_double("--noise-sigma", c.rig.noise_sigma);
  c.vo_drift_pct = a.get_double("--vo-drift-pct", 0.0);
  c.render_images = !a.has("--no-images");
  const std::string rover = a.get("--rover", "rb6");
  if (rover == "dd") {
    c.rover.kind = RoverModel::Kind::DifferentialDrive;
  } else if (rover != "rb6") {
    std::fprintf(stderr, "slipnav simulate: --rover must be rb6 or dd\n");
    return 2;
  }
  if (!a.ok() || c.rig.width < 16 || c.rig.height < 16 || c.rig.width > 4096 || c.rig.height > 4096 ||
      !(c.rig.hfov_deg > 5 && c.rig.hfov_deg < 170) || !(c.rig.baseline_m > 0)) {
    simulate_usage();
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  sim::SimResult r;
  if (!sim::simulate(c, r)) {
    std::fprintf(stderr, "slipnav simulate: %s\n", r.error.c_str());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "simulated %s seed %llu: %.1f s, %.2f m driven, %zu stereo pairs, %zu CAN frames, %zu slip steps "
      "(mean slip X %.1f%%, max %.1f%%) -> %s\n"
      "wall %.2f s (rendering %.2f s, %.1f march steps/pixel): %.2f simulated s per wall s\n",
      c.scenario.c_str(), static_cast<unsigned long long>(c.seed), c.duration_s, r.distance_m, r.images, r.can_frames,
      r.steps, r.mean_slip_x_pct, r.max_slip_x_pct, c.out_dir.c_str(), wall, r.render_s, r.mean_march_steps,
      c.duration_s / wall);
  return 0;
}

}  // namespace slipnav::app
