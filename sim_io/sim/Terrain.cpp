#include "sim_io/sim/Terrain.hpp"

#include <algorithm>
#include <cmath>

#include "sim_io/sim/Prng.hpp"

namespace slipnav::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

}  // namespace

// Value noise on a lattice of spacing cell_m, smooth (quintic) interpolation, in [-1, 1].
double value_noise(double x, double y, double cell_m, std::uint64_t salt) {
  const double fx = x / cell_m, fy = y / cell_m;
  const double x0 = std::floor(fx), y0 = std::floor(fy);
  const double tx = fx - x0, ty = fy - y0;
  auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
  const double u = fade(tx), v = fade(ty);
  const auto ix = static_cast<std::int64_t>(x0), iy = static_cast<std::int64_t>(y0);
  auto val = [&](std::int64_t a, std::int64_t b) {
    return 2.0 * hash_unit(static_cast<std::uint64_t>(a), static_cast<std::uint64_t>(b), salt) - 1.0;
  };
  const double a = val(ix, iy), b = val(ix + 1, iy), c = val(ix, iy + 1), d = val(ix + 1, iy + 1);
  return (a + (b - a) * u) + ((c + (d - c) * u) - (a + (b - a) * u)) * v;
}

double fbm(double x, double y, double cell_m, int octaves, std::uint64_t salt) {
  double sum = 0, amp = 1, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * value_noise(x, y, cell_m, salt + static_cast<std::uint64_t>(o) * 7919);
    norm += amp;
    amp *= 0.5;
    cell_m *= 0.5;
  }
  return sum / norm;
}

