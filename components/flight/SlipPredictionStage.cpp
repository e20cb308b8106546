#include "components/flight/SlipPredictionStage.hpp"

#include <cmath>

namespace slipnav {

Status SlipPredictionStage::on_init(const InitContext& ctx) {
  const std::int32_t n = map_.cells_per_side();
  if (n <= 0) return Status::NotInitialized;  // the map must be initialised first
  Status s = slip_map_.init(*ctx.arena, n, n, map_.cell_m());
  if (s != Status::Ok) return s;
  slip_map_.set_config(config_.cost);
  logged_key_ = ctx.arena->take<std::uint64_t>(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  logged_bands_ = ctx.arena->take<std::uint8_t>(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  if (logged_key_ == nullptr || logged_bands_ == nullptr) return Status::CapacityExceeded;
  ch_known_ = add_channel("known_cells", "count");
  return Status::Ok;
}

ClassDistribution SlipPredictionStage::smoothed_classes(std::int32_t cell, const ClassDistribution& own) const {
  if (!(config_.neighbourhood_weight > 0.0f)) return own;
  double cx = 0, cy = 0;
  map_.cell_centre(cell, cx, cy);
  const double h = map_.cell_m();
  CellTerrain around[8];
  const ClassDistribution* neighbours[8] = {};
  int k = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const std::int32_t n = map_.index_of(cx + dx * h, cy + dy * h);
      if (n >= 0) {
        around[k] = index_.cached(n);
        if (around[k].state == CellTerrainState::Classified) neighbours[k] = &around[k].classes;
      }
      ++k;
    }
  }
  return vote_with_neighbours(own, neighbours, 8, config_.neighbourhood_weight);
}

bool SlipPredictionStage::evidence(std::int32_t map_cell, ClassDistribution& out) const {
  if (map_cell < 0 || map_cell >= map_.cell_count()) return false;
  const CellTerrain terrain = index_.cached(map_cell);
  if (terrain.state != CellTerrainState::Classified || !terrain.classes.valid()) return false;
  out = smoothed_classes(map_cell, terrain.classes);
  return out.valid();
}

void SlipPredictionStage::visit(std::int32_t cell, const Pose3& rover, std::int64_t stamp_ns) {
  const double heading = rover.yaw_rad();
  double cx = 0, cy = 0;
  map_.cell_centre(cell, cx, cy);
  // Slip-map coordinates: column/row relative to the map window's origin.
  const std::int32_t n = map_.cells_per_side();
  const auto gx = static_cast<std::int64_t>(std::floor(cx / map_.cell_m()));
  const auto gy = static_cast<std::int64_t>(std::floor(cy / map_.cell_m()));
  const auto ix = static_cast<std::int32_t>(gx - map_.origin_gx());
  const auto iy = static_cast<std::int32_t>(gy - map_.origin_gy());
  if (ix < 0 || iy < 0 || ix >= n || iy >= n) return;

  SlipPrediction prediction;
  const CellTerrain terrain = index_.cached(cell);
  const SlopeSample slope = map_.slope_sample(cell, heading);
  const bool evidence = terrain.state == CellTerrainState::Classified && terrain.classes.valid();
  const bool geometry = slope.known && !slope.obstacle;
  if (evidence && geometry) {
    const ClassDistribution classes = smoothed_classes(cell, terrain.classes);
    (void)predict_cell_slip(classes, slope.pitch_rad, slope.roll_rad, model_, config_.predictor, prediction);
    const double range = std::hypot(cx - rover.t.x(), cy - rover.t.y());
    (void)associator_.remember(cx, cy, classes, slope.gradient_x, slope.gradient_y, static_cast<float>(range),
                               stamp_ns);
    // Log the cell's first prediction in each range band (for scoring by range).
    const std::uint64_t key = map_.cell_key(cell);
    if (logged_key_[cell] != key) {
      logged_key_[cell] = key;
      logged_bands_[cell] = 0;
    }
    const int band = range_band(static_cast<float>(range));
    const auto bit = static_cast<std::uint8_t>(1u << band);
    if ((logged_bands_[cell] & bit) == 0) {
      PredictionRecord r;
      r.stamp_ns = stamp_ns;
      r.cell_x_m = static_cast<float>(cx);
      r.cell_y_m = static_cast<float>(cy);
      r.range_m = static_cast<float>(range);
      r.class_count = classes.class_count;
      for (int c = 0; c < kMaxTerrainClasses; ++c) r.p[c] = classes.p[c];
      r.best_class = classes.best;
      r.pitch_rad = static_cast<float>(slope.pitch_rad);
      r.roll_rad = static_cast<float>(slope.roll_rad);
      r.gradient_x = static_cast<float>(slope.gradient_x);
      r.gradient_y = static_cast<float>(slope.gradient_y);
      r.slip_x_pct = static_cast<float>(prediction.slip_pct[0]);
      r.slip_yaw_pct = static_cast<float>(prediction.slip_pct[2]);
      r.sigma_x_pct = static_cast<float>(prediction.sigma_pct[0]);
      r.known = prediction.known;
      if (records_.publish(r)) logged_bands_[cell] = static_cast<std::uint8_t>(logged_bands_[cell] | bit);
    }
  }
  if (prediction.known) {
    ++known_;
  } else {
    ++unknown_;
  }
  slip_map_.store(ix, iy, prediction, heading, stamp_ns);
}

void SlipPredictionStage::on_step(const CycleContext& ctx) {
  if (!poses_.has_pose()) return;
  const Pose3& rover = poses_.latest();
  const std::int32_t n = map_.cells_per_side();
  const double cell = map_.cell_m();
  slip_map_.set_origin(static_cast<double>(map_.origin_gx()) * cell, static_cast<double>(map_.origin_gy()) * cell);
  if (config_.classify_ahead_m >= 0.0) {
    const double yaw = rover.yaw_rad();
    index_.query_nearest(rover.t.x() + config_.classify_ahead_m * std::cos(yaw),
                         rover.t.y() + config_.classify_ahead_m * std::sin(yaw));
  } else if (!index_.region_active()) {
    const double x0 = static_cast<double>(map_.origin_gx()) * cell;
    const double y0 = static_cast<double>(map_.origin_gy()) * cell;
    index_.query_region(x0, y0, x0 + n * cell, y0 + n * cell);
  }
  const std::int32_t total = map_.cell_count();
  const std::int32_t limit =
      config_.cells_per_cycle == 0 ? total : static_cast<std::int32_t>(config_.cells_per_cycle);
  for (std::int32_t i = 0; i < limit && i < total && ctx.budget->take(1); ++i) {
    visit(cursor_, rover, ctx.now_ns);
    cursor_ = (cursor_ + 1) % total;
  }
  publish(ch_known_, static_cast<double>(slip_map_.known_cells()));
}

}  // namespace slipnav
