// `slipnav demo [--no-labels]`. Without the flag: the labelled demo (sim_io/replay, `make demo`).
// With it: the same three mars-yard traverses (seeds 11, 12 train, 13 held out), and a terrain
// model nobody labelled — `learn-auto --supervision slip` (thesis chapter 3; --method mfa: chapter
// 4) on the training traverses, its slip curves fitted per learned component — flown over the
// held-out traverse with the rover's own VO poses. Its held-out figures are printed next to the
// labelled demo's (texton classifier trained from the simulator's true classes, LWPR learned
// online; run here on the same streams), learn-auto's vision-only clustering (none) and its
// human-label baseline (labels). Only those two references read a label; the no-labels model reads
// none (its examples: each cell's view from afar, the slope and the slip measured on arrival).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "sim_io/app/Commands.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/auto_learn/LearnAuto.hpp"
#include "sim_io/replay/Demo.hpp"
#include "sim_io/replay/SimTerrainTraining.hpp"
#include "sim_io/sim/Simulator.hpp"

namespace slipnav::app {

namespace {

struct DemoOptions {
  std::string out;
  double duration_s = 60.0;
  std::string scenario = "mars-yard";
  std::string terrain = "cascade";
  bool no_labels = false;
  std::string method = "gmm";
  // The demo's 60 s traverses give about 35 training examples of two true classes: with 5
  // components EM keeps emptying them (docs/slip.md §7), 3 fit.
  int components = 3;
  double closed_loop_s = 0;  // the closed-loop drives' rover-time limit (0: the scenario's default)
};

bool simulate_three(const DemoOptions& o, const std::function<double()>& elapsed, std::vector<std::string>& streams) {
  streams.clear();
  sim::SimResult results[3];
  bool ok[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    streams.push_back(o.out + "/streams/" + o.scenario + "-" + std::to_string(kDemoSeeds[i]));
    std::printf("slipnav demo --no-labels: [%.0f s] simulating %s (seed %u, %.0f s of rover time)\n", elapsed(),
                streams.back().c_str(), kDemoSeeds[i], o.duration_s);
  }
  std::fflush(stdout);
  std::vector<std::thread> workers;
  for (int i = 0; i < 3; ++i) {
    workers.emplace_back([&, i] {
      sim::SimConfig cfg;
      cfg.scenario = o.scenario;
      cfg.seed = kDemoSeeds[i];
      cfg.duration_s = o.duration_s;
      cfg.out_dir = streams[static_cast<std::size_t>(i)];
      ok[i] = sim::simulate(cfg, results[i]);
    });
  }
  for (auto& w : workers) w.join();
  for (int i = 0; i < 3; ++i) {
    if (!ok[i]) {
      std::fprintf(stderr, "slipnav: demo --no-labels: simulate failed: %s\n", results[i].error.c_str());
      return false;
    }
  }
  return true;
}

struct AutoRow {
  const char* supervision;
  auto_learn::LearnAutoReport report;
};

int run_demo_no_labels(const DemoOptions& o) {
  const char* const kOwned[] = {"streams", "models", "train-replay-1", "train-replay-2", "held-out",
                                "auto-slip", "auto-none", "auto-labels"};
  for (const char* sub : kOwned) {
    std::error_code ec;
    std::filesystem::remove_all(o.out + "/" + sub, ec);
    if (ec) {
      std::fprintf(stderr, "slipnav: demo --no-labels: cannot clear %s/%s: %s\n", o.out.c_str(), sub, ec.message().c_str());
      return 1;
    }
  }
  if (!make_dirs(o.out + "/streams") || !make_dirs(o.out + "/models") || !make_dirs(o.out + "/held-out")) {
    std::fprintf(stderr, "slipnav: demo --no-labels: cannot create %s\n", o.out.c_str());
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::function<double()> elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::vector<std::string> streams;
  if (!simulate_three(o, elapsed, streams)) return 1;
  const std::vector<std::string> train = {streams[0], streams[1]};
  // The labelled reference: the demo's own chain (terrain from true classes, slip learned online).
  std::string report, err;
  replay::SimPatchOptions po;
  po.cascade = o.terrain == "cascade";
  if (!replay::train_sim_terrain(train, o.out + "/models/terrain.model", po, &report, &err)) {
    std::fprintf(stderr, "slipnav: demo --no-labels: terrain training failed: %s\n", err.c_str());
    return 1;
  }
  replay::ReplaySummary labelled;
  const DemoChain chain{PoseSourceMode::Vo, o.out + "/models", o.out + "/held-out", ""};
  if (!run_demo_chain(chain, train, streams[2], o.out, false, elapsed, labelled)) return 1;
  AutoRow rows[3] = {{"slip", {}}, {"none", {}}, {"labels", {}}};
  for (AutoRow& row : rows) {
    auto_learn::LearnAutoOptions l;
    l.train_streams = train;
    l.test_streams = {streams[2]};
    l.out_dir = o.out + "/auto-" + row.supervision;
    l.method = o.method;
    l.em.components = o.components;
    l.em.seed = 1;
    l.replay_pose_source = PoseSourceMode::Vo;
    (void)auto_learn::parse_supervision(row.supervision, l.em.supervision);
    std::printf("slipnav demo --no-labels: [%.0f s] learn-auto --supervision %s --method %s -> %s\n", elapsed(),
                row.supervision, o.method.c_str(), l.out_dir.c_str());
    std::fflush(stdout);
    if (!auto_learn::learn_auto(l, row.report, &err)) {
      std::fprintf(stderr, "slipnav: demo --no-labels: learn-auto %s: %s\n", row.supervision, err.c_str());
      return 1;
    }
    std::printf("  %s\n", row.report.summary.c_str());
  }
  std::printf("slipnav demo --no-labels: held-out traverse %s, pose source vo; slip X RMSE over the cells each model "
              "answered (predictions scored: not the same cells), per held-out example (the same examples):\n",
              streams[2].c_str());
  const char* const kLabel[3] = {"no labels (automatic supervision)", "vision only (none)", "learn-auto, true labels"};
  for (int r = 0; r < 3; ++r) {
    const auto_learn::LearnAutoReport& p = rows[r].report;
    std::printf("  %-34s %s: %5.1f%% (%llu), per example %5.1f%%, terrain agreement %.2f\n", kLabel[r], o.method.c_str(),
                p.slip_x_rmse_pct, static_cast<unsigned long long>(p.slip_pairs), p.example_slip_x_rmse_pct,
                p.terrain_agreement);
  }
  std::printf("  %-34s    : %5.1f%% (%llu)  (terrain trained from true classes, slip learned online)\n",
              "the labelled demo (make demo)", labelled.slip_x_rmse_pct, static_cast<unsigned long long>(labelled.slip_pairs));
  std::printf("  baselines on the same examples: k-NN (k = 3) %.1f%%, LWPR %.1f%%\n", rows[0].report.knn3_slip_x_rmse_pct,
              rows[0].report.lwpr_slip_x_rmse_pct);
  std::printf("slipnav demo --no-labels: done in %.0f s; metrics.json in %s/auto-*/\n", elapsed(), o.out.c_str());
  return 0;
}

}  // namespace

Job declare_demo(CLI::App& cmd) {
  auto o = std::make_shared<DemoOptions>();
  auto* out = cmd.add_option("--out", o->out, "output directory (default out/demo, --no-labels: out/demo-no-labels)");
  cmd.add_option("--duration-s", o->duration_s, "rover time per simulated traverse")->check(CLI::Range(1.0, 3600.0));
  cmd.add_option("--scenario", o->scenario, "terrain of the three traverses")->check(one_of(sim::scenario_list()));
  auto* terrain = cmd.add_option("--terrain", o->terrain,
                                 "terrain classifier flown: the cascade (thesis ch. 5, the default) or the texton "
                                 "model alone (docs/terrain.md compares them); --no-labels: texton unless given "
                                 "(its labelled reference, docs/slip.md §7, was measured with it)")
                     ->check(one_of({"cascade", "texton"}));
  cmd.add_flag("--no-labels", o->no_labels,
               "terrain learned from the rover's own slip (learn-auto), no human label; printed next to the labelled "
               "demo's held-out figures");
  cmd.add_option("--method", o->method, "--no-labels: gmm (thesis ch. 3) or mfa (ch. 4)")->check(one_of({"gmm", "mfa"}));
  cmd.add_option("--components", o->components, "--no-labels: mixture components")->check(CLI::Range(1, 8));
  cmd.add_option("--closed-loop-s", o->closed_loop_s,
                 "rover-time limit of the closed-loop drives on sandy-slope (0: the scenario's default, long enough "
                 "to reach its goal)")
      ->check(CLI::Range(0.0, 3600.0));
  return [o, out, terrain] {
    DemoOptions d = *o;
    if (out->count() == 0) d.out = d.no_labels ? "out/demo-no-labels" : "out/demo";
    if (terrain->count() == 0 && d.no_labels) d.terrain = "texton";
    if (!d.no_labels) return run_demo(d.out, d.duration_s, d.scenario, d.terrain, d.closed_loop_s);
    return run_demo_no_labels(d);
  };
}

}  // namespace slipnav::app
