#include "sim_io/sim/Renderer.hpp"

#include <algorithm>
#include <cmath>

namespace slipnav::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
}  // namespace

PinholeCamera StereoRig::camera() const {
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * hfov_deg * kDeg);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

namespace {
Pose3 cam_pose(const StereoRig& r, double y_m) {
  const double a = r.pitch_down_deg * kDeg;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);                        // camera x (right) in the rover frame
  R.col(1) = Eigen::Vector3d(-std::sin(a), 0, -std::cos(a));   // camera y (down)
  R.col(2) = Eigen::Vector3d(std::cos(a), 0, -std::sin(a));    // camera z (optical axis)
  Pose3 p;
  p.q = Eigen::Quaterniond(R).normalized();
  p.t = Eigen::Vector3d(r.mast_x_m, y_m, r.mast_height_m);
  return p;
}
}  // namespace

Pose3 StereoRig::rover_from_left() const { return cam_pose(*this, 0.5 * baseline_m); }
Pose3 StereoRig::rover_from_right() const { return cam_pose(*this, -0.5 * baseline_m); }

Renderer::Renderer(const Terrain& terrain, const std::vector<ClassTexture>& textures, bool earth_sky,
                   std::uint64_t seed)
    : terrain_(terrain), textures_(textures) {
  albedo_mod_.resize(terrain.height.size());
  for (int j = 0; j < terrain.ny; ++j) {
    for (int i = 0; i < terrain.nx; ++i) {
      const double x = terrain.origin_x + (i + 0.5) * terrain.res_m, y = terrain.origin_y + (j + 0.5) * terrain.res_m;
      albedo_mod_[static_cast<std::size_t>(j) * terrain.nx + i] =
          static_cast<float>(1.0 + 0.12 * fbm(x, y, 1.6, 3, seed * 5 + 11));
    }
  }
  max_height_ = -1e9;
  for (float h : terrain.height) max_height_ = std::max(max_height_, static_cast<double>(h));
  if (earth_sky) {
    const float top[3] = {210, 150, 90}, hor[3] = {235, 215, 195};
    std::copy(top, top + 3, sky_top_);
    std::copy(hor, hor + 3, sky_horizon_);
  } else {
    const float top[3] = {120, 150, 190}, hor[3] = {170, 195, 225};
    std::copy(top, top + 3, sky_top_);
    std::copy(hor, hor + 3, sky_horizon_);
  }
  Rng g(seed * 977 + 3);
  gauss_.resize(kGaussTable);
  for (float& v : gauss_) v = static_cast<float>(g.normal());
  const double el = 42 * kDeg, az = 135 * kDeg;
  sun_[0] = std::cos(el) * std::cos(az);
  sun_[1] = std::cos(el) * std::sin(az);
  sun_[2] = std::sin(el);
}