namespace {

SoilParams soil(const char* name, double phi, double c, double K, double n = 1.0, double kc = 1.0,
                double kphi = 1000.0) {
  SoilParams s;
  s.name = name;
  s.phi_deg = phi;
  s.c_kpa = c;
  s.K_mm = K;
  s.n = n;
  s.kc = kc;
  s.kphi = kphi;
  return s;
}

constexpr double kWheelLoadN = 30.0 * 9.81 / 6.0;
constexpr double kContactM2 = 0.10 * 0.05;
constexpr double kAutoSupervisionMaxSlopeDeg = 15.0;  // auto-supervision: steepest slope (make_scenario)

// The class table. Granular classes take docs/science.md §8's published parameters; the others are
// documented stand-ins (see docs/formats.md).
TerrainClass make_class(const std::string& name) {
  TerrainClass c;
  c.name = name;
  double flat = 3, noise = 2;
  if (name == "sand") {
    c.style = TextureStyle::Sand;
    c.soil = soil("dry sand", 28, 1.04, 17.5, 1.1, 0.99, 1528.43);
    flat = 6;
    noise = 3;
  } else if (name == "soil") {
    c.style = TextureStyle::Soil;
    c.soil = soil("clay", 13, 4.14, 6, 0.5, 13.19, 692.15);
    flat = 3;
    noise = 2;
  } else if (name == "gravel") {
    c.style = TextureStyle::Gravel;
    c.soil = soil("LETE sand (gravel stand-in)", 31.1, 1.3, 12, 0.793, 102, 5301);
    flat = 4;
    noise = 2.5;
  } else if (name == "bedrock") {
    c.style = TextureStyle::Bedrock;
    c.soil = soil("rigid rock (stand-in)", 45, 20, 2);
    flat = 1;
    noise = 1;
  } else if (name == "rocks") {
    c.style = TextureStyle::Rocks;
    c.soil = soil("lunar soil between rocks", 35, 0.17, 18, 1.0, 1.4, 820);
    flat = 5;
    noise = 5;
  } else if (name == "asphalt") {
    c.style = TextureStyle::Asphalt;
    c.soil = soil("asphalt (stand-in)", 42, 25, 1.5);
    flat = 0.5;
    noise = 0.8;
  } else if (name == "woodchip") {
    c.style = TextureStyle::Woodchip;
    c.soil = soil("woodchip (stand-in)", 26, 0.5, 25);
    flat = 8;
    noise = 3;
  } else if (name == "loose-sand") {  // auto-supervision: dry sand, deep and loose
    c.style = TextureStyle::Sand;
    c.soil = soil("dry sand", 28, 1.04, 17.5, 1.1, 0.99, 1528.43);
    flat = 9;
    noise = 3;
  } else if (name == "crusted-sand") {  // auto-supervision: the same sand under a cemented crust
    c.style = TextureStyle::Sand;
    c.soil = soil("crusted sand (duricrust stand-in)", 34, 4.0, 7);
    c.tint_bgr[0] = -6;
    c.tint_bgr[1] = -8;
    c.tint_bgr[2] = 4;
    flat = 1.5;
    noise = 1.5;
  } else if (name == "grass") {
    c.style = TextureStyle::Grass;
    c.soil = soil("grass on clay (stand-in)", 20, 3.0, 10);
    flat = 5;
    noise = 2.5;
  }
  c.slip = derive_class_slip(c.soil, flat, noise, kWheelLoadN, kContactM2);
  return c;
}

void init_grid(Terrain& t, double size_m, double res_m) {
  t.res_m = res_m;
  t.nx = t.ny = static_cast<int>(std::lround(size_m / res_m));
  t.origin_x = t.origin_y = -0.5 * size_m;
  t.height.assign(static_cast<std::size_t>(t.nx) * t.ny, 0.0f);
  t.cls.assign(static_cast<std::size_t>(t.nx) * t.ny, 0);
}

struct Hill {
  double x, y, amp, sigma;
};

// Voronoi regions with warped boundaries; weights pick the class of each site.
void paint_regions(Terrain& t, Rng& rng, int sites, const std::vector<double>& weights, std::uint64_t salt) {
  std::vector<double> sx(sites), sy(sites);
  std::vector<int> sc(sites);
  double wsum = 0;
  for (double w : weights) wsum += w;
  for (int s = 0; s < sites; ++s) {
    sx[s] = rng.uniform(t.origin_x, t.origin_x + t.size_x());
    sy[s] = rng.uniform(t.origin_y, t.origin_y + t.size_y());
    double r = rng.uniform() * wsum;
    int k = 0;
    while (k + 1 < static_cast<int>(weights.size()) && r >= weights[k]) {
      r -= weights[k];
      ++k;
    }
    sc[s] = k;
  }
  for (int j = 0; j < t.ny; ++j) {
    for (int i = 0; i < t.nx; ++i) {
      const double x = t.origin_x + (i + 0.5) * t.res_m, y = t.origin_y + (j + 0.5) * t.res_m;
      const double wx = x + 1.2 * fbm(x, y, 3.0, 3, salt), wy = y + 1.2 * fbm(x, y, 3.0, 3, salt + 99);
      int best = 0;
      double bd = 1e30;
      for (int s = 0; s < sites; ++s) {
        const double d = (wx - sx[s]) * (wx - sx[s]) + (wy - sy[s]) * (wy - sy[s]);
        if (d < bd) {
          bd = d;
          best = s;
        }
      }
      t.cls[static_cast<std::size_t>(j) * t.nx + i] = static_cast<std::uint8_t>(sc[best]);
    }
  }
}

void add_rocks(Terrain& t, Rng& rng, int rock_class, int count) {
  for (int k = 0; k < count; ++k) {
    const double x = rng.uniform(t.origin_x, t.origin_x + t.size_x());
    const double y = rng.uniform(t.origin_y, t.origin_y + t.size_y());
    const double r = rng.uniform(0.08, 0.30);
    if (t.class_at(x, y) != rock_class) continue;
    const double hgt = r * rng.uniform(0.3, 0.6);
    const int i0 = static_cast<int>((x - r - t.origin_x) / t.res_m), i1 = static_cast<int>((x + r - t.origin_x) / t.res_m);
    const int j0 = static_cast<int>((y - r - t.origin_y) / t.res_m), j1 = static_cast<int>((y + r - t.origin_y) / t.res_m);
    for (int j = std::max(0, j0); j <= std::min(t.ny - 1, j1); ++j) {
      for (int i = std::max(0, i0); i <= std::min(t.nx - 1, i1); ++i) {
        const double cx = t.origin_x + (i + 0.5) * t.res_m - x, cy = t.origin_y + (j + 0.5) * t.res_m - y;
        const double q = 1.0 - (cx * cx + cy * cy) / (r * r);
        if (q > 0) t.height[static_cast<std::size_t>(j) * t.nx + i] += static_cast<float>(hgt * std::sqrt(q));
      }
    }
  }
}

void loop_waypoints(Scenario& s, Rng& rng, double cx, double cy, double radius, int n) {
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * kPi * k / n + rng.uniform(-0.2, 0.2);
    const double r = radius * rng.uniform(0.75, 1.15);
    s.waypoints_x.push_back(cx + r * std::cos(a));
    s.waypoints_y.push_back(cy + r * std::sin(a));
  }
  s.start_x = s.waypoints_x[0];
  s.start_y = s.waypoints_y[0];
  s.start_yaw = std::atan2(s.waypoints_y[1] - s.start_y, s.waypoints_x[1] - s.start_x);
  s.loop = true;
}

