#include "components/map/ElevationMap.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "platform/base/Assert.hpp"

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {map_event::kBadPoint, Severity::Warning, "map.bad_points", {"frame", "bad_points"}},
    {map_event::kOutOfWindow, Severity::Debug, "map.out_of_window", {"frame", "points"}},
};
}  // namespace

EventTable ElevationMap::event_table() const { return slipnav::event_table(kEvents); }

Status ElevationMap::on_init(const InitContext& ctx) {
  if (!(config_.cell_m > 0.01f) || !(config_.size_m >= config_.cell_m)) return Status::InvalidArgument;
  const double cells = std::round(static_cast<double>(config_.size_m) / config_.cell_m);
  if (cells < 3 || cells > kMaxCellsPerSide) return Status::InvalidArgument;
  if (config_.neighbourhood_radius < 1 || config_.neighbourhood_radius > kMaxNeighbourhoodRadius) {
    return Status::InvalidArgument;
  }
  const std::int32_t side = 2 * config_.neighbourhood_radius + 1;
  if (config_.min_cells_for_fit < 3 || config_.min_cells_for_fit > side * side) return Status::InvalidArgument;
  if (config_.min_points_per_cell < 1) return Status::InvalidArgument;
  n_ = static_cast<std::int32_t>(cells);
  const std::size_t count = static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  cells_ = ctx.arena->take<MapCell>(count);
  slopes_ = ctx.arena->take<CellSlope>(count);
  dirty_ = ctx.arena->take<std::uint8_t>(count);
  if (cells_ == nullptr || slopes_ == nullptr || dirty_ == nullptr) return Status::CapacityExceeded;
  ox_ = -(n_ / 2);  // centred on the world origin until the first recentre()
  oy_ = -(n_ / 2);
  ch_points_ = add_channel("points_fused", "count");
  ch_pending_ = add_channel("slopes_pending", "cells");
  ch_bad_ = add_channel("points_bad", "count");
  return Status::Ok;
}

void ElevationMap::on_step(const CycleContext& ctx) {
  (void)update_slopes(*ctx.budget);
  publish(ch_points_, static_cast<double>(points_fused_));
  publish(ch_pending_, static_cast<double>(dirty_count_));
  publish(ch_bad_, static_cast<double>(points_bad_));
}

void ElevationMap::clear_cell(std::int32_t index) {
  cells_[index] = MapCell{};
  slopes_[index] = CellSlope{};
  if (dirty_[index] != 0) {
    dirty_[index] = 0;
    --dirty_count_;
  }
  ++cells_cleared_;
}

void ElevationMap::recentre(double x_m, double y_m) {
  if (n_ == 0 || !std::isfinite(x_m) || !std::isfinite(y_m)) return;
  const std::int64_t cx = static_cast<std::int64_t>(std::floor(x_m / config_.cell_m));
  const std::int64_t cy = static_cast<std::int64_t>(std::floor(y_m / config_.cell_m));
  const std::int64_t nx = cx - n_ / 2;
  const std::int64_t ny = cy - n_ / 2;
  const std::int64_t dx = nx - ox_;
  const std::int64_t dy = ny - oy_;
  if (dx == 0 && dy == 0) return;
  const std::int64_t n = n_;
  // Columns leaving the window: old [ox, ox+n) minus new [nx, nx+n). Their storage columns are
  // reused by the entering columns, so clearing them is all the scroll needs.
  if (dx != 0) {
    const std::int64_t shift = dx > 0 ? dx : -dx;
    const std::int64_t leaving = shift >= n ? n : shift;
    const std::int64_t first = dx > 0 ? ox_ : ox_ + n - leaving;
    for (std::int64_t c = 0; c < leaving; ++c) {
      const std::int32_t s = storage_of(first + c);
      for (std::int32_t r = 0; r < n_; ++r) clear_cell(r * n_ + s);
    }
  }
  if (dy != 0) {
    const std::int64_t shift = dy > 0 ? dy : -dy;
    const std::int64_t leaving = shift >= n ? n : shift;
    const std::int64_t first = dy > 0 ? oy_ : oy_ + n - leaving;
    for (std::int64_t c = 0; c < leaving; ++c) {
      const std::int32_t s = storage_of(first + c);
      for (std::int32_t col = 0; col < n_; ++col) clear_cell(s * n_ + col);
    }
  }
  ox_ = nx;
  oy_ = ny;
  // Cells next to the window's borders lost neighbours that scrolled out: refit them.
  const std::int32_t r = config_.neighbourhood_radius;
  for (std::int32_t k = 0; k < n_; ++k) {
    for (std::int32_t b = 0; b < r && b < n_; ++b) {
      const std::int32_t lo = b, hi = n_ - 1 - b;
      const std::int32_t edge[4][2] = {{lo, k}, {hi, k}, {k, lo}, {k, hi}};  // (col, row) offsets
      for (const auto& e : edge) {
        const std::int32_t idx = storage_of(oy_ + e[1]) * n_ + storage_of(ox_ + e[0]);
        if (cells_[idx].count > 0 && dirty_[idx] == 0) {
          dirty_[idx] = 1;
          ++dirty_count_;
        }
      }
    }
  }
  centred_ = true;
}

