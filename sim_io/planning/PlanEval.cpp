#include "sim_io/planning/PlanEval.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "components/planner/GridPlanner.hpp"
#include "components/planner/TraversalCost.hpp"
#include "components/slip_map/SlipMap.hpp"
#include "components/slip_regressor/SlipRegressor.hpp"
#include "components/terrain/TerrainClassifier.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/report/Plot.hpp"
#include "sim_io/sim/SlipModel.hpp"
#include "sim_io/sim/Terrain.hpp"
#include "sim_io/terrain_tools/TerrainTraining.hpp"

namespace slipnav::planning {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;
constexpr float kLethal = 1.0e30f;

struct PathScore {
  bool no_path = false;  // the planner found no route (every one crosses a lethal move)
  double length_m = 0, mean_slip_pct = 0, max_slip_pct = 0, slip_loss_m = 0, time_s = 0;
  bool stuck = false;
  double stuck_at_m = -1;
};

// One variant's line of the report: the driven path's figures, or that there was no path.
std::string describe(const PathScore& s) {
  if (s.no_path) return "no path (every route crosses a lethal cell or move)";
  char b[160];
  std::snprintf(b, sizeof(b), "%.1f m, mean slip %.1f%%, time %.0f s, %s", s.length_m, s.mean_slip_pct, s.time_s,
                s.stuck ? "stuck" : "ok");
  return b;
}

bool file_exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

}  // namespace

