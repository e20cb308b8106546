#include "components/slip_map/SlipMap.hpp"

#include <cmath>

#include "platform/base/Assert.hpp"

namespace slipnav {

Status SlipMap::init(InitArena& arena, std::int32_t cells_x, std::int32_t cells_y, double cell_m) {
  if (cells_ != nullptr) return Status::AlreadyInitialized;
  if (cells_x <= 0 || cells_y <= 0 || cells_x > 4096 || cells_y > 4096 || !(cell_m > 0.0)) {
    return Status::InvalidArgument;
  }
  cells_ = arena.take<SlipCell>(static_cast<std::size_t>(cells_x) * static_cast<std::size_t>(cells_y));
  if (cells_ == nullptr) return Status::CapacityExceeded;
  cells_x_ = cells_x;
  cells_y_ = cells_y;
  cell_m_ = cell_m;
  return Status::Ok;
}

void SlipMap::clear() {
  for (std::int32_t i = 0; i < cells_x_ * cells_y_; ++i) cells_[i] = SlipCell{};
}

float slip_cost(const SlipCostConfig& config, const SlipPrediction& p) {
  if (!p.known) return static_cast<float>(config.unknown_cost);
  const double pessimistic = p.slip_pct[0] + config.sigma_weight * p.sigma_pct[0];
  if (!(pessimistic <= config.lethal_slip_pct)) return kLethalCost;  // NaN is lethal too
  const double positive = pessimistic > 0.0 ? pessimistic : 0.0;
  return static_cast<float>(config.weight_per_pct * positive);
}

float SlipMap::cost_of(const SlipPrediction& p) const { return slip_cost(config_, p); }

void SlipMap::store(std::int32_t ix, std::int32_t iy, const SlipPrediction& p, double heading_rad,
                    std::int64_t stamp_ns) {
  SLIPNAV_ASSERT(cells_ != nullptr);
  if (ix < 0 || iy < 0 || ix >= cells_x_ || iy >= cells_y_) return;
  SlipCell& c = cells_[index(ix, iy)];
  c.prediction = p;
  c.heading_rad = heading_rad;
  c.stamp_ns = stamp_ns;
  c.cost = cost_of(p);
}

bool SlipMap::cell_of(double x_m, double y_m, std::int32_t& ix, std::int32_t& iy) const {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) return false;
  const double fx = std::floor((x_m - origin_x_m_) / cell_m_);
  const double fy = std::floor((y_m - origin_y_m_) / cell_m_);
  if (fx < 0 || fy < 0 || fx >= cells_x_ || fy >= cells_y_) return false;
  ix = static_cast<std::int32_t>(fx);
  iy = static_cast<std::int32_t>(fy);
  return true;
}

std::uint64_t SlipMap::known_cells() const {
  std::uint64_t n = 0;
  for (std::int32_t i = 0; i < cells_x_ * cells_y_; ++i) n += cells_[i].prediction.known ? 1 : 0;
  return n;
}

}  // namespace slipnav
