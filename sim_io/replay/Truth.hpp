#pragma once
// The simulator's truth/ directory (docs/formats.md): class map, per-cell slopes and heights,
// per-step true slip. Ground side.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_io/replay/Evaluation.hpp"

namespace slipnav::replay {

struct TruthCell {
  double x_m = 0, y_m = 0;
  std::int32_t cls = -1;
  double dzdx = 0, dzdy = 0, height_m = 0;
};

struct StreamTruth {
  bool loaded = false;
  std::vector<std::string> class_names;   // truth class id → name
  std::int32_t cells_x = 0, cells_y = 0;  // class map pixels
  double res_m = 0, origin_x_m = 0, origin_y_m = 0;
  std::vector<std::uint8_t> class_map;    // row 0 = min y
  double slope_cell_m = 0.4;
  std::vector<TruthCell> slopes;          // 0.4 m cells
  std::int32_t slope_n = 0;               // slopes is slope_n x slope_n (row-major, iy major)
  std::vector<TruthStep> steps;           // valid steps, time ordered
  std::vector<float> height_m;            // height map (same grid as the class map), metres

  std::int32_t class_at(double x_m, double y_m) const;  // truth class id, -1 outside
  // Fraction of the class map's pixels inside the square cell [x0,x0+s) x [y0,y0+s) equal to cls.
  double purity(double x0, double y0, double side_m, std::int32_t cls) const;
  const TruthCell* slope_cell(double x_m, double y_m) const;
};

// Reads STREAM/truth. Returns false (with err) when absent or malformed.
bool load_truth(const std::string& stream_dir, StreamTruth& truth, std::string* err);

}  // namespace slipnav::replay
