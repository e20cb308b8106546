#pragma once
// Test scene for the visual odometry (tests only): a rectified stereo rig ray-cast against a
// textured box room (ground plane 1.3 m below the camera, walls left, right and ahead), with
// multi-octave value-noise texture, so the true motion of every frame is known exactly.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

#include "components/vo/MotionEstimator.hpp"

namespace slipnav::vo::test {

inline double lattice(std::int64_t i, std::int64_t j, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL ^
                    (static_cast<std::uint64_t>(j) + 0x632BE59BD9B4E019ULL) * 0xC2B2AE3D27D4EB4FULL ^ seed;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 32;
  return static_cast<double>(h & 0xFFFF) / 65535.0;
}

inline double value_noise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const double ax = x - fx, ay = y - fy;
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
  const double a = lattice(i, j, seed), b = lattice(i + 1, j, seed), c = lattice(i, j + 1, seed),
               d = lattice(i + 1, j + 1, seed);
  return (a + ax * (b - a)) + ay * ((c + ax * (d - c)) - (a + ax * (b - a)));
}

inline double texture(double x, double y, std::uint32_t seed) {
  double v = 0, amp = 0.5, f = 6.0;
  for (int o = 0; o < 4; ++o, amp *= 0.5, f *= 2.0) v += amp * value_noise(x * f, y * f, seed + o);
  return 30.0 + 190.0 * v;
}

struct Scene {
  StereoCamera cam{250.0, 250.0, 159.5, 119.5, 0.25, 320, 240};
  double ground_y = 1.3, wall_z = 14.0, wall_x = 5.0;

  // Grey value seen along a world ray (camera axes of frame 0: y down, z forward).
  double shade(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double best = 1e9, val = 128.0;
    auto hit = [&](double t, double s0, double s1, std::uint32_t seed) {
      if (t > 0.05 && t < best) {
        best = t;
        val = texture(s0, s1, seed);
      }
    };
    if (d.y() > 1e-9) {
      const double t = (ground_y - o.y()) / d.y();
      const Eigen::Vector3d p = o + t * d;
      hit(t, p.x() * 0.5, p.z() * 0.5, 11);
    }
    if (d.z() > 1e-9) {
      const double t = (wall_z - o.z()) / d.z();
      const Eigen::Vector3d p = o + t * d;
      hit(t, p.x() * 0.3, p.y() * 0.3, 23);
    }
    for (int side = -1; side <= 1; side += 2) {
      if (d.x() * side > 1e-9) {
        const double t = (side * wall_x - o.x()) / d.x();
        const Eigen::Vector3d p = o + t * d;
        hit(t, p.z() * 0.3, p.y() * 0.3, side > 0 ? 37u : 41u);
      }
    }
    return val;
  }

  // Renders left (right = false) or right image of the camera at world pose (r, t) into out.
  void render(const Eigen::Matrix3d& r_world_cam, const Eigen::Vector3d& t_world_cam, bool right,
              std::vector<std::uint8_t>* out) const {
    out->assign(static_cast<std::size_t>(cam.width) * cam.height, 0);
    const Eigen::Vector3d o =
        t_world_cam + r_world_cam * Eigen::Vector3d(right ? cam.baseline_m : 0.0, 0, 0);
    for (std::int32_t v = 0; v < cam.height; ++v) {
      for (std::int32_t u = 0; u < cam.width; ++u) {
        double g = 0;  // 2x2 supersampled
        for (int k = 0; k < 4; ++k) {
          const double su = u - 0.25 + 0.5 * (k & 1), sv = v - 0.25 + 0.5 * (k >> 1);
          g += 0.25 * shade(o, r_world_cam * Eigen::Vector3d((su - cam.cx) / cam.fx, (sv - cam.cy) / cam.fy, 1.0));
        }
        (*out)[static_cast<std::size_t>(v) * cam.width + u] =
            static_cast<std::uint8_t>(g < 0 ? 0 : (g > 255 ? 255 : std::lround(g)));
      }
    }
  }
};

}  // namespace slipnav::vo::test
