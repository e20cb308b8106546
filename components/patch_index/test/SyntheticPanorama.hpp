#pragma once
// Test and benchmark support only (allocates; never linked into flight code): a flat textured
// ground plane with two terrains, rendered by a pinhole camera on a mast at several yaw angles
// (a panorama), plus the map points of the plane. Terrain 0 ("smooth", bright) where
// x + 0.5 y > 0.3, terrain 1 ("rough", dark checker-noise) elsewhere; sky above the horizon.
#include <cmath>
#include <cstdint>
#include <vector>

#include "components/image_ring/ImageRing.hpp"
#include "components/map/ElevationMap.hpp"

namespace slipnav::synth {

constexpr double kPi = 3.14159265358979323846;

inline std::uint32_t hash2(std::int64_t a, std::int64_t b) {
  std::uint32_t h = static_cast<std::uint32_t>(a * 73856093) ^ static_cast<std::uint32_t>(b * 19349663);
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}

inline int terrain_at(double x, double y) { return x + 0.5 * y > 0.3 ? 0 : 1; }

inline std::uint8_t texture(double x, double y) {
  const std::int64_t i = static_cast<std::int64_t>(std::floor(x / 0.05));
  const std::int64_t j = static_cast<std::int64_t>(std::floor(y / 0.05));
  const double noise = static_cast<double>(hash2(i, j) & 0xFF) / 255.0;  // [0, 1]
  if (terrain_at(x, y) == 0) return static_cast<std::uint8_t>(175 + 20 * noise);
  return static_cast<std::uint8_t>(30 + 90 * noise + (((i + j) & 1) ? 20 : 0));
}

// Camera on a mast at (x, y, height) looking along yaw, pitched down by pitch_down.
inline Pose3 mast_camera(double x, double y, double height, double yaw, double pitch_down) {
  const Eigen::Vector3d z(std::cos(pitch_down) * std::cos(yaw), std::cos(pitch_down) * std::sin(yaw), -std::sin(pitch_down));
  const Eigen::Vector3d xr(std::sin(yaw), -std::cos(yaw), 0.0);
  const Eigen::Vector3d yd = z.cross(xr);
  Eigen::Matrix3d r;
  r.col(0) = xr;
  r.col(1) = yd;
  r.col(2) = z;
  Pose3 p;
  p.q = Eigen::Quaterniond(r);
  p.t = Eigen::Vector3d(x, y, height);
  return p;
}

inline PinholeCamera camera(std::int32_t w, std::int32_t h, double hfov_rad) {
  PinholeCamera c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 0.5 * w / std::tan(0.5 * hfov_rad);
  c.cx = 0.5 * (w - 1);
  c.cy = 0.5 * (h - 1);
  return c;
}

// Grey image of the ground plane z = ground_z seen from pose.
inline std::vector<std::uint8_t> render(const Pose3& pose, const PinholeCamera& cam, double ground_z = 0.0) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(cam.width) * cam.height, 255);
  const Eigen::Matrix3d r = pose.q.toRotationMatrix();
  for (std::int32_t v = 0; v < cam.height; ++v) {
    for (std::int32_t u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d = r * Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      if (d.z() >= -1e-6) continue;  // sky
      const double t = (ground_z - pose.t.z()) / d.z();
      const Eigen::Vector3d p = pose.t + t * d;
      img[static_cast<std::size_t>(v) * cam.width + u] = texture(p.x(), p.y());
    }
  }
  return img;
}

// Points on the plane z = ground_z over the square [cx +- half] (per_side^2 points per 0.4 m cell).
inline std::vector<MapPoint> plane_points(double cx, double cy, double half, int per_side, double ground_z = 0.0) {
  std::vector<MapPoint> pts;
  const double step = 0.4 / per_side;
  // Integer counters (cell centres c - half + (i + 0.5) * step < c + half: n = 2 * half / step,
  // half a step of margin); the coordinates are accumulated as before.
  const int n = static_cast<int>(std::lround(2.0 * half / step));
  double y = cy - half + step / 2;
  for (int iy = 0; iy < n; ++iy, y += step) {
    double x = cx - half + step / 2;
    for (int ix = 0; ix < n; ++ix, x += step) {
      pts.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(ground_z)});
    }
  }
  return pts;
}

struct PanoramaFrame {
  std::vector<std::uint8_t> pixels;
  ImageMeta meta;
};

// n images at yaw = k * 360/n degrees from a mast at (x, y, mast_m).
inline std::vector<PanoramaFrame> panorama(int n, std::int32_t w, std::int32_t h, double hfov_rad, double x = 0,
                                           double y = 0, double mast_m = 1.5, double pitch_down = 0.6) {
  std::vector<PanoramaFrame> frames;
  const PinholeCamera cam = camera(w, h, hfov_rad);
  for (int k = 0; k < n; ++k) {
    PanoramaFrame f;
    f.meta.camera = cam;
    f.meta.camera_pose = mast_camera(x, y, mast_m, 2 * kPi * k / n, pitch_down);
    f.meta.rover_pose.t = Eigen::Vector3d(x, y, 0);
    f.meta.stamp_ns = static_cast<std::int64_t>(k) * 100000000;
    f.pixels = render(f.meta.camera_pose, cam);
    frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace slipnav::synth
