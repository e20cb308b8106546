#pragma once
// Stereo renderer: ray-casts the textured height field from the rover's mast. Per pixel: a ray in
// the camera frame (precomputed per image size), rotated into the world, marched over the height
// field with steps proportional to the height above ground (coarse far from the surface, fine near
// it, never below a distance-proportional minimum), refined by bisection at the crossing; the hit is
// textured at the mip level of the pixel's ground footprint, Lambert-shaded, hazed with distance,
// and Gaussian sensor noise is added. Ground tool: heap allowed (buffers at construction).
#include <cstdint>
#include <vector>

#include "components/interfaces/Image.hpp"
#include "components/interfaces/Pose.hpp"
#include "sim_io/sim/Prng.hpp"
#include "sim_io/sim/Terrain.hpp"
#include "sim_io/sim/Texture.hpp"

namespace slipnav::sim {

struct StereoRig {
  int width = 320, height = 240;
  double hfov_deg = 66.0;
  double mast_height_m = 1.3;   // camera centres above the rover origin (ground level)
  double mast_x_m = 0.10;       // forward of the rover origin
  double baseline_m = 0.25;
  double pitch_down_deg = 25.0;
  double noise_sigma = 2.0;     // grey levels, per channel
  PinholeCamera camera() const;
  Pose3 rover_from_left() const;
  Pose3 rover_from_right() const;
};

class Renderer {
 public:
  Renderer(const Terrain& terrain, const std::vector<ClassTexture>& textures, bool earth_sky, std::uint64_t seed);
  // Renders into out (BGR, out.width x out.height must match camera).
  void render(const Pose3& world_from_camera, const PinholeCamera& camera, const ImageU8& out, Rng& noise,
              double noise_sigma);
  // Mean ray-march steps per pixel of the last render (performance diagnostics).
  double mean_steps() const { return mean_steps_; }
  // Reference mode for benchmarks: the textbook uniform-step march (step_m > 0) instead of the
  // adaptive one (0, the default).
  void set_fixed_step(double step_m) { fixed_step_m_ = step_m; }

 private:
  const Terrain& terrain_;
  const std::vector<ClassTexture>& textures_;
  std::vector<float> albedo_mod_;  // low-frequency albedo variation per terrain cell (breaks tiling)
  std::vector<float> ray_cam_;     // per pixel unit ray in the camera frame (x, y, z)
  int ray_w_ = 0, ray_h_ = 0;
  double max_height_ = 0;
  float sky_top_[3], sky_horizon_[3];
  double sun_[3];
  double mean_steps_ = 0;
  double fixed_step_m_ = 0;
  static constexpr std::size_t kGaussTable = 1 << 16;  // standard normal samples, indexed by PRNG bits
  std::vector<float> gauss_;
};

}  // namespace slipnav::sim