void ElevationMap::mark_dirty_around(std::int64_t gx, std::int64_t gy) {
  const std::int32_t r = config_.neighbourhood_radius;
  for (std::int32_t dy = -r; dy <= r; ++dy) {
    const std::int64_t y = gy + dy;
    if (y < oy_ || y >= oy_ + n_) continue;
    for (std::int32_t dx = -r; dx <= r; ++dx) {
      const std::int64_t x = gx + dx;
      if (x < ox_ || x >= ox_ + n_) continue;
      const std::int32_t idx = storage_of(y) * n_ + storage_of(x);
      if (dirty_[idx] == 0) {
        dirty_[idx] = 1;
        ++dirty_count_;
      }
    }
  }
}

void ElevationMap::fuse(const Eigen::Vector3d& p, const Eigen::Vector3d& origin, bool& bad) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
    ++points_bad_;
    ++frame_bad_;
    bad = true;
    return;
  }
  const double range = (p - origin).norm();
  if (config_.max_range_m > 0.0f && range > config_.max_range_m) {
    ++points_far_;
    return;
  }
  const double fx = std::floor(p.x() / config_.cell_m);
  const double fy = std::floor(p.y() / config_.cell_m);
  if (fx < static_cast<double>(ox_) || fx >= static_cast<double>(ox_ + n_) || fy < static_cast<double>(oy_) ||
      fy >= static_cast<double>(oy_ + n_)) {
    ++points_outside_;
    ++frame_outside_;
    return;
  }
  const std::int64_t gx = static_cast<std::int64_t>(fx);
  const std::int64_t gy = static_cast<std::int64_t>(fy);
  const std::int32_t idx = storage_of(gy) * n_ + storage_of(gx);
  MapCell& c = cells_[idx];
  const double z = p.z();
  const std::uint32_t frame_tag = static_cast<std::uint32_t>(frames_ & 0xFFFFFFFFu);
  if (c.count == 0) {
    c.count = 1;
    c.mean_z = z;
    c.m2 = 0;
    c.min_z = static_cast<float>(z);
    c.max_z = static_cast<float>(z);
    c.min_range_m = static_cast<float>(range);
  } else {
    ++c.count;  // Welford
    const double delta = z - c.mean_z;
    c.mean_z += delta / static_cast<double>(c.count);
    c.m2 += delta * (z - c.mean_z);
    if (z < c.min_z) c.min_z = static_cast<float>(z);
    if (z > c.max_z) c.max_z = static_cast<float>(z);
    if (range < c.min_range_m) c.min_range_m = static_cast<float>(range);
  }
  ++points_fused_;
  if (c.last_frame != frame_tag || c.count == 1) {  // first point of this frame in this cell
    c.last_frame = frame_tag;
    mark_dirty_around(gx, gy);
  }
}

