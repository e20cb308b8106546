#include "components/planner/CostToGoMemory.hpp"

#include <cmath>

namespace slipnav {

namespace {
constexpr double kMaxCoarse = 1.0e9;  // coarse indices stay well inside int32
}  // namespace

Status CostToGoMemory::init(InitArena& arena, std::int32_t side, double cell_m) {
  slots_ = nullptr;
  side_ = 0;
  places_ = 0;
  if (side <= 0) return Status::Ok;
  if (!(cell_m > 0.0) || !std::isfinite(cell_m) || side > 4096) return Status::InvalidArgument;
  slots_ = arena.take<Slot>(static_cast<std::size_t>(side) * static_cast<std::size_t>(side));
  if (slots_ == nullptr) return Status::CapacityExceeded;
  side_ = side;
  cell_m_ = cell_m;
  return Status::Ok;
}

bool CostToGoMemory::coarse(double x_m, double y_m, std::int32_t& cx, std::int32_t& cy) const {
  const double fx = std::floor(x_m / cell_m_);
  const double fy = std::floor(y_m / cell_m_);
  if (!(std::fabs(fx) < kMaxCoarse) || !(std::fabs(fy) < kMaxCoarse)) return false;  // also NaN
  cx = static_cast<std::int32_t>(fx);
  cy = static_cast<std::int32_t>(fy);
  return true;
}

std::int32_t CostToGoMemory::slot_of(std::int32_t cx, std::int32_t cy) const {
  const std::int32_t ix = ((cx % side_) + side_) % side_;
  const std::int32_t iy = ((cy % side_) + side_) % side_;
  return iy * side_ + ix;
}

bool CostToGoMemory::raise(double x_m, double y_m, double cost_m) {
  std::int32_t cx = 0, cy = 0;
  if (slots_ == nullptr || !std::isfinite(cost_m) || !coarse(x_m, y_m, cx, cy)) return false;
  Slot& s = slots_[slot_of(cx, cy)];
  const bool same = s.used && s.cx == cx && s.cy == cy;
  if (!s.used) ++places_;
  if (same && !(static_cast<float>(cost_m) > s.cost_m)) return true;
  s.cx = cx;  // a new place, or another that aliased onto the slot: the newest wins
  s.cy = cy;
  s.cost_m = static_cast<float>(cost_m);
  s.used = true;
  return true;
}

bool CostToGoMemory::lookup(double x_m, double y_m, double& cost_m) const {
  std::int32_t cx = 0, cy = 0;
  if (slots_ == nullptr || !coarse(x_m, y_m, cx, cy)) return false;
  const Slot& s = slots_[slot_of(cx, cy)];
  if (!s.used || s.cx != cx || s.cy != cy) return false;
  cost_m = static_cast<double>(s.cost_m);
  return true;
}

}  // namespace slipnav

namespace slipnav {

bool CostToGoMemory::bound_near(double x_m, double y_m, double& cost_m) const {
  std::int32_t cx = 0, cy = 0;
  if (slots_ == nullptr || !coarse(x_m, y_m, cx, cy)) return false;
  bool any = false;
  double best = 0.0;
  for (std::int32_t dy = -1; dy <= 1; ++dy) {
    for (std::int32_t dx = -1; dx <= 1; ++dx) {
      const Slot& s = slots_[slot_of(cx + dx, cy + dy)];
      if (!s.used || s.cx != cx + dx || s.cy != cy + dy) continue;
      const double px = (static_cast<double>(s.cx) + 0.5) * cell_m_;
      const double py = (static_cast<double>(s.cy) + 0.5) * cell_m_;
      const double v = static_cast<double>(s.cost_m) - std::hypot(px - x_m, py - y_m);
      if (!any || v > best) best = v;
      any = true;
    }
  }
  if (any) cost_m = best;
  return any;
}

}  // namespace slipnav
