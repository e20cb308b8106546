#pragma once
// Per-class ground textures with a metric scale: each class has a square BGR tile that covers
// tile_m metres of ground and repeats, plus a box-filtered mip chain so far ground (a pixel covering
// many texels) is sampled from a blurred level — far cells look like far terrain (fewer pixels,
// blur). Procedural by default (clearly different statistics per class), or from photographs
// (--textures DIR). Ground tool: heap allowed.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_io/sim/Terrain.hpp"

namespace slipnav::sim {

struct MipLevel {
  int size = 0;                   // texels per side
  std::vector<std::uint8_t> bgr;  // size * size * 3
};

struct ClassTexture {
  double tile_m = 2.56;           // ground size of the tile
  std::vector<MipLevel> levels;   // 0 = full resolution
  std::string source = "procedural";
  // Bilinear sample at ground position (x, y) in metres at the level fitting a pixel footprint of
  // footprint_m metres; writes B, G, R in [0, 255] as floats.
  void sample(double x, double y, double footprint_m, float out[3]) const;
};

// Procedural tile for a class style (deterministic from seed).
ClassTexture make_procedural_texture(TextureStyle style, std::uint64_t seed);

// Photo tile: DIR/<class>/*.{jpg,png} (ground_surfaces layout; "soil" also accepts
// compacted_soil), or DIR/images + DIR/masks (AI4Mars layout: masks 0 soil, 1 bedrock, 2 sand,
// 3 big rock). False (and *why) when no usable photo is found: the caller falls back to procedural.
bool make_photo_texture(const std::string& dir, const std::string& class_name, std::uint64_t seed,
                        ClassTexture& out, std::string* why);

void build_mips(ClassTexture& t);

}  // namespace slipnav::sim