Status ElevationMap::insert(const MapPoint* points, std::size_t n, const Eigen::Vector3d& sensor_origin) {
  if (n_ == 0) return Status::NotInitialized;
  if (points == nullptr && n > 0) return Status::InvalidArgument;
  ++frames_;
  frame_bad_ = 0;
  frame_outside_ = 0;
  bool bad = !std::isfinite(sensor_origin.x()) || !std::isfinite(sensor_origin.y()) ||
             !std::isfinite(sensor_origin.z());
  if (bad) {
    emit(Severity::Warning, map_event::kBadPoint, static_cast<std::int64_t>(frames_), static_cast<std::int64_t>(n));
    points_bad_ += n;
    return Status::BadData;
  }
  for (std::size_t i = 0; i < n; ++i) {
    fuse(Eigen::Vector3d(points[i].x, points[i].y, points[i].z), sensor_origin, bad);
  }
  if (frame_bad_ > 0) {
    emit(Severity::Warning, map_event::kBadPoint, static_cast<std::int64_t>(frames_),
         static_cast<std::int64_t>(frame_bad_));
  }
  if (frame_outside_ > 0) {
    emit(Severity::Debug, map_event::kOutOfWindow, static_cast<std::int64_t>(frames_),
         static_cast<std::int64_t>(frame_outside_));
  }
  return bad ? Status::BadData : Status::Ok;
}

std::size_t ElevationMap::insert_some(const MapPoint* points, std::size_t n, std::size_t first,
                                      const Eigen::Vector3d& sensor_origin, WorkBudget& budget, Status* status) {
  if (status != nullptr) *status = Status::Ok;
  if (n_ == 0) {
    if (status != nullptr) *status = Status::NotInitialized;
    return n;
  }
  if ((points == nullptr && n > 0) || first > n || !sensor_origin.allFinite()) {
    if (status != nullptr) *status = Status::InvalidArgument;
    return n;  // nothing more to do with this frame
  }
  if (first == 0) {
    ++frames_;
    frame_bad_ = 0;
    frame_outside_ = 0;
  }
  bool bad = false;
  const std::uint64_t bad_before = frame_bad_;
  std::size_t i = first;
  for (; i < n && budget.take(1); ++i) {
    fuse(Eigen::Vector3d(points[i].x, points[i].y, points[i].z), sensor_origin, bad);
  }
  if (frame_bad_ > bad_before) {
    emit(Severity::Warning, map_event::kBadPoint, static_cast<std::int64_t>(frames_),
         static_cast<std::int64_t>(frame_bad_ - bad_before));
  }
  if (bad && status != nullptr) *status = Status::BadData;
  return i;
}

Status ElevationMap::insert(const MapPoint* points, std::size_t n, const Pose3& world_from_points,
                            const Eigen::Vector3d& sensor_origin_world) {
  if (n_ == 0) return Status::NotInitialized;
  if (points == nullptr && n > 0) return Status::InvalidArgument;
  ++frames_;
  frame_bad_ = 0;
  frame_outside_ = 0;
  bool bad = !sensor_origin_world.allFinite() || !world_from_points.t.allFinite() ||
             !world_from_points.q.coeffs().allFinite();
  if (bad) {
    emit(Severity::Warning, map_event::kBadPoint, static_cast<std::int64_t>(frames_), static_cast<std::int64_t>(n));
    points_bad_ += n;
    return Status::BadData;
  }
  const Eigen::Matrix3d rot = world_from_points.q.normalized().toRotationMatrix();
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d p;
    p.noalias() = rot * Eigen::Vector3d(points[i].x, points[i].y, points[i].z);
    p += world_from_points.t;
    fuse(p, sensor_origin_world, bad);
  }
  if (frame_bad_ > 0) {
    emit(Severity::Warning, map_event::kBadPoint, static_cast<std::int64_t>(frames_),
         static_cast<std::int64_t>(frame_bad_));
  }
  return bad ? Status::BadData : Status::Ok;
}

