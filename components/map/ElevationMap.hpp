#pragma once
// ElevationMap: the gravity-levelled, vehicle-centred 2-D cell map (thesis 2.6.2, docs/science.md §2).
//
// Purpose: fuse 3-D points from successive stereo frames into a square grid of cells around the
//   rover and give, per cell, the terrain slope (pitch along any query heading, roll across it)
//   from a least-squares plane over a rover-sized neighbourhood, with its residual and uncertainty,
//   plus an obstacle/step flag so that the patch indexer and the planner can skip obstacles.
// Frames: points are in the WORLD frame (z up along gravity: the stereo side levels them with the
//   IMU's gravity direction through the rover pose), so map slopes are slopes w.r.t. gravity.
//   The grid axes are the world x/y axes; cells are world-anchored: global cell (gx, gy) covers
//   [gx*cell, (gx+1)*cell) x [gy*cell, (gy+1)*cell). The window of cells_per_side^2 cells follows
//   the rover; storage is ring-indexed (storage column = gx mod n), so recentre() never moves data
//   and clears only the cells that scroll out.
// Inputs: recentre(rover x, y); insert(points, sensor origin); update_slopes(budget).
// Outputs: cell_at(x, y) (fused statistics), slope_at(x, y, heading) (SlopeSample).
// Limits: cells_per_side <= kMaxCellsPerSide; neighbourhood radius <= kMaxNeighbourhoodRadius.
//   Memory is taken once from the InitArena in init(); nothing allocates afterwards.
//
// Per-frame call sequence (flight thread, e.g. in the 5 Hz perception group):
//   map.recentre(rover_pose.t.x(), rover_pose.t.y());   // scrolls; clears cells that left
//   map.insert(points, n, sensor_origin_world);          // world-frame points of this frame
//   map.update_slopes(budget);   // sliced: recomputes dirty cells within the budget (1 unit a
//                                // cell); also run by step(), so a rate-group member resumes it
//   ... map.slope_at(x, y, heading_rad) / map.cell_at(x, y) at any time (last computed slopes).
// A cell's slope is recomputed when any cell of its neighbourhood received points since its last
// fit; slopes_pending() says how many are still waiting.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/interfaces/Pose.hpp"

namespace slipnav {

struct MapPoint {
  float x = 0, y = 0, z = 0;  // world frame, metres
};

struct ElevationMapConfig {
  float size_m = 12.0f;        // side of the square window
  float cell_m = 0.4f;         // cell side; cells_per_side = round(size_m / cell_m)
  std::int32_t neighbourhood_radius = 1;  // plane fit over (2r+1)^2 cells: 1 -> 3x3 (1.2 m)
  std::uint32_t min_points_per_cell = 3;  // a cell with fewer points has no height (unknown)
  std::int32_t min_cells_for_fit = 5;     // fewer supported neighbourhood cells -> slope unknown
  float max_range_m = 0.0f;               // points farther from the sensor are dropped (0 = keep)
  float step_threshold_m = 0.25f;         // max - min above this and stddev above half -> step
  float residual_threshold_m = 0.08f;     // plane-fit rms residual above this -> obstacle/step
  float height_noise_m = 0.02f;           // per-point height noise floor for the uncertainty
  float max_slope_sigma_rad = 0.0f;       // > 0: slopes less certain than this are unknown
};

// Fused statistics of one cell (Welford running mean and variance of the point heights).
struct MapCell {
  std::uint32_t count = 0;
  double mean_z = 0, m2 = 0;
  float min_z = 0, max_z = 0;
  float min_range_m = 0;  // closest sensor range the cell was seen from
  std::uint32_t last_frame = 0;
  double variance() const { return count > 1 ? m2 / static_cast<double>(count - 1) : 0.0; }
};

// Slope of a cell along a query heading.
struct SlopeSample {
  bool known = false;       // false: too little support (never read as level ground)
  bool obstacle = false;    // step / roughness above the thresholds (only meaningful if in_map)
  bool in_map = false;      // the point is inside the window
  double pitch_rad = 0;     // atan(gradient . heading): > 0 uphill (nose up)
  double roll_rad = 0;      // atan(gradient . left): > 0 when the ground rises to the left
  double pitch_sigma_rad = 0, roll_sigma_rad = 0;  // 1-sigma from the fit covariance
  double residual_m = 0;    // rms of the neighbourhood cell means about the plane
  double gradient_x = 0, gradient_y = 0;  // dz/dx, dz/dy of the plane
  std::int32_t support_cells = 0;
  std::uint32_t support_points = 0;
};

// The stored fit of one cell (heading independent).
struct CellSlope {
  float gx = 0, gy = 0;             // plane gradient
  float var_gx = 0, var_gy = 0, cov_gxy = 0;  // gradient covariance
  float residual_m = 0;
  std::int16_t support_cells = 0;
  bool known = false;
  bool obstacle = false;
  std::uint32_t support_points = 0;
};

namespace map_event {
constexpr std::uint8_t kBadPoint = 0x01;      // args: frame, bad points in the frame
constexpr std::uint8_t kOutOfWindow = 0x02;   // args: frame, points outside the window
}  // namespace map_event

class ElevationMap final : public Component {
 public:
  static constexpr std::int32_t kMaxCellsPerSide = 256;
  static constexpr std::int32_t kMaxNeighbourhoodRadius = 3;

