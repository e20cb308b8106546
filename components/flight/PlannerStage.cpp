#include "components/flight/PlannerStage.hpp"

#include <cmath>

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {planner_event::kGoalRefused, Severity::Error, "planner.goal_refused", {"goal_x_mm", "goal_y_mm"}},
    {planner_event::kNoPath, Severity::Warning, "planner.no_path", {"x_mm", "y_mm", "known_cells"}},
    {planner_event::kGoalReached, Severity::Info, "planner.goal_reached", {"x_mm", "y_mm", "distance_mm"}},
    {planner_event::kPathFound, Severity::Info, "planner.path_found", {"plan_id", "points", "length_mm"}},
    {planner_event::kNoProgress, Severity::Warning, "planner.no_progress", {"x_mm", "y_mm", "moved_mm"}},
};
std::int64_t mm(double m) { return std::isfinite(m) ? static_cast<std::int64_t>(std::llround(m * 1000.0)) : 0; }
}  // namespace

EventTable PlannerStage::event_table() const { return slipnav::event_table(kEvents); }

Status PlannerStage::on_init(const InitContext& ctx) {
  n_ = map_.cells_per_side();
  if (n_ <= 0) return Status::NotInitialized;  // the map is initialised first (table order)
  if (config_.replan_period_ns <= 0 || !(config_.goal_tolerance_m > 0.0) ||
      !(config_.commit_discount >= 0.0 && config_.commit_discount < 1.0) || config_.progress_window_s < 0 ||
      config_.progress_window_s > kMaxProgressWindow) {
    return Status::InvalidArgument;
  }
  const auto cells = static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  Status s = planner_.init(*ctx.arena, n_ * n_);
  if (s != Status::Ok) return s;
  s = memory_.init(*ctx.arena, config_.memory_side, config_.memory_cell_m);
  if (s != Status::Ok) return s;
  cell_cost_ = ctx.arena->take<float>(cells);
  directional_ = ctx.arena->take<float>(8 * cells);
  exit_cost_ = ctx.arena->take<float>(cells);
  if (cell_cost_ == nullptr || directional_ == nullptr || exit_cost_ == nullptr) return Status::CapacityExceeded;
  ch_state_ = add_channel("state", "enum");
  ch_cost_ = add_channel("path_cost", "m");
  goal_ok_ = config_.has_goal && std::isfinite(config_.goal_x_m) && std::isfinite(config_.goal_y_m) &&
             std::hypot(config_.goal_x_m, config_.goal_y_m) <= config_.max_goal_range_m;
  path_.state = goal_ok_ ? PlanState::Planning : PlanState::NoGoal;
  return Status::Ok;
}

void PlannerStage::publish_state(PlanState state, std::int64_t now_ns) {
  path_.state = state;
  path_.stamp_ns = now_ns;
  path_topic_.publish(path_, now_ns);
  publish(ch_state_, static_cast<double>(state));
}

// Records the rover's position once a replan while it follows a path; true when it moved less
// than min_progress_m over the whole window.
bool PlannerStage::no_progress(const Pose3& rover, double& moved_m) {
  const std::int32_t w = config_.progress_window_s;
  // Counted while it follows paths or waits without one (a dithering rover alternates both).
  if (w <= 0 || (path_.state != PlanState::Following && path_.state != PlanState::NoPath)) {
    progress_count_ = 0;
    return false;
  }
  const std::int32_t slot = progress_count_ % (w + 1);
  progress_x_[slot] = static_cast<float>(rover.t.x());
  progress_y_[slot] = static_cast<float>(rover.t.y());
  ++progress_count_;
  if (progress_count_ <= w) return false;
  const std::int32_t oldest = progress_count_ % (w + 1);
  moved_m = std::hypot(static_cast<double>(progress_x_[slot] - progress_x_[oldest]),
                       static_cast<double>(progress_y_[slot] - progress_y_[oldest]));
  return moved_m < config_.min_progress_m;
}

void PlannerStage::start_replan(const Pose3& rover, std::int64_t now_ns) {
  snap_gx_ = map_.origin_gx();
  snap_gy_ = map_.origin_gy();
  snap_x_ = rover.t.x();
  snap_y_ = rover.t.y();
  const double cell = map_.cell_m();
  const double gx = std::floor(config_.goal_x_m / cell) - static_cast<double>(snap_gx_);
  const double gy = std::floor(config_.goal_y_m / cell) - static_cast<double>(snap_gy_);
  goal_inside_ = gx >= 0 && gy >= 0 && gx < n_ && gy < n_;
  cursor_ = 0;
  known_cells_ = 0;
  last_start_ns_ = now_ns;
  phase_ = Phase::Costing;
}