void ElevationMap::fit_cell(std::int32_t index) {
  CellSlope out;
  const std::int32_t sx = index % n_;
  const std::int32_t sy = index / n_;
  const std::int64_t gx = global_col(sx);
  const std::int64_t gy = global_row(sy);
  const MapCell& centre = cells_[index];
  ++slopes_computed_;
  if (centre.count < config_.min_points_per_cell) {
    slopes_[index] = out;  // no height here: unknown, never guessed from the neighbours
    return;
  }
  const std::int32_t r = config_.neighbourhood_radius;
  const double h = config_.cell_m;
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atz = Eigen::Vector3d::Zero();
  double ztz = 0;
  double floor_var = 0;  // sum over support cells of noise^2 / count (variance of a cell mean)
  std::int32_t m = 0;
  std::uint32_t points = 0;
  const double noise2 = static_cast<double>(config_.height_noise_m) * config_.height_noise_m;
  for (std::int32_t dy = -r; dy <= r; ++dy) {
    const std::int64_t y = gy + dy;
    if (y < oy_ || y >= oy_ + n_) continue;
    for (std::int32_t dx = -r; dx <= r; ++dx) {
      const std::int64_t x = gx + dx;
      if (x < ox_ || x >= ox_ + n_) continue;
      const MapCell& c = cells_[storage_of(y) * n_ + storage_of(x)];
      if (c.count < config_.min_points_per_cell) continue;
      // Heights relative to the centre cell's mean keep the normal equations well conditioned.
      const Eigen::Vector3d a(dx * h, dy * h, 1.0);
      const double z = c.mean_z - centre.mean_z;
      ata.noalias() += a * a.transpose();
      atz.noalias() += a * z;
      ztz += z * z;
      floor_var += noise2 / static_cast<double>(c.count);
      ++m;
      points += c.count;
    }
  }
  out.support_cells = static_cast<std::int16_t>(m);
  out.support_points = points;
  if (m < config_.min_cells_for_fit) {
    slopes_[index] = out;
    return;
  }
  Eigen::Matrix3d inv;
  bool invertible = false;
  double det = 0;
  ata.computeInverseAndDetWithCheck(inv, det, invertible, 1e-9);
  if (!invertible) {  // support cells collinear: the plane is not determined
    slopes_[index] = out;
    return;
  }
  Eigen::Vector3d coef;
  coef.noalias() = inv * atz;
  double ssr = ztz - coef.dot(atz);
  if (ssr < 0) ssr = 0;
  const double rms = std::sqrt(ssr / m);
  double s2 = m > 3 ? ssr / (m - 3) : 0.0;
  const double floor_s2 = floor_var / m;
  if (s2 < floor_s2) s2 = floor_s2;
  out.gx = static_cast<float>(coef.x());
  out.gy = static_cast<float>(coef.y());
  out.var_gx = static_cast<float>(s2 * inv(0, 0));
  out.var_gy = static_cast<float>(s2 * inv(1, 1));
  out.cov_gxy = static_cast<float>(s2 * inv(0, 1));
  out.residual_m = static_cast<float>(rms);
  out.known = true;
  // Step inside the cell: a large max - min backed by a large spread (a few noisy far-range points
  // spread max - min without raising the standard deviation much); or a rough neighbourhood.
  const bool step = (centre.max_z - centre.min_z) > config_.step_threshold_m &&
                    std::sqrt(centre.variance()) > 0.5 * config_.step_threshold_m;
  out.obstacle = step || rms > config_.residual_threshold_m;
  if (config_.max_slope_sigma_rad > 0.0f) {
    const double sigma_grad = std::sqrt(0.5 * (out.var_gx + out.var_gy));
    if (std::atan(sigma_grad) > config_.max_slope_sigma_rad) out.known = false;
  }
  slopes_[index] = out;
}