void natural_terrain(Scenario& s, Rng& rng, std::uint64_t seed, double hill_amp_max, bool crater,
                     const std::vector<double>& weights, int rock_class, double max_slope_deg = 28.0) {
  Terrain& t = s.terrain;
  // Features are placed on the route (waypoints made first) so a traverse meets slopes: hills beside
  // waypoints 1, 3 and 5, the crater rim across the leg towards waypoint 2; more hills elsewhere.
  std::vector<Hill> hills;
  const std::size_t nw = s.waypoints_x.size();
  for (std::size_t k : {std::size_t{1}, std::size_t{3}, std::size_t{5}}) {
    if (k >= nw) break;
    const double a = rng.uniform(0, 2 * kPi), off = rng.uniform(1.0, 2.5);
    hills.push_back(Hill{s.waypoints_x[k] + off * std::cos(a), s.waypoints_y[k] + off * std::sin(a),
                         rng.uniform(0.6 * hill_amp_max, hill_amp_max), rng.uniform(2.5, 3.5)});
  }
  for (int k = 0; k < 5; ++k) {
    hills.push_back(Hill{rng.uniform(-16, 16), rng.uniform(-16, 16), rng.uniform(0.5, hill_amp_max) *
                                                                          (rng.uniform() < 0.25 ? -0.6 : 1.0),
                         rng.uniform(2.5, 5.0)});
  }
  const double crr = rng.uniform(3.0, 4.0);
  double crx = rng.uniform(3, 9), cry = rng.uniform(-9, -3);
  if (nw > 2) {  // centre beyond waypoint 2, so the route climbs the rim and dips into the bowl
    const double dx = s.waypoints_x[2], dy = s.waypoints_y[2], n = std::max(1e-6, std::hypot(dx, dy));
    crx = dx + (crr - 1.0) * dx / n;
    cry = dy + (crr - 1.0) * dy / n;
  }
  for (int j = 0; j < t.ny; ++j) {
    for (int i = 0; i < t.nx; ++i) {
      const double x = t.origin_x + (i + 0.5) * t.res_m, y = t.origin_y + (j + 0.5) * t.res_m;
      double h = 0.25 * fbm(x, y, 6.0, 5, seed * 31 + 1) + 0.03 * fbm(x, y, 0.4, 3, seed * 31 + 2);
      for (const Hill& hl : hills) {
        const double d2 = (x - hl.x) * (x - hl.x) + (y - hl.y) * (y - hl.y);
        h += hl.amp * std::exp(-0.5 * d2 / (hl.sigma * hl.sigma));
      }
      if (crater) {
        const double r = std::hypot(x - crx, y - cry);
        h += 0.8 * std::exp(-((r - crr) / 1.5) * ((r - crr) / 1.5));
        if (r < crr) h -= 0.6 * (1.0 - (r / crr) * (r / crr));
      }
      t.height[static_cast<std::size_t>(j) * t.nx + i] = static_cast<float>(h);
    }
  }
  // Keep the rover-scale slopes within the range: scale the relief so the steepest slope
  // (over 0.6 m, the rover's footprint) is at most max_slope_deg (28 degrees unless the scenario
  // says otherwise).
  double max_grad = 0;
  for (int j = 6; j < t.ny - 6; j += 2) {
    for (int i = 6; i < t.nx - 6; i += 2) {
      const double x = t.origin_x + (i + 0.5) * t.res_m, y = t.origin_y + (j + 0.5) * t.res_m;
      double gx, gy;
      t.gradient(x, y, 0.3, gx, gy);
      max_grad = std::max(max_grad, std::hypot(gx, gy));
    }
  }
  const double limit = std::tan(max_slope_deg * kPi / 180.0);
  if (max_grad > limit) {
    const float k = static_cast<float>(limit / max_grad);
    for (float& h : t.height) h *= k;
  }
  paint_regions(t, rng, 28, weights, seed * 31 + 3);
  if (crater) {  // sand collects inside the crater and on its inner rim
    for (int j = 0; j < t.ny; ++j) {
      for (int i = 0; i < t.nx; ++i) {
        const double x = t.origin_x + (i + 0.5) * t.res_m, y = t.origin_y + (j + 0.5) * t.res_m;
        if (std::hypot(x - crx, y - cry) < crr + 0.3 * fbm(x, y, 1.0, 2, seed)) {
          t.cls[static_cast<std::size_t>(j) * t.nx + i] = 1;  // class 1 = sand in both natural scenarios
        }
      }
    }
  }
  if (rock_class >= 0) add_rocks(t, rng, rock_class, 9000);
}