// The slip cost of move heading k into a classified cell with plane gradient (gx, gy): the model's
// answer; else (no valid answer) no_answer_cost, raised for an uphill move to the cost of the
// first answer at a gentler pitch without roll (a lower bound, PlannerConfig); or, with
// cost.no_answer_nearest, the nearest answer's price (TraversalCost.hpp; counted as bounded).
float PlannerStage::move_slip_cost(const ClassDistribution& classes, double gx, double gy, int k) {
  double pitch = 0.0, roll = 0.0;
  slope_along(gx, gy, move_heading_rad(k), pitch, roll);
  SlipPrediction p;
  if (predict_cell_slip(classes, pitch, roll, model_, config_.predictor, p)) {
    const float c = slip_cost(config_.cost.slip, p);
    ++priced_known_;
    if (!(c < kLethalCost)) ++priced_lethal_;
    return c;
  }
  ++priced_no_answer_;
  if (config_.cost.no_answer_nearest) {
    bool answered = false;
    auto ask = [&](double rung_pitch, double rung_roll, double& slip_pct, double& sigma_pct) {
      SlipPrediction q;
      if (!predict_cell_slip(classes, rung_pitch, rung_roll, model_, config_.predictor, q)) return false;
      slip_pct = q.slip_pct[0];
      sigma_pct = q.sigma_pct[0];
      answered = true;
      return true;
    };
    const float c = no_answer_nearest_cost(config_.cost, pitch, roll, ask, extra_units_);
    if (answered) {
      ++priced_bounded_;
      if (!(c < kLethalCost)) ++priced_bounded_lethal_;
      return c;
    }
    return config_.cost.no_answer_unlearned_worst ? unlearned_cost(classes, pitch, roll) : c;
  }
  const float c = static_cast<float>(config_.cost.no_answer_cost);
  if (!(pitch > 0.0)) return c;  // downhill or level: no bound from gentler slopes
  for (int i = 0; i < PlannerConfig::kBoundSteps; ++i) {
    const double f = config_.no_answer_bound_factors[i];
    if (!(f > 0.0 && f <= 1.0)) break;
    if (f == 1.0 && roll == 0.0) continue;  // the question already asked
    ++extra_units_;
    if (!predict_cell_slip(classes, pitch * f, 0.0, model_, config_.predictor, p)) continue;
    const float bound = slip_cost(config_.cost.slip, p);
    ++priced_bounded_;
    if (!(bound < kLethalCost)) ++priced_bounded_lethal_;
    return bound > c ? bound : c;
  }
  return c;
}

// A move no rung answers for (its classes never learned): the worst learned class's price there
// (TraversalCost.hpp no_answer_unlearned_cost; each class asked alone, forward slip, bounded).
float PlannerStage::unlearned_cost(const ClassDistribution& classes, double pitch, double roll) {
  auto ask_class = [&](std::int32_t c, double p, double r, double& slip_pct, double& sigma_pct) {
    if (!model_.predict(c, SlipAxis::X, p, r, slip_pct, sigma_pct)) return false;
    if (slip_pct > kMaxSlipPct) slip_pct = kMaxSlipPct;  // the predictor's physical bound
    return true;
  };
  bool answered = false;
  const float c = no_answer_unlearned_cost(config_.cost, pitch, roll, classes.class_count, ask_class, extra_units_,
                                           answered);
  if (answered) ++priced_unlearned_;
  return c;
}

// True when (x, y) lies within a live learned hazard (at most SlipHazards::kMaxHazards checks).
bool PlannerStage::in_slip_hazard(double x_m, double y_m) const {
  for (std::int32_t i = 0; i < hazards_.count && i < SlipHazards::kMaxHazards; ++i) {
    if (hazards_.until_ns[i] <= now_ns_) continue;
    const double r = static_cast<double>(hazards_.radius_m[i]);
    const double dx = x_m - static_cast<double>(hazards_.x_m[i]);
    const double dy = y_m - static_cast<double>(hazards_.y_m[i]);
    if (dx * dx + dy * dy <= r * r) return true;
  }
  return false;
}

// New hazards: the pass in hand priced the cells without them, so it starts again now, and the
// progress window starts afresh (the rover backs out, then takes another way).
void PlannerStage::take_hazards(std::int64_t now_ns) {
  now_ns_ = now_ns;
  if (!hazards_in_.update(hazards_)) return;
  phase_ = Phase::Idle;
  last_start_ns_ = -1;
  progress_count_ = 0;
}