  explicit ElevationMap(const ElevationMapConfig& config = ElevationMapConfig{})
      : Component("map"), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;
  const ElevationMapConfig& config() const { return config_; }

  // Moves the window so that world (x, y) is in its centre cell. Cells scrolling out are cleared
  // (and their slopes forgotten); at most cells_per_side columns + rows are touched.
  void recentre(double x_m, double y_m);
  // Fuses n world-frame points seen from sensor_origin (for the range filter and the per-cell
  // closest range). Non-finite points and points outside the window are dropped and counted;
  // returns BadData when any point was non-finite, InvalidArgument on a null array with n > 0.
  Status insert(const MapPoint* points, std::size_t n, const Eigen::Vector3d& sensor_origin);
  // Same, with points in a child frame (e.g. the levelled rover frame) mapped by world_from_points.
  Status insert(const MapPoint* points, std::size_t n, const Pose3& world_from_points,
                const Eigen::Vector3d& sensor_origin_world);
  // Sliced form of insert() for frames too large for one cycle: fuses points[first, n) until the
  // budget is spent (one work unit per point) and returns the index of the next point to fuse
  // (n when the frame is done); call again next cycle with that index. first == 0 starts a new
  // frame. *status (optional) receives BadData if any point of this slice was non-finite.
  std::size_t insert_some(const MapPoint* points, std::size_t n, std::size_t first,
                          const Eigen::Vector3d& sensor_origin, WorkBudget& budget, Status* status = nullptr);
  // Recomputes the slopes of dirty cells, one work unit each, until the budget is spent.
  // Returns true when no cell is left dirty.
  bool update_slopes(WorkBudget& budget);
  std::uint32_t slopes_pending() const { return dirty_count_; }

  // Queries (world coordinates). nullptr / in_map = false outside the window.
  const MapCell* cell_at(double x_m, double y_m) const;
  SlopeSample slope_at(double x_m, double y_m, double heading_rad) const;

  // Storage-level access for the patch indexer (index = storage slot in [0, cell_count())).
  std::int32_t cells_per_side() const { return n_; }
  std::int32_t cell_count() const { return n_ * n_; }
  float cell_m() const { return config_.cell_m; }
  // Storage index of world (x, y), or -1 outside the window.
  std::int32_t index_of(double x_m, double y_m) const;
  const MapCell& cell(std::int32_t index) const { return cells_[index]; }
  const CellSlope& slope(std::int32_t index) const { return slopes_[index]; }
  SlopeSample slope_sample(std::int32_t index, double heading_rad) const;
  // Global cell key (gx, gy) currently held by storage slot `index`: changes when the slot is
  // reused for another world cell after a scroll, so cached per-cell data can be invalidated.
  std::uint64_t cell_key(std::int32_t index) const;
  // World x/y of a storage slot's centre and lower corner.
  void cell_centre(std::int32_t index, double& x_m, double& y_m) const;
  void cell_bounds(std::int32_t index, double& x0, double& y0, double& x1, double& y1) const;
  bool has_height(std::int32_t index) const { return cells_[index].count >= config_.min_points_per_cell; }
  // Window origin: global index of the lowest column / row.
  std::int64_t origin_gx() const { return ox_; }
  std::int64_t origin_gy() const { return oy_; }

  // Counters.
  std::uint64_t frames() const { return frames_; }
  std::uint64_t points_fused() const { return points_fused_; }
  std::uint64_t points_bad() const { return points_bad_; }
  std::uint64_t points_out_of_window() const { return points_outside_; }
  std::uint64_t points_out_of_range() const { return points_far_; }
  std::uint64_t cells_cleared() const { return cells_cleared_; }
  std::uint64_t slopes_computed() const { return slopes_computed_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  std::int32_t storage_of(std::int64_t g) const {
    const std::int64_t m = g % n_;
    return static_cast<std::int32_t>(m < 0 ? m + n_ : m);
  }
  std::int64_t global_col(std::int32_t s) const { return ox_ + storage_of(s - ox_); }
  std::int64_t global_row(std::int32_t s) const { return oy_ + storage_of(s - oy_); }
  void clear_cell(std::int32_t index);
  void mark_dirty_around(std::int64_t gx, std::int64_t gy);
  void fit_cell(std::int32_t index);
  void fuse(const Eigen::Vector3d& p, const Eigen::Vector3d& origin, bool& bad);

  ElevationMapConfig config_;
  std::int32_t n_ = 0;
  MapCell* cells_ = nullptr;
  CellSlope* slopes_ = nullptr;
  std::uint8_t* dirty_ = nullptr;
  std::uint32_t dirty_count_ = 0;
  std::int32_t cursor_ = 0;
  std::int64_t ox_ = 0, oy_ = 0;  // global index of the window's lowest column / row
  bool centred_ = false;
  std::uint64_t frames_ = 0, points_fused_ = 0, points_bad_ = 0, points_outside_ = 0, points_far_ = 0;
  std::uint64_t cells_cleared_ = 0, slopes_computed_ = 0;
  std::uint64_t frame_bad_ = 0, frame_outside_ = 0;
  ChannelId ch_points_ = kInvalidChannel, ch_pending_ = kInvalidChannel, ch_bad_ = kInvalidChannel;
};

}  // namespace slipnav