void Renderer::render(const Pose3& wc, const PinholeCamera& cam, const ImageU8& out, Rng& noise, double noise_sigma) {
  const int W = out.width, H = out.height;
  if (ray_w_ != W || ray_h_ != H) {
    ray_cam_.resize(static_cast<std::size_t>(W) * H * 3);
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        double x = (u - cam.cx) / cam.fx, y = (v - cam.cy) / cam.fy;
        const double n = std::sqrt(x * x + y * y + 1);
        float* r = &ray_cam_[(static_cast<std::size_t>(v) * W + u) * 3];
        r[0] = static_cast<float>(x / n);
        r[1] = static_cast<float>(y / n);
        r[2] = static_cast<float>(1 / n);
      }
    }
    ray_w_ = W;
    ray_h_ = H;
  }
  const Eigen::Matrix3d R = wc.q.toRotationMatrix();
  const double ox = wc.t.x(), oy = wc.t.y(), oz = wc.t.z();
  const double pix_angle = 1.0 / cam.fx;
  const double flat_shade = 0.3 + 0.7 * sun_[2];
  const Terrain& T = terrain_;
  const double x_min = T.origin_x, y_min = T.origin_y, x_max = T.origin_x + T.size_x(), y_max = T.origin_y + T.size_y();
  std::uint64_t total_steps = 0;
  for (int v = 0; v < H; ++v) {
    std::uint8_t* row = out.row(v);
    for (int u = 0; u < W; ++u) {
      const float* rc = &ray_cam_[(static_cast<std::size_t>(v) * W + u) * 3];
      const double dx = R(0, 0) * rc[0] + R(0, 1) * rc[1] + R(0, 2) * rc[2];
      const double dy = R(1, 0) * rc[0] + R(1, 1) * rc[1] + R(1, 2) * rc[2];
      const double dz = R(2, 0) * rc[0] + R(2, 1) * rc[1] + R(2, 2) * rc[2];
      // Safe step along the ray for a height field whose slope is bounded by kSlope: the ground can
      // rise by kSlope per horizontal metre while the ray falls by -dz per metre along it.
      constexpr double kSlope = 0.8;
      const double k_step = std::min(2.0, 0.9 / (kSlope * std::sqrt(dx * dx + dy * dy) + std::max(0.0, -dz)));
      double t = 0.05, t_prev = t;
      bool hit = false;
      int steps = 0;
      const int max_steps = fixed_step_m_ > 0 ? 100000 : 600;
      for (; steps < max_steps; ++steps) {
        const double px = ox + t * dx, py = oy + t * dy, pz = oz + t * dz;
        if (px < x_min || py < y_min || px >= x_max || py >= y_max) break;
        if (dz >= 0 && pz > max_height_) break;
        const double h = pz - T.height_at(px, py);
        if (h <= 0) {
          double a = t_prev, b = t;
          for (int k = 0; k < 6; ++k) {
            const double m = 0.5 * (a + b);
            if (oz + m * dz - T.height_at(ox + m * dx, oy + m * dy) > 0) a = m; else b = m;
          }
          t = 0.5 * (a + b);
          hit = true;
          break;
        }
        t_prev = t;
        t += fixed_step_m_ > 0 ? fixed_step_m_ : std::max(k_step * h, 0.01 + 0.003 * t);
      }
      total_steps += static_cast<std::uint64_t>(steps);
      float c[3];
      if (hit) {
        const double px = ox + t * dx, py = oy + t * dy;
        double gx, gy;
        T.gradient(px, py, T.res_m, gx, gy);
        const double nn = std::sqrt(gx * gx + gy * gy + 1);
        const double nx = -gx / nn, ny = -gy / nn, nz = 1 / nn;
        const double cosi = std::max(0.15, std::fabs(nx * dx + ny * dy + nz * dz));
        const double footprint = t * pix_angle / cosi;
        const int cls = T.class_at(px, py);
        textures_[static_cast<std::size_t>(cls)].sample(px, py, footprint, c);
        int ci = static_cast<int>((px - T.origin_x) / T.res_m), cj = static_cast<int>((py - T.origin_y) / T.res_m);
        ci = std::clamp(ci, 0, T.nx - 1);
        cj = std::clamp(cj, 0, T.ny - 1);
        const double lambert = std::max(0.0, nx * sun_[0] + ny * sun_[1] + nz * sun_[2]);
        const double shade = (0.3 + 0.7 * lambert) / flat_shade * albedo_mod_[static_cast<std::size_t>(cj) * T.nx + ci];
        const double haze = 1.0 - std::exp(-t / 90.0);
        for (int k = 0; k < 3; ++k) {
          c[k] = static_cast<float>(c[k] * shade * (1 - haze) + sky_horizon_[k] * haze);
        }
      } else {
        const double e = std::clamp(dz * 3.0, 0.0, 1.0);
        for (int k = 0; k < 3; ++k) c[k] = sky_horizon_[k] + (sky_top_[k] - sky_horizon_[k]) * static_cast<float>(e);
      }
      std::uint8_t* p = row + u * 3;
      for (int k = 0; k < 3; ++k) {
        const double val = c[k] + noise_sigma * gauss_[noise.next() & (kGaussTable - 1)];
        p[k] = static_cast<std::uint8_t>(std::clamp(std::lround(val), 0L, 255L));
      }
    }
  }
  mean_steps_ = static_cast<double>(total_steps) / (static_cast<double>(W) * H);
}

}  // namespace slipnav::sim