// Prices one cell of the snapshot window (window-relative index) as TraversalCost.hpp says.
void PlannerStage::cost_cell(std::int32_t cell) {
  const std::int32_t ix = cell % n_;
  const std::int32_t iy = cell / n_;
  const double h = map_.cell_m();
  const double cx = (static_cast<double>(snap_gx_ + ix) + 0.5) * h;
  const double cy = (static_cast<double>(snap_gy_ + iy) + 0.5) * h;
  const auto cells = static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  const std::int32_t storage = map_.index_of(cx, cy);  // -1: scrolled out since the snapshot
  CellSlope slope;
  if (storage >= 0) slope = map_.slope(storage);
  float geo = geometric_cost(config_.cost, slope.known, slope.obstacle, slope.gx, slope.gy);
  if (!(geo < kLethalCost) && storage >= 0 && map_.cell(storage).min_range_m > config_.cost.obstacle_trust_range_m) {
    geo = static_cast<float>(config_.cost.distant_hazard_cost);
  }
  if (geo < kLethalCost && in_slip_hazard(cx, cy)) {
    geo = kLethalCost;
    ++cells_hazard_;
  }
  cell_cost_[cell] = geo;
  if (slope.known) ++known_cells_;
  if (config_.use_slip) {
    ClassDistribution classes;
    const bool priced = slope.known && geo < kLethalCost;
    const bool classified = priced && evidence_.evidence(storage, classes);
    for (int k = 0; k < 8; ++k) {
      float c = 0.0f;
      if (classified) {
        c = move_slip_cost(classes, slope.gx, slope.gy, k);
      } else if (priced) {
        c = static_cast<float>(config_.cost.unclassified_cost);
      }
      directional_[static_cast<std::size_t>(k) * cells + static_cast<std::size_t>(cell)] = c;
    }
  }
  // Exits: the goal cell when the goal is in the window, else every edge cell, priced by the
  // distance still to go at the unknown-cell rate (in cell lengths, as GridPlanner's costs).
  float exit = kLethalCost;
  const double to_goal = std::hypot(config_.goal_x_m - cx, config_.goal_y_m - cy);
  if (goal_inside_) {
    // Every cell within the goal tolerance ends the path (one false obstacle on the goal cell
    // does not make the goal unreachable), priced by its remaining distance.
    const bool is_goal = std::floor(config_.goal_x_m / h) == static_cast<double>(snap_gx_ + ix) &&
                         std::floor(config_.goal_y_m / h) == static_cast<double>(snap_gy_ + iy);
    if (is_goal || to_goal <= config_.goal_tolerance_m) exit = static_cast<float>(to_goal / h);
  } else if (ix == 0 || iy == 0 || ix == n_ - 1 || iy == n_ - 1) {
    double e = to_goal / h * (1.0 + config_.cost.unknown_cost);
    double remembered_m = 0.0;
    if (memory_.bound_near(cx, cy, remembered_m) && remembered_m / h > e) {
      e = remembered_m / h;
      ++exits_remembered_;
    }
    if (has_exit_ && std::hypot(cx - exit_x_, cy - exit_y_) <= config_.commit_radius_m) e *= 1.0 - config_.commit_discount;
    exit = static_cast<float>(e);
  }
  exit_cost_[cell] = exit;
}

void PlannerStage::search(const CycleContext& ctx) {
  const double h = map_.cell_m();
  const auto sx = static_cast<std::int32_t>(std::floor(snap_x_ / h) - static_cast<double>(snap_gx_));
  const auto sy = static_cast<std::int32_t>(std::floor(snap_y_ / h) - static_cast<double>(snap_gy_));
  if (sx < 0 || sy < 0 || sx >= n_ || sy >= n_) {
    // The map is not centred on the rover yet (no stereo frame fused): nothing to plan over.
    if (path_.state == PlanState::Planning) return;
  }
  PlanResult r;
  Status s = Status::Empty;
  if (sx >= 0 && sy >= 0 && sx < n_ && sy < n_) {
    cell_cost_[sy * n_ + sx] = 0.0f;  // the rover is there already: never blocked by its own cell
    PlanQuery q;
    q.cell_cost = cell_cost_;
    q.width = n_;
    q.height = n_;
    q.cell_m = h;
    q.start = GridCell{sx, sy};
    q.lethal_cost = kLethalCost;
    q.directional_cost = config_.use_slip ? directional_ : nullptr;
    q.exit_cost = exit_cost_;
    s = planner_.plan(q, r);
  }
  // The work done (the run was admitted with its worst case free), charged in full.
  ctx.budget->charge(r.expansions);
  ++replans_;
  ++path_.plan_id;
  if (s != Status::Ok || r.length <= 0) {
    ++no_path_;
    has_exit_ = false;
    path_.count = 0;
    path_.reaches_goal = false;
    if (path_.state != PlanState::NoPath) emit(planner_event::kNoPath, mm(snap_x_), mm(snap_y_), known_cells_);
    publish_state(PlanState::NoPath, ctx.now_ns);
    return;
  }
  const bool was_blocked = path_.state == PlanState::NoPath;
  std::int32_t count = r.length < PlannedPath::kMaxPoints ? r.length : PlannedPath::kMaxPoints;
  for (std::int32_t i = 0; i < count; ++i) {
    path_.x_m[i] = static_cast<float>((static_cast<double>(snap_gx_ + r.cells[i].x) + 0.5) * h);
    path_.y_m[i] = static_cast<float>((static_cast<double>(snap_gy_ + r.cells[i].y) + 0.5) * h);
  }
  // A path to the goal ends at the goal point itself, not at the centre of the cell within the
  // tolerance where the search stopped (up to goal_tolerance_m from the goal). A rover standing in
  // such a cell but outside the tolerance got a one-point path, which the follower refuses
  // (STOP), and sat there until the progress monitor gave up.
  if (goal_inside_ && r.length <= PlannedPath::kMaxPoints) {
    if (count == PlannedPath::kMaxPoints) --count;  // room for the goal point
    path_.x_m[count] = static_cast<float>(config_.goal_x_m);
    path_.y_m[count] = static_cast<float>(config_.goal_y_m);
    ++count;
  }
  path_.count = count;
  remember(r);
  path_.cost = static_cast<float>(r.cost);
  path_.length_m = static_cast<float>(r.length_m);
  path_.reaches_goal = goal_inside_;
  has_exit_ = !goal_inside_;
  exit_x_ = path_.x_m[count - 1];
  exit_y_ = path_.y_m[count - 1];
  if (was_blocked) emit(planner_event::kPathFound, path_.plan_id, count, mm(r.length_m));
  publish(ch_cost_, r.cost);
  publish_state(PlanState::Following, ctx.now_ns);
}

