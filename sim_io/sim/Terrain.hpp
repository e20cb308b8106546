#pragma once
// Simulated terrain: a height field (e.g. 40 x 40 m at 5 cm) with a terrain-class map, built per
// scenario from a seed. Cell (i, j) covers x in origin_x + [i, i+1)·res, y in origin_y + [j, j+1)·res;
// its value is the height at the cell centre. Ground tool: heap allowed.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_io/sim/SlipModel.hpp"

namespace slipnav::sim {

enum class TextureStyle : std::uint8_t { Sand, Soil, Gravel, Bedrock, Rocks, Asphalt, Woodchip, Grass };

struct TerrainClass {
  std::string name;
  TextureStyle style = TextureStyle::Soil;
  SoilParams soil;
  ClassSlip slip;
  // Added to the texture's B, G, R (grey levels) after it is made: a class that looks like another
  // of the same style with a slight colour cast (the auto-supervision scenario's "look alike").
  double tint_bgr[3] = {0, 0, 0};
};

struct Terrain {
  int nx = 0, ny = 0;
  double res_m = 0.05;
  double origin_x = 0, origin_y = 0;
  std::vector<float> height;       // nx * ny, row-major by y (index j * nx + i)
  std::vector<std::uint8_t> cls;   // class id per cell
  std::vector<TerrainClass> classes;

  double size_x() const { return nx * res_m; }
  double size_y() const { return ny * res_m; }
  bool inside(double x, double y) const;
  double height_at(double x, double y) const {  // bilinear between cell centres, clamped at edges
    double fx = (x - origin_x) / res_m - 0.5, fy = (y - origin_y) / res_m - 0.5;
    fx = fx < 0 ? 0 : (fx > nx - 1.0001 ? nx - 1.0001 : fx);
    fy = fy < 0 ? 0 : (fy > ny - 1.0001 ? ny - 1.0001 : fy);
    const int i = static_cast<int>(fx), j = static_cast<int>(fy);
    const double u = fx - i, v = fy - j;
    const float* r0 = &height[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i)];
    const float* r1 = r0 + nx;
    return (r0[0] + (r0[1] - r0[0]) * u) * (1 - v) + (r1[0] + (r1[1] - r1[0]) * u) * v;
  }
  int class_at(double x, double y) const;      // nearest cell
  // Height gradient (dz/dx, dz/dy) by central differences over +-half_m.
  void gradient(double x, double y, double half_m, double& gx, double& gy) const;
};

struct Scenario {
  std::string name;
  Terrain terrain;
  std::vector<double> waypoints_x, waypoints_y;  // driven in order
  bool loop = true;                              // back to the first waypoint after the last
  double start_x = 0, start_y = 0, start_yaw = 0;
  bool has_goal = false;
  double goal_x = 0, goal_y = 0;
  double speed_mps = 0.2;
  bool earth = false;  // sky colour, gravity kept the same
};

// Smooth value noise in [-1, 1] on a lattice of cell_m (and its fractal sum), deterministic.
double value_noise(double x, double y, double cell_m, std::uint64_t salt);
double fbm(double x, double y, double cell_m, int octaves, std::uint64_t salt);

// Known: "mars-yard", "lagr-offroad", "sandy-slope", "auto-supervision", "dune-crossing" (the
// sandy slope across a diagonal line, shifted sideways per seed). False for an unknown name.
// auto-supervision (thesis Fig. 3.7, issue 18): loose-sand and crusted-sand look alike (the same
// sand texture, crusted-sand with a faint red cast) but slip very differently; soil and gravel
// look nothing alike but slip alike (gravel carries soil's slip curve). Vision alone groups the
// two sands and splits soil from gravel; the rover's slip says the opposite. The classes lie in
// 24 shuffled sectors around the route's centre (about 1.4 m of route each), so every traverse
// crosses each class several times, on climbs and descents alike.
bool make_scenario(const std::string& name, std::uint64_t seed, Scenario& out);
const char* scenario_names();              // for usage text
std::vector<std::string> scenario_list();  // the same names, for the command line's choices

}  // namespace slipnav::sim