int run_plan_eval(const PlanEvalOptions& o, std::string* report, std::string* err) {
  auto fail = [&](const std::string& m) {
    if (err) *err = m;
    return 1;
  };
  sim::Scenario sc;
  if (!sim::make_scenario(o.scenario, o.seed, sc)) return fail("unknown scenario " + o.scenario);
  if (!sc.has_goal) return fail("scenario " + o.scenario + " has no goal");
  if (!app::make_dirs(o.out_dir)) return fail("cannot create " + o.out_dir);
  const sim::Terrain& t = sc.terrain;

  // Optional learned slip model, with the class names of its terrain model.
  InitArena arena;
  if (!arena.reserve(64u << 20)) return fail("arena");
  std::unique_ptr<SlipRegressor> regressor;
  std::vector<int> sim_to_model(t.classes.size(), -1);
  const bool learned = !o.models_dir.empty() && file_exists(o.models_dir + "/slip.model") &&
                       file_exists(o.models_dir + "/terrain.model");
  if (learned) {
    std::vector<std::uint8_t> bytes;
    terrain_tools::GroundClassifier gc;
    std::string e;
    if (!terrain_tools::read_file(o.models_dir + "/terrain.model", bytes) || !gc.load(bytes, &e)) {
      return fail(o.models_dir + "/terrain.model: " + e);
    }
    for (std::size_t c = 0; c < t.classes.size(); ++c) {
      for (std::int32_t m = 0; m < gc.classifier.class_count(); ++m) {
        if (t.classes[c].name == gc.classifier.class_name(m)) sim_to_model[c] = m;
      }
    }
    SlipRegressorConfig rc;
    rc.class_count = gc.classifier.class_count();
    const std::string path = o.models_dir + "/slip.model";
    rc.model_path = path.c_str();
    rc.missing_model_ok = false;
    regressor = std::make_unique<SlipRegressor>(rc);
    SimClock clock(0);
    EventLog events;
    TelemetryTable telemetry;
    InitContext ctx;
    ctx.arena = &arena;
    ctx.events = &events;
    ctx.telemetry = &telemetry;
    ctx.clock = &clock;
    if (regressor->init(ctx) != Status::Ok) return fail(path + ": " + regressor->last_error());
  }

  // The grid over the scenario's area between start and goal, with margins.
  const double x0 = std::min(sc.start_x, sc.goal_x) - 4.0, x1 = std::max(sc.start_x, sc.goal_x) + 4.0;
  const double y0 = std::min(sc.start_y, sc.goal_y) - 12.0, y1 = std::max(sc.start_y, sc.goal_y) + 12.0;
  const int w = static_cast<int>(std::ceil((x1 - x0) / o.cell_m)), h = static_cast<int>(std::ceil((y1 - y0) / o.cell_m));
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<float> geo(n, 0.0f), slip_dir(8 * n, 0.0f);
  std::vector<int> cls(n, 0);
  std::vector<double> gxv(n), gyv(n);
  SlipMap cost_model;
  if (cost_model.init(arena, 1, 1, o.cell_m) != Status::Ok) return fail("slip map");
  SlipCostConfig cost_cfg;
  // Unknown slip (no regressor has seen such a slope on that terrain) is a risk, not a free pass:
  // priced like a 40% slip.
  cost_cfg.unknown_cost = o.unknown_slip_cost;
  cost_cfg.lethal_slip_pct = o.lethal_slip_pct;
  cost_model.set_config(cost_cfg);
  std::uint64_t unknown_moves = 0, moves = 0, bounded_moves = 0;
  TraversalCostConfig nearest_cfg;
  nearest_cfg.slip = cost_cfg;
  nearest_cfg.no_answer_cost = o.unknown_slip_cost;
  // The nearest-answer rule (TraversalCost.hpp): < 0 when no rung answers.
  auto no_answer_nearest = [&](double pitch, double roll, int sim_class) -> float {
    const int m = sim_class >= 0 && static_cast<std::size_t>(sim_class) < sim_to_model.size()
                      ? sim_to_model[static_cast<std::size_t>(sim_class)]
                      : -1;
    if (m < 0) return -1.0f;
    bool answered = false;
    auto ask = [&](double rung_pitch, double rung_roll, double& slip_pct, double& sigma_pct) {
      const SlipAxisPrediction a = regressor->predict(m, rung_pitch * kDeg, rung_roll * kDeg, SlipAxis::X);
      slip_pct = a.slip_pct;
      sigma_pct = a.sigma_pct;
      answered = a.valid;
      return a.valid;
    };
    std::uint32_t questions = 0;
    const float c = no_answer_nearest_cost(nearest_cfg, pitch, roll, ask, questions);
    return answered ? c : -1.0f;
  };
  // The first valid answer at pitch x kNoAnswerBoundFactors[i], no roll, as a slip cost; -1: none
  // (or a downhill/level move: no bound).
  auto no_answer_bound = [&](double pitch, double roll, int sim_class) -> float {
    const int m = sim_class >= 0 && static_cast<std::size_t>(sim_class) < sim_to_model.size()
                      ? sim_to_model[static_cast<std::size_t>(sim_class)]
                      : -1;
    if (m < 0 || !(pitch > 0.0)) return -1.0f;
    for (int i = 0; i < kNoAnswerBoundSteps; ++i) {
      const double f = kNoAnswerBoundFactors[i];
      if (f == 1.0 && roll == 0.0) continue;  // the question already asked
      const SlipAxisPrediction a = regressor->predict(m, pitch * f * kDeg, 0.0, SlipAxis::X);
      if (!a.valid) continue;
      SlipPrediction b;
      b.known = true;
      b.slip_pct[0] = a.slip_pct;
      b.sigma_pct[0] = a.sigma_pct;
      return cost_model.cost_of(b);
    }
    return -1.0f;
  };
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const std::size_t idx = static_cast<std::size_t>(j) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i);
      const double x = x0 + (i + 0.5) * o.cell_m, y = y0 + (j + 0.5) * o.cell_m;
      double gx = 0, gy = 0;
      t.gradient(x, y, 0.6, gx, gy);
      gxv[idx] = gx;
      gyv[idx] = gy;
      cls[idx] = t.class_at(x, y);
      const double slope_deg = std::atan(std::hypot(gx, gy)) * kDeg;
      geo[idx] = !t.inside(x, y) || slope_deg > o.max_slope_deg ? kLethal : static_cast<float>(slope_deg * o.slope_cost_per_deg);
      for (int k = 0; k < 8; ++k) {
        double pitch = 0, roll = 0;
        slope_along(gx, gy, move_heading_rad(k), pitch, roll);
        SlipPrediction p;
        if (learned) {
          const int m = cls[idx] >= 0 && static_cast<std::size_t>(cls[idx]) < sim_to_model.size()
                            ? sim_to_model[static_cast<std::size_t>(cls[idx])]
                            : -1;
          if (m >= 0) {
            const SlipAxisPrediction a = regressor->predict(m, pitch * kDeg, roll * kDeg, SlipAxis::X);
            p.known = a.valid;
            p.slip_pct[0] = a.slip_pct;
            p.sigma_pct[0] = a.sigma_pct;
          }
        } else {
          const sim::SlipPct s = sim::model_slip(t.classes[static_cast<std::size_t>(cls[idx])].slip, pitch, roll);
          p.known = true;
          p.slip_pct[0] = s.x;
        }
        ++moves;
        float c = cost_model.cost_of(p);
        if (!p.known) {
          ++unknown_moves;
          // The flight planner's rule (TraversalCost.hpp, PlannerStage): an uphill move without a
          // valid answer costs at least the answer at a gentler pitch without roll.
          if (learned && o.no_answer_nearest) {
            const float nearest = no_answer_nearest(pitch, roll, cls[idx]);
            if (nearest >= 0.0f) {
              ++bounded_moves;
              c = nearest;
            }
          } else {
            const float bound = learned ? no_answer_bound(pitch, roll, cls[idx]) : -1.0f;
            if (bound >= 0.0f) {
              ++bounded_moves;
              c = std::max(c, bound);
            }
          }
        }
        slip_dir[static_cast<std::size_t>(k) * n + idx] = c;
      }
    }
  }

  GridPlanner planner;
  if (planner.init(arena, static_cast<std::int32_t>(n)) != Status::Ok) return fail("planner init");
  auto cell_of = [&](double x, double y) {
    return GridCell{std::clamp(static_cast<int>((x - x0) / o.cell_m), 0, w - 1),
                    std::clamp(static_cast<int>((y - y0) / o.cell_m), 0, h - 1)};
  };
  PlanQuery q;
  q.cell_cost = geo.data();
  q.width = w;
  q.height = h;
  q.cell_m = o.cell_m;
  q.start = cell_of(sc.start_x, sc.start_y);
  q.goal = cell_of(sc.goal_x, sc.goal_y);
  q.lethal_cost = kLethal;
  std::vector<GridCell> paths[2];
  double plan_cost[2] = {0, 0};
  bool no_path[2] = {false, false};
  for (int v = 0; v < 2; ++v) {
    q.directional_cost = v == 1 ? slip_dir.data() : nullptr;
    PlanResult r;
    const Status s = planner.plan(q, r);
    // Empty: no route avoids the lethal cells/moves, an answer of the planner (reported); any other
    // refusal is a fault of this tool's query.
    if (s == Status::Empty) {
      no_path[v] = true;
      continue;
    }
    if (s != Status::Ok) return fail(std::string("planner (") + (v ? "slip-aware" : "geometric") + "): " + to_string(s));
    paths[v].assign(r.cells, r.cells + r.length);
    plan_cost[v] = r.cost;
  }

  // Drive both paths in the truth.
  auto drive = [&](const std::vector<GridCell>& path) {
    PathScore ps;
    double stuck_run = 0, slip_weighted = 0;
    for (std::size_t k = 1; k < path.size(); ++k) {
      const double dx = (path[k].x - path[k - 1].x) * o.cell_m, dy = (path[k].y - path[k - 1].y) * o.cell_m;
      const double d = std::hypot(dx, dy), hd = std::atan2(dy, dx);
      const std::size_t idx = static_cast<std::size_t>(path[k].y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(path[k].x);
      double pitch = 0, roll = 0;
      slope_along(gxv[idx], gyv[idx], hd, pitch, roll);
      const double s = sim::model_slip(t.classes[static_cast<std::size_t>(cls[idx])].slip, pitch, roll).x;
      ps.length_m += d;
      slip_weighted += d * s;
      ps.max_slip_pct = std::max(ps.max_slip_pct, s);
      ps.slip_loss_m += d * std::max(0.0, s) / 100.0;
      ps.time_s += d / (o.speed_mps * std::max(0.02, 1.0 - std::max(0.0, s) / 100.0));
      stuck_run = s >= o.stuck_slip_pct ? stuck_run + d : 0.0;
      if (!ps.stuck && stuck_run >= o.stuck_distance_m) {
        ps.stuck = true;
        ps.stuck_at_m = ps.length_m;
      }
    }
    ps.mean_slip_pct = ps.length_m > 0 ? slip_weighted / ps.length_m : 0;
    return ps;
  };
  PathScore geo_score = drive(paths[0]), slip_score = drive(paths[1]);
  geo_score.no_path = no_path[0];
  slip_score.no_path = no_path[1];

  auto to_json = [](const PathScore& s, double cost, std::size_t cells) {
    ground::JsonObject j;
    j.add("no_path", s.no_path);
    if (s.no_path) return j.str(4);  // nothing was driven: no length, slip or time to report
    j.add("length_m", s.length_m)
        .add("mean_true_slip_pct", s.mean_slip_pct)
        .add("max_true_slip_pct", s.max_slip_pct)
        .add("accumulated_slip_m", s.slip_loss_m)
        .add("time_s", s.time_s)
        .add("stuck", s.stuck)
        .add("plan_cost", cost)
        .add("cells", static_cast<std::uint64_t>(cells));
    if (s.stuck) j.add("stuck_after_m", s.stuck_at_m);
    return j.str(4);
  };
  ground::JsonObject j;
  j.add("scenario", o.scenario)
      .add("seed", static_cast<std::uint64_t>(o.seed))
      .add("slip_model", learned ? "learned (" + o.models_dir + "/slip.model)" : "oracle (simulator curves)")
      .add("unknown_slip_fraction", moves ? static_cast<double>(unknown_moves) / static_cast<double>(moves) : 0.0)
      .add("unknown_slip_bounded_fraction", moves ? static_cast<double>(bounded_moves) / static_cast<double>(moves) : 0.0)
      .add("no_answer_nearest", o.no_answer_nearest)
      .add("stuck_rule", "true slip >= " + std::to_string(static_cast<int>(o.stuck_slip_pct)) + "% for >= " +
                             std::to_string(o.stuck_distance_m) + " m")
      .add_raw("geometric_only", to_json(geo_score, plan_cost[0], paths[0].size()))
      .add_raw("slip_aware", to_json(slip_score, plan_cost[1], paths[1].size()));
  if (!j.write(o.out_dir + "/metrics.json")) return fail("cannot write metrics.json");

  // Picture: classes shaded by slope, both paths.
  const int ppc = 8;
  cv::Mat img(h * ppc + 80, w * ppc, CV_8UC3, cv::Scalar(255, 255, 255));
  static const cv::Scalar kClass[] = {{70, 110, 160}, {120, 210, 240}, {150, 150, 150}, {90, 90, 90}, {60, 60, 60}};
  for (int jj = 0; jj < h; ++jj) {
    for (int ii = 0; ii < w; ++ii) {
      const std::size_t idx = static_cast<std::size_t>(jj) * static_cast<std::size_t>(w) + static_cast<std::size_t>(ii);
      const double shade = 1.0 - std::min(0.6, std::atan(std::hypot(gxv[idx], gyv[idx])) * kDeg / 40.0);
      const cv::Scalar c = kClass[static_cast<std::size_t>(cls[idx]) % 5] * shade;
      cv::rectangle(img, cv::Point(ii * ppc, (h - 1 - jj) * ppc), cv::Point((ii + 1) * ppc - 1, (h - jj) * ppc - 1), c,
                    cv::FILLED);
    }
  }
  const cv::Scalar path_colour[2] = {{0, 0, 220}, {0, 160, 0}};
  for (int v = 0; v < 2; ++v) {
    for (std::size_t k = 1; k < paths[v].size(); ++k) {
      auto P = [&](const GridCell& c) { return cv::Point(c.x * ppc + ppc / 2, (h - 1 - c.y) * ppc + ppc / 2); };
      cv::line(img, P(paths[v][k - 1]), P(paths[v][k]), path_colour[v], 3, cv::LINE_AA);
    }
  }
  char line[256];
  if (geo_score.no_path) {
    std::snprintf(line, sizeof(line), "red: geometry only: NO PATH (every route crosses a lethal cell)");
  } else {
    std::snprintf(line, sizeof(line), "red: geometry only, %.1f m, mean true slip %.0f%%, %s", geo_score.length_m,
                  geo_score.mean_slip_pct, geo_score.stuck ? "STUCK" : "not stuck");
  }
  cv::putText(img, line, {8, h * ppc + 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, path_colour[0], 1, cv::LINE_AA);
  if (slip_score.no_path) {
    std::snprintf(line, sizeof(line), "green: geometry + slip: NO PATH (every route crosses a lethal move, %s model)",
                  learned ? "learned" : "oracle");
  } else {
    std::snprintf(line, sizeof(line), "green: geometry + slip, %.1f m, mean true slip %.0f%%, %s (%s model)",
                  slip_score.length_m, slip_score.mean_slip_pct, slip_score.stuck ? "STUCK" : "not stuck",
                  learned ? "learned" : "oracle");
  }
  cv::putText(img, line, {8, h * ppc + 50}, cv::FONT_HERSHEY_SIMPLEX, 0.5, path_colour[1], 1, cv::LINE_AA);
  cv::putText(img, "terrain: soil brown, sand yellow, gravel grey; darker = steeper", {8, h * ppc + 72},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  try {
    cv::imwrite(o.out_dir + "/plan.png", img);
  } catch (const cv::Exception&) {
  }
  if (report) *report = "geometric: " + describe(geo_score) + " | slip-aware: " + describe(slip_score);
  return 0;
}

}  // namespace slipnav::planning

namespace slipnav::app {

Job declare_plan_eval(CLI::App& cmd) {
  auto o = std::make_shared<planning::PlanEvalOptions>();
  auto flat = std::make_shared<bool>(false);
  cmd.add_option("--scenario", o->scenario, "scenario with a goal to plan to")->check(one_of(sim::scenario_list()));
  cmd.add_option("--seed", o->seed, "scenario seed");
  cmd.add_option("--out", o->out_dir, "output directory: metrics.json, plan.png");
  cmd.add_option("--models", o->models_dir, "slip.model + terrain.model to plan with (empty: the simulator's curves)");
  cmd.add_option("--lethal-slip-pct", o->lethal_slip_pct, "a move whose slip + sigma exceeds this is never made");
  cmd.add_flag("--no-answer-flat", *flat,
               "price a move the model has no answer for by the rule before (2.0 and the uphill bound), not its nearest answer");
  return [o, flat] {
    o->no_answer_nearest = !*flat;
    std::string report, err;
    if (planning::run_plan_eval(*o, &report, &err) != 0) {
      std::fprintf(stderr, "slipnav: plan-eval: %s\n", err.c_str());
      return kExitFailed;
    }
    std::printf("slipnav plan-eval: %s -> %s/metrics.json, plan.png\n", report.c_str(), o->out_dir.c_str());
    return kExitOk;
  };
}

}  // namespace slipnav::app