// Every place on the path: its value rises to the cost still to go from there (CostToGoMemory).
void PlannerStage::remember(const PlanResult& r) {
  if (!memory_.enabled()) return;
  const double h = map_.cell_m();
  for (std::int32_t i = 0; i < r.length; ++i) {
    const double x = (static_cast<double>(snap_gx_ + r.cells[i].x) + 0.5) * h;
    const double y = (static_cast<double>(snap_gy_ + r.cells[i].y) + 0.5) * h;
    (void)memory_.raise(x, y, r.cost - r.g_m[i]);  // false: non-finite, nothing remembered
  }
}

void PlannerStage::on_step(const CycleContext& ctx) {
  if (!goal_ok_) {
    if (path_topic_.sequence() == 0) {
      if (config_.has_goal) emit(planner_event::kGoalRefused, mm(config_.goal_x_m), mm(config_.goal_y_m));
      publish_state(PlanState::NoGoal, ctx.now_ns);
    }
    return;
  }
  if (!poses_.has_pose() || path_.state == PlanState::GoalReached || gave_up_) return;
  take_hazards(ctx.now_ns);
  const Pose3& rover = poses_.latest();
  const double to_goal = std::hypot(config_.goal_x_m - rover.t.x(), config_.goal_y_m - rover.t.y());
  if (to_goal <= config_.goal_tolerance_m) {
    path_.count = 0;
    emit(planner_event::kGoalReached, mm(rover.t.x()), mm(rover.t.y()), mm(to_goal));
    publish_state(PlanState::GoalReached, ctx.now_ns);
    phase_ = Phase::Idle;
    return;
  }
  if (phase_ == Phase::Idle) {
    if (last_start_ns_ >= 0 && ctx.now_ns - last_start_ns_ < config_.replan_period_ns) return;
    double moved_m = 0.0;
    if (no_progress(rover, moved_m)) {
      gave_up_ = true;
      path_.count = 0;
      emit(planner_event::kNoProgress, mm(rover.t.x()), mm(rover.t.y()), mm(moved_m));
      publish_state(PlanState::NoPath, ctx.now_ns);
      return;
    }
    start_replan(rover, ctx.now_ns);
  }
  const std::int32_t total = n_ * n_;
  const std::uint32_t per_cell = config_.use_slip ? 9u : 1u;
  while (phase_ == Phase::Costing && cursor_ < total && ctx.budget->take(per_cell)) {
    extra_units_ = 0;
    cost_cell(cursor_);
    ctx.budget->charge(extra_units_);  // the bound questions, charged in full (may overdraw)
    ++cursor_;
  }
  if (phase_ == Phase::Costing && cursor_ >= total) phase_ = Phase::Search;
  // The search runs whole: only in a run whose remaining budget holds its worst case.
  if (phase_ == Phase::Search && ctx.budget->remaining() >= static_cast<std::uint32_t>(total)) {
    search(ctx);
    phase_ = Phase::Idle;
  }
}

}  // namespace slipnav
