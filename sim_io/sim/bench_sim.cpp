// Simulator throughput: simulated seconds per wall second for mars-yard at 640x480 (and 320x240),
// and the stereo renderer's adaptive height-field march against the textbook uniform-step march
// (2 cm steps) on the same view.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <string>
#include <vector>

#include "sim_io/sim/Simulator.hpp"

using namespace slipnav;

namespace {

void simulate_bench(benchmark::State& state, int w, int h) {
  const std::string dir = "/tmp/slipnav_bench_sim_" + std::to_string(::getpid());
  double sim_s = 0, wall_s = 0, cpu_s = 0;
  for (auto _ : state) {
    sim::SimConfig c;
    c.scenario = "mars-yard";
    c.seed = 1;
    c.duration_s = 5.0;
    c.rig.width = w;
    c.rig.height = h;
    c.out_dir = dir;
    sim::SimResult r;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    if (!sim::simulate(c, r)) state.SkipWithError(r.error.c_str());
    cpu_s += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim_s += c.duration_s;
  }
  state.counters["sim_s_per_wall_s"] = sim_s / wall_s;
  state.counters["sim_s_per_cpu_s"] = sim_s / cpu_s;  // the same on an idle machine; robust under load
}

void BM_SimulateMarsYard_640x480(benchmark::State& state) { simulate_bench(state, 640, 480); }
void BM_SimulateMarsYard_320x240(benchmark::State& state) { simulate_bench(state, 320, 240); }

struct View {
  sim::Scenario sc;
  std::vector<sim::ClassTexture> tex;
  sim::StereoRig rig;
  Pose3 wc;
  View() {
    sim::make_scenario("mars-yard", 1, sc);
    tex = sim::make_textures(sc, "", 1, nullptr);
    rig.width = 640;
    rig.height = 480;
    Pose3 wr;
    wr.t = Eigen::Vector3d(sc.start_x, sc.start_y, sc.terrain.height_at(sc.start_x, sc.start_y));
    wr.q = Eigen::Quaterniond(Eigen::AngleAxisd(sc.start_yaw, Eigen::Vector3d::UnitZ()));
    wc = wr.compose(rig.rover_from_left());
  }
};

void render_bench(benchmark::State& state, double fixed_step) {
  static View v;
  sim::Renderer r(v.sc.terrain, v.tex, false, 1);
  r.set_fixed_step(fixed_step);
  std::vector<std::uint8_t> buf(640 * 480 * 3);
  const ImageU8 img{buf.data(), 640, 480, 640 * 3, 3};
  sim::Rng noise(1);
  for (auto _ : state) {
    r.render(v.wc, v.rig.camera(), img, noise, 2.0);
    benchmark::DoNotOptimize(buf.data());
  }
  state.counters["march_steps_per_px"] = r.mean_steps();
  state.SetItemsProcessed(state.iterations() * 640 * 480);
}

void BM_Render640_Adaptive(benchmark::State& state) { render_bench(state, 0.0); }
void BM_Render640_UniformStep2cm_Reference(benchmark::State& state) { render_bench(state, 0.02); }

}  // namespace

BENCHMARK(BM_SimulateMarsYard_640x480)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_SimulateMarsYard_320x240)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Render640_Adaptive)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render640_UniformStep2cm_Reference)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
