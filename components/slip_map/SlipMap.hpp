#pragma once
// SlipMap: the slip prediction map and the slip cost the planner uses. A world-aligned grid of
// cells (same geometry as the elevation map), each holding the latest prediction along a query
// heading, when it was made, and its traversal cost. Fixed capacity; storage from the InitArena.
//
// Slip cost (configurable): unknown cells cost unknown_cost; known cells cost
//   weight_per_pct · max(0, slip_x + sigma_weight · σ_x)  (a pessimistic slip),
// and become non-traversable (kLethalCost) when that pessimistic slip exceeds lethal_slip_pct.
#include <cstddef>
#include <cstdint>

#include "components/interfaces/Slip.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

struct SlipCostConfig {
  double weight_per_pct = 0.05;   // cost per percent of slip (1.0 = one extra cell length)
  double sigma_weight = 1.0;      // how pessimistic: slip + k σ
  double lethal_slip_pct = 60.0;  // above this the cell is non-traversable
  double unknown_cost = 0.5;      // cost of a cell without prediction (neither free nor forbidden)
};

constexpr float kLethalCost = 1.0e30f;

// The slip cost rule above for one prediction (known or not) under `config`.
float slip_cost(const SlipCostConfig& config, const SlipPrediction& p);

struct SlipCell {
  SlipPrediction prediction;
  double heading_rad = 0.0;
  std::int64_t stamp_ns = -1;  // -1: never predicted
  float cost = 0.0f;
};

class SlipMap {
 public:
  // cells_x × cells_y cells of cell_m metres; origin = world position of cell (0,0)'s corner.
  Status init(InitArena& arena, std::int32_t cells_x, std::int32_t cells_y, double cell_m);
  void set_config(const SlipCostConfig& config) { config_ = config; }
  void set_origin(double origin_x_m, double origin_y_m) {
    origin_x_m_ = origin_x_m;
    origin_y_m_ = origin_y_m;
  }
  void clear();
  // Stores a prediction (known or unknown) for cell (ix, iy) and computes its cost.
  void store(std::int32_t ix, std::int32_t iy, const SlipPrediction& p, double heading_rad, std::int64_t stamp_ns);
  float cost_of(const SlipPrediction& p) const;

  bool cell_of(double x_m, double y_m, std::int32_t& ix, std::int32_t& iy) const;
  const SlipCell& cell(std::int32_t ix, std::int32_t iy) const { return cells_[index(ix, iy)]; }
  std::int32_t cells_x() const { return cells_x_; }
  std::int32_t cells_y() const { return cells_y_; }
  double cell_m() const { return cell_m_; }
  double origin_x_m() const { return origin_x_m_; }
  double origin_y_m() const { return origin_y_m_; }
  std::uint64_t known_cells() const;

 private:
  std::size_t index(std::int32_t ix, std::int32_t iy) const {
    return static_cast<std::size_t>(iy) * static_cast<std::size_t>(cells_x_) + static_cast<std::size_t>(ix);
  }
  SlipCell* cells_ = nullptr;
  std::int32_t cells_x_ = 0;
  std::int32_t cells_y_ = 0;
  double cell_m_ = 0.0;
  double origin_x_m_ = 0.0;
  double origin_y_m_ = 0.0;
  SlipCostConfig config_;
};

}  // namespace slipnav
