#pragma once
// Slope scoring against a truth height field (ground tool; also used by the unit tests). For every
// map cell with a known slope it fits the same plane (same neighbourhood of cell centres) to the
// truth heights, and accumulates the pitch / roll errors along a heading per range band (range =
// horizontal distance from the rover to the cell centre; bands of components/interfaces/Terrain.hpp).
// Allocation-free; the truth field is a plain row-major float grid (the simulator's truth/ height
// map: see docs/formats.md for the stream layout).
#include <cstdint>

#include "components/interfaces/Terrain.hpp"
#include "components/map/ElevationMap.hpp"

namespace slipnav {

struct TruthHeightGrid {
  const float* z = nullptr;  // row-major, z[row * width + col], metres
  std::int32_t width = 0, height = 0;
  double origin_x_m = 0, origin_y_m = 0;  // world position of sample (0, 0)
  double resolution_m = 0.1;              // sample spacing (x along columns, y along rows)
  // Bilinear height; false outside the grid.
  bool at(double x_m, double y_m, double& z_out) const;
};

struct SlopeErrorBand {
  std::uint32_t cells = 0;         // cells of the map in this band with truth
  std::uint32_t known = 0;         // of those, cells whose slope was known (and, when skipping
                                   // obstacles, not an obstacle): the scored cells
  double mean_abs_pitch_deg = 0, rms_pitch_deg = 0, max_abs_pitch_deg = 0;
  double mean_abs_roll_deg = 0, rms_roll_deg = 0, max_abs_roll_deg = 0;
};

struct SlopeScore {
  SlopeErrorBand band[kRangeBands];
  SlopeErrorBand all;
};

// Truth slope (pitch, roll along heading) of a map cell from the truth grid with the map's plane fit.
bool truth_slope(const ElevationMap& map, std::int32_t index, const TruthHeightGrid& truth, double heading_rad,
                 double& pitch_rad, double& roll_rad);

// skip_obstacles: cells the map flags as obstacles count in `cells` but are not scored.
SlopeScore score_slopes(const ElevationMap& map, const TruthHeightGrid& truth, double rover_x_m, double rover_y_m,
                        double heading_rad, bool skip_obstacles = false);

// Same scoring against per-cell truth gradients (e.g. the simulator's truth/ slopes, dz/dx and
// dz/dy per 0.4 m cell: see sim_io/replay/Truth.hpp). `truth` answers the gradient at a world
// point (false: no truth there). Note the scale: the map's slope is a plane over its
// neighbourhood (3 x 3 cells by default), the truth's is per cell, so rough terrain shows a
// scale difference that is not an estimation error.
using TruthGradientFn = bool (*)(const void* user, double x_m, double y_m, double& dzdx, double& dzdy);
SlopeScore score_slopes_gradients(const ElevationMap& map, TruthGradientFn truth, const void* user,
                                  double rover_x_m, double rover_y_m, double heading_rad,
                                  bool skip_obstacles = false);

}  // namespace slipnav