// A sandy ridge across the line from start to goal (26 m apart, the line at `theta` rad through the
// origin): height and classes in line coordinates u (along) and v (across, shifted by v_offset).
void sandy_ridge(Scenario& s, Rng& rng, std::uint64_t seed, double theta, double v_offset) {
  Terrain& t = s.terrain;
  for (const char* c : {"soil", "sand", "gravel"}) t.classes.push_back(make_class(c));
  const double ridge_x = rng.uniform(-1.0, 1.0);
  const double ct = std::cos(theta), st = std::sin(theta);
  for (int j = 0; j < t.ny; ++j) {
    for (int i = 0; i < t.nx; ++i) {
      const double x = t.origin_x + (i + 0.5) * t.res_m, y = t.origin_y + (j + 0.5) * t.res_m;
      const double u = x * ct + y * st, v = -x * st + y * ct - v_offset;
      const double along = std::exp(-0.5 * std::pow(std::max(0.0, std::fabs(v) - 4.0) / 1.5, 2.0));
      const double dx = u - ridge_x;
      double h = 2.5 * std::exp(-0.5 * dx * dx / (3.2 * 3.2)) * along;
      h += 0.15 * fbm(x, y, 5.0, 4, seed * 13 + 1) + 0.02 * fbm(x, y, 0.4, 3, seed * 13 + 2);
      t.height[static_cast<std::size_t>(j) * t.nx + i] = static_cast<float>(h);
      const double w = 0.6 * fbm(x, y, 2.0, 3, seed * 13 + 3);
      std::uint8_t c = 0;
      if (std::fabs(dx) < 7.0 + w && std::fabs(v) < 5.5 + w) c = 1;
      else if (fbm(x, y, 4.0, 3, seed * 13 + 4) > 0.35) c = 2;
      t.cls[static_cast<std::size_t>(j) * t.nx + i] = c;
    }
  }
  s.start_x = -13 * ct;
  s.start_y = 0.0 - 13 * st;  // not -0.0 at theta = 0 (printed as "-0")
  s.start_yaw = theta;
  s.goal_x = 13 * ct;
  s.goal_y = 13 * st;
  s.has_goal = true;
  s.waypoints_x = {s.goal_x};
  s.waypoints_y = {s.goal_y};
  s.loop = false;
  s.speed_mps = 0.2;
}

}  // namespace

bool Terrain::inside(double x, double y) const {
  return x >= origin_x && y >= origin_y && x < origin_x + size_x() && y < origin_y + size_y();
}

int Terrain::class_at(double x, double y) const {
  int i = static_cast<int>(std::floor((x - origin_x) / res_m)), j = static_cast<int>(std::floor((y - origin_y) / res_m));
  i = std::clamp(i, 0, nx - 1);
  j = std::clamp(j, 0, ny - 1);
  return cls[static_cast<std::size_t>(j) * nx + i];
}

void Terrain::gradient(double x, double y, double half_m, double& gx, double& gy) const {
  gx = (height_at(x + half_m, y) - height_at(x - half_m, y)) / (2 * half_m);
  gy = (height_at(x, y + half_m) - height_at(x, y - half_m)) / (2 * half_m);
}

const char* scenario_names() { return "mars-yard, lagr-offroad, sandy-slope, auto-supervision, dune-crossing"; }

std::vector<std::string> scenario_list() {
  std::vector<std::string> names;
  std::string all = scenario_names();
  for (std::size_t start = 0; start < all.size();) {
    std::size_t end = all.find(", ", start);
    if (end == std::string::npos) end = all.size();
    names.push_back(all.substr(start, end - start));
    start = end + 2;
  }
  return names;
}

