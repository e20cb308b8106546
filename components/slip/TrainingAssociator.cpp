#include "components/slip/TrainingAssociator.hpp"

#include <cmath>

namespace slipnav {

Status TrainingAssociator::init(const TrainingAssociatorConfig& config, InitArena& arena) {
  if (table_ != nullptr) return Status::AlreadyInitialized;
  if (!(config.cell_size_m > 0.0) || config.capacity == 0 || config.capacity > (1u << 24) || config.max_probe == 0 ||
      config.max_age_ns <= 0 || !(config.min_range_m >= 0.0f)) {
    return Status::InvalidArgument;
  }
  std::size_t cap = 1;
  while (cap < config.capacity) cap <<= 1;
  table_ = arena.take<Entry>(cap);
  if (table_ == nullptr) return Status::CapacityExceeded;
  config_ = config;
  if (config_.max_probe > cap) config_.max_probe = static_cast<std::uint32_t>(cap);
  capacity_ = cap;
  return Status::Ok;
}

bool TrainingAssociator::cell_of(double x, double y, std::int32_t& cx, std::int32_t& cy) const {
  const double fx = std::floor(x / config_.cell_size_m);
  const double fy = std::floor(y / config_.cell_size_m);
  if (!(std::fabs(fx) < 2.0e9) || !(std::fabs(fy) < 2.0e9)) return false;  // also rejects NaN
  cx = static_cast<std::int32_t>(fx);
  cy = static_cast<std::int32_t>(fy);
  return true;
}

std::size_t TrainingAssociator::home(std::int64_t key) const {
  std::uint64_t z = static_cast<std::uint64_t>(key) + 0x9E3779B97F4A7C15ull;  // SplitMix64 finaliser
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<std::size_t>(z) & (capacity_ - 1);
}

Status TrainingAssociator::remember(double x, double y, const ClassDistribution& classes, double gradient_x,
                                    double gradient_y, float range_m, std::int64_t stamp_ns) {
  if (table_ == nullptr) return Status::NotInitialized;
  std::int32_t cx = 0, cy = 0;
  if (!cell_of(x, y, cx, cy) || !classes.valid() || classes.class_count > kMaxTerrainClasses ||
      !std::isfinite(gradient_x) || !std::isfinite(gradient_y) || !(range_m >= 0.0f)) {
    ++bad_;
    return Status::BadData;
  }
  if (range_m < config_.min_range_m) return Status::Empty;
  const std::int64_t key = key_of(cx, cy);
  const std::size_t h = home(key);
  Entry* target = nullptr;
  Entry* reusable = nullptr;
  for (std::uint32_t i = 0; i < config_.max_probe; ++i) {
    Entry& e = table_[(h + i) & (capacity_ - 1)];
    if (!e.occupied) {
      if (reusable == nullptr) reusable = &e;
      break;  // end of the probe chain: the key is not stored further on
    }
    if (e.key == key) {
      target = &e;
      break;
    }
    if (reusable == nullptr && expired(e, stamp_ns)) reusable = &e;
  }
  if (target == nullptr) {
    if (reusable == nullptr) {
      ++refused_full_;
      return Status::CapacityExceeded;
    }
    target = reusable;
    if (!target->occupied) ++stored_;
  }
  target->key = key;
  target->occupied = true;
  target->stamp_ns = stamp_ns;
  target->range_m = range_m;
  target->classes = classes;
  target->gradient_x = gradient_x;
  target->gradient_y = gradient_y;
  ++remembered_;
  return Status::Ok;
}

Status TrainingAssociator::associate(const SlipMeasurement& step, TrainingExample& out) {
  if (table_ == nullptr) return Status::NotInitialized;
  std::int32_t cx = 0, cy = 0;
  bool finite = step.valid && cell_of(step.x_world_m, step.y_world_m, cx, cy) && std::isfinite(step.heading_rad);
  for (int a = 0; a < kSlipAxes; ++a) finite = finite && std::isfinite(step.slip_pct[a]);
  if (!finite) {
    ++bad_;
    return Status::BadData;
  }
  const std::int64_t key = key_of(cx, cy);
  const std::size_t h = home(key);
  for (std::uint32_t i = 0; i < config_.max_probe; ++i) {
    const Entry& e = table_[(h + i) & (capacity_ - 1)];
    if (!e.occupied) break;
    if (e.key != key) continue;
    if (expired(e, step.end_ns) || e.stamp_ns > step.end_ns) break;
    out.seen_ns = e.stamp_ns;
    out.driven_ns = step.end_ns;
    out.cell_x = cx;
    out.cell_y = cy;
    out.seen_range_m = e.range_m;
    out.classes = e.classes;
    out.gradient_x = e.gradient_x;
    out.gradient_y = e.gradient_y;
    // The slopes along and across the heading driven, by the rule the planner asks its moves by.
    slope_along(e.gradient_x, e.gradient_y, step.heading_rad, out.pitch_rad, out.roll_rad);
    for (int a = 0; a < kSlipAxes; ++a) out.slip_pct[a] = step.slip_pct[a];
    ++paired_;
    return Status::Ok;
  }
  ++unmatched_;
  return Status::Empty;
}

}  // namespace slipnav