bool ElevationMap::update_slopes(WorkBudget& budget) {
  if (n_ == 0) return true;
  const std::int32_t total = n_ * n_;
  for (std::int32_t visited = 0; visited < total && dirty_count_ > 0; ++visited) {
    const std::int32_t idx = cursor_;
    if (dirty_[idx] != 0) {
      if (!budget.take(1)) break;
      fit_cell(idx);
      dirty_[idx] = 0;
      --dirty_count_;
    }
    cursor_ = cursor_ + 1 == total ? 0 : cursor_ + 1;
  }
  return dirty_count_ == 0;
}

std::int32_t ElevationMap::index_of(double x_m, double y_m) const {
  if (n_ == 0 || !std::isfinite(x_m) || !std::isfinite(y_m)) return -1;
  const double fx = std::floor(x_m / config_.cell_m);
  const double fy = std::floor(y_m / config_.cell_m);
  if (fx < static_cast<double>(ox_) || fx >= static_cast<double>(ox_ + n_) || fy < static_cast<double>(oy_) ||
      fy >= static_cast<double>(oy_ + n_)) {
    return -1;
  }
  return storage_of(static_cast<std::int64_t>(fy)) * n_ + storage_of(static_cast<std::int64_t>(fx));
}

const MapCell* ElevationMap::cell_at(double x_m, double y_m) const {
  const std::int32_t idx = index_of(x_m, y_m);
  return idx < 0 ? nullptr : &cells_[idx];
}

SlopeSample ElevationMap::slope_sample(std::int32_t index, double heading_rad) const {
  SlopeSample s;
  if (index < 0 || index >= n_ * n_) return s;
  const CellSlope& c = slopes_[index];
  s.in_map = true;
  s.obstacle = c.obstacle;
  s.support_cells = c.support_cells;
  s.support_points = c.support_points;
  if (!c.known || !std::isfinite(heading_rad)) return s;
  s.known = true;
  const double ch = std::cos(heading_rad), sh = std::sin(heading_rad);
  const double along = c.gx * ch + c.gy * sh;     // gradient . heading
  const double across = -c.gx * sh + c.gy * ch;   // gradient . left
  s.pitch_rad = std::atan(along);
  s.roll_rad = std::atan(across);
  const double var_along = ch * ch * c.var_gx + sh * sh * c.var_gy + 2 * ch * sh * c.cov_gxy;
  const double var_across = sh * sh * c.var_gx + ch * ch * c.var_gy - 2 * ch * sh * c.cov_gxy;
  s.pitch_sigma_rad = std::sqrt(var_along > 0 ? var_along : 0) / (1 + along * along);
  s.roll_sigma_rad = std::sqrt(var_across > 0 ? var_across : 0) / (1 + across * across);
  s.residual_m = c.residual_m;
  s.gradient_x = c.gx;
  s.gradient_y = c.gy;
  return s;
}

SlopeSample ElevationMap::slope_at(double x_m, double y_m, double heading_rad) const {
  return slope_sample(index_of(x_m, y_m), heading_rad);
}

std::uint64_t ElevationMap::cell_key(std::int32_t index) const {
  const std::int64_t gx = global_col(index % n_);
  const std::int64_t gy = global_row(index / n_);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(gx)) << 32) |
         static_cast<std::uint64_t>(static_cast<std::uint32_t>(gy));
}

void ElevationMap::cell_bounds(std::int32_t index, double& x0, double& y0, double& x1, double& y1) const {
  const std::int64_t gx = global_col(index % n_);
  const std::int64_t gy = global_row(index / n_);
  x0 = static_cast<double>(gx) * config_.cell_m;
  y0 = static_cast<double>(gy) * config_.cell_m;
  x1 = x0 + config_.cell_m;
  y1 = y0 + config_.cell_m;
}

void ElevationMap::cell_centre(std::int32_t index, double& x_m, double& y_m) const {
  double x0, y0, x1, y1;
  cell_bounds(index, x0, y0, x1, y1);
  x_m = 0.5 * (x0 + x1);
  y_m = 0.5 * (y0 + y1);
}

}  // namespace slipnav