bool make_scenario(const std::string& name, std::uint64_t seed, Scenario& s) {
  s = Scenario{};
  s.name = name;
  Rng rng(seed * 0x100000001B3ull + 17);
  Terrain& t = s.terrain;
  init_grid(t, 40.0, 0.05);
  if (name == "mars-yard") {
    for (const char* c : {"soil", "sand", "gravel", "bedrock", "rocks"}) t.classes.push_back(make_class(c));
    loop_waypoints(s, rng, 0, 0, 5.5, 8);
    natural_terrain(s, rng, seed, 1.9, true, {0.30, 0.25, 0.20, 0.15, 0.10}, 4);
    s.speed_mps = 0.2;
    return true;
  }
  if (name == "lagr-offroad") {
    for (const char* c : {"soil", "sand", "gravel", "asphalt", "woodchip", "grass"}) t.classes.push_back(make_class(c));
    loop_waypoints(s, rng, 0, 0, 6.0, 8);
    natural_terrain(s, rng, seed, 1.3, true, {0.2, 0.15, 0.15, 0.15, 0.15, 0.2}, -1);
    s.speed_mps = 0.3;
    s.earth = true;
    return true;
  }
  if (name == "auto-supervision") {
    // Gravel gets soil's slip curve (slips alike). Classes lie in 24 warped 15° sectors around the
    // loop's centre (each class six times, shuffled in every run of four), about 1.4 m of route
    // each: a class's patches fall on the climbs, tops and descents of the hills alike, so every
    // class is driven over the same slopes and its slip differs from a look-alike's at the same
    // slope. (With eight 45° sectors each class sat on one or two hillsides: loose-sand only uphill,
    // crusted-sand only downhill, and slope alone explained the slip; docs/slip.md §7.)
    constexpr int kSectors = 24;
    for (const char* c : {"soil", "loose-sand", "crusted-sand", "gravel"}) t.classes.push_back(make_class(c));
    t.classes[3].slip = t.classes[0].slip;
    loop_waypoints(s, rng, 0, 0, 5.5, 8);
    // Gentler than mars-yard, and no slope over 15°: beyond it loose sand stalls (64-100 % slip,
    // ALGORITHMS.md §9: 91 % at 20°), the steep stretch of a held-out traverse lies beyond every
    // class's training slopes, and one curve for every terrain then beats the true classes from
    // the truth alone (docs/slip.md §7), so no supervision can matter.
    natural_terrain(s, rng, seed, 1.2, true, {0.25, 0.25, 0.25, 0.25}, -1, kAutoSupervisionMaxSlopeDeg);
    const double turn = rng.uniform(0, 2 * kPi);
    std::uint8_t order[kSectors];
    for (int g = 0; g < kSectors; g += 4) {  // each run of four sectors: the four classes, shuffled
      std::uint8_t p[4] = {0, 1, 2, 3};
      for (int k = 3; k > 0; --k) std::swap(p[k], p[std::min(k, static_cast<int>(rng.uniform() * (k + 1)))]);
      for (int k = 0; k < 4; ++k) order[g + k] = p[k];
    }
    for (int j = 0; j < t.ny; ++j) {
      for (int i = 0; i < t.nx; ++i) {
        const double x = t.origin_x + (i + 0.5) * t.res_m, y = t.origin_y + (j + 0.5) * t.res_m;
        double a = std::atan2(y, x) + turn + 0.35 * fbm(x, y, 3.0, 3, seed * 31 + 5) / 3.0;
        a = std::fmod(std::fmod(a, 2 * kPi) + 2 * kPi, 2 * kPi);
        const int sector = std::min(kSectors - 1, static_cast<int>(a / (2 * kPi / kSectors)));
        t.cls[static_cast<std::size_t>(j) * t.nx + i] = order[sector];
      }
    }
    s.speed_mps = 0.2;
    return true;
  }
  if (name == "sandy-slope") {
    // Thesis 2.11 (Fig 2.25): the goal lies behind a sandy slope; a soil detour exists around it.
    sandy_ridge(s, rng, seed, 0.0, 0.0);
    return true;
  }
  if (name == "dune-crossing") {
    // The same hazard across a diagonal start-goal line, the ridge shifted sideways by a seeded
    // offset so that one detour is shorter than the other.
    const double v_offset = rng.uniform(-2.5, 2.5);
    sandy_ridge(s, rng, seed * 7 + 3, 0.5, v_offset);
    return true;
  }
  return false;
}

}  // namespace slipnav::sim
