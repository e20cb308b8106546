#include "sim_io/sim/Texture.hpp"

#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "sim_io/sim/Prng.hpp"

namespace slipnav::sim {

namespace {
constexpr int kTile = 256;  // texels per side at level 0
constexpr double kPi = 3.14159265358979323846;

// Tileable value noise: lattice period = kTile / cell texels.
double tnoise(int tx, int ty, int cell, std::uint64_t salt) {
  const int period = kTile / cell;
  const double fx = static_cast<double>(tx) / cell, fy = static_cast<double>(ty) / cell;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const double u0 = fx - x0, v0 = fy - y0;
  const double u = u0 * u0 * (3 - 2 * u0), v = v0 * v0 * (3 - 2 * v0);
  auto val = [&](int a, int b) {
    a = ((a % period) + period) % period;
    b = ((b % period) + period) % period;
    return 2.0 * hash_unit(static_cast<std::uint64_t>(a), static_cast<std::uint64_t>(b), salt) - 1.0;
  };
  const double a = val(x0, y0), b = val(x0 + 1, y0), c = val(x0, y0 + 1), d = val(x0 + 1, y0 + 1);
  return (a + (b - a) * u) * (1 - v) + (c + (d - c) * u) * v;
}

double tfbm(int tx, int ty, int cell, int octaves, std::uint64_t salt) {
  double s = 0, amp = 1, norm = 0;
  for (int o = 0; o < octaves && cell >= 1; ++o) {
    s += amp * tnoise(tx, ty, cell, salt + static_cast<std::uint64_t>(o) * 131);
    norm += amp;
    amp *= 0.5;
    cell /= 2;
  }
  return s / norm;
}

// Jittered-grid Voronoi on a tileable lattice of `cell` texels: distance to the nearest and second
// nearest site, and the nearest site's id.
void tvoronoi(int tx, int ty, int cell, std::uint64_t salt, double& d1, double& d2, std::uint64_t& id) {
  const int period = kTile / cell;
  const int cx = tx / cell, cy = ty / cell;
  d1 = d2 = 1e30;
  id = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int gx = cx + dx, gy = cy + dy;
      const int wx = ((gx % period) + period) % period, wy = ((gy % period) + period) % period;
      const std::uint64_t h = hash64(static_cast<std::uint64_t>(wx), static_cast<std::uint64_t>(wy), salt);
      const double sx = (gx + 0.15 + 0.7 * static_cast<double>(h & 0xFFFF) / 65535.0) * cell;
      const double sy = (gy + 0.15 + 0.7 * static_cast<double>((h >> 16) & 0xFFFF) / 65535.0) * cell;
      const double d = std::hypot(tx + 0.5 - sx, ty + 0.5 - sy);
      if (d < d1) {
        d2 = d1;
        d1 = d;
        id = h;
      } else if (d < d2) {
        d2 = d;
      }
    }
  }
}

std::uint8_t clamp8(double v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

}  // namespace

void build_mips(ClassTexture& t) {
  while (t.levels.back().size > 1) {
    const MipLevel& src = t.levels.back();
    MipLevel dst;
    dst.size = src.size / 2;
    dst.bgr.resize(static_cast<std::size_t>(dst.size) * dst.size * 3);
    for (int y = 0; y < dst.size; ++y) {
      for (int x = 0; x < dst.size; ++x) {
        for (int c = 0; c < 3; ++c) {
          const auto at = [&](int xx, int yy) { return src.bgr[(static_cast<std::size_t>(yy) * src.size + xx) * 3 + c]; };
          const int s = at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1);
          dst.bgr[(static_cast<std::size_t>(y) * dst.size + x) * 3 + c] = static_cast<std::uint8_t>((s + 2) / 4);
        }
      }
    }
    t.levels.push_back(std::move(dst));
  }
}

void ClassTexture::sample(double x, double y, double footprint_m, float out[3]) const {
  const double texel0 = tile_m / levels[0].size;
  double lf = std::log2(std::max(footprint_m / texel0, 1.0));
  int L = std::min(static_cast<int>(lf + 0.5), static_cast<int>(levels.size()) - 1);
  const MipLevel& m = levels[static_cast<std::size_t>(L)];
  const double scale = m.size / tile_m;
  double u = x * scale - 0.5, v = y * scale - 0.5;
  const double fu = std::floor(u), fv = std::floor(v);
  const double au = u - fu, av = v - fv;
  const int n = m.size;
  int i0 = static_cast<int>(static_cast<std::int64_t>(fu) % n), j0 = static_cast<int>(static_cast<std::int64_t>(fv) % n);
  if (i0 < 0) i0 += n;
  if (j0 < 0) j0 += n;
  const int i1 = i0 + 1 == n ? 0 : i0 + 1, j1 = j0 + 1 == n ? 0 : j0 + 1;
  const std::uint8_t* p00 = &m.bgr[(static_cast<std::size_t>(j0) * n + i0) * 3];
  const std::uint8_t* p10 = &m.bgr[(static_cast<std::size_t>(j0) * n + i1) * 3];
  const std::uint8_t* p01 = &m.bgr[(static_cast<std::size_t>(j1) * n + i0) * 3];
  const std::uint8_t* p11 = &m.bgr[(static_cast<std::size_t>(j1) * n + i1) * 3];
  const float w00 = static_cast<float>((1 - au) * (1 - av)), w10 = static_cast<float>(au * (1 - av));
  const float w01 = static_cast<float>((1 - au) * av), w11 = static_cast<float>(au * av);
  for (int c = 0; c < 3; ++c) out[c] = w00 * p00[c] + w10 * p10[c] + w01 * p01[c] + w11 * p11[c];
}

ClassTexture make_procedural_texture(TextureStyle style, std::uint64_t seed) {
  ClassTexture t;
  t.tile_m = 2.56;  // 1 cm texels
  MipLevel m0;
  m0.size = kTile;
  m0.bgr.resize(static_cast<std::size_t>(kTile) * kTile * 3);
  const std::uint64_t salt = seed * 1000003ull + static_cast<std::uint64_t>(style) * 7777;
  // Woodchips: precomputed chip rectangles (cx, cy, angle, length, width, brightness).
  struct Chip {
    double x, y, c, s, len, wid, b;
  };
  std::vector<Chip> chips;
  if (style == TextureStyle::Woodchip) {
    Rng r(salt);
    for (int k = 0; k < 2600; ++k) {
      const double a = r.uniform(0, kPi);
      chips.push_back(Chip{r.uniform(0, kTile), r.uniform(0, kTile), std::cos(a), std::sin(a), r.uniform(2, 5),
                           r.uniform(0.6, 1.4), r.uniform(-40, 40)});
    }
  }
  std::vector<float> chip_map;
  if (!chips.empty()) {
    chip_map.assign(static_cast<std::size_t>(kTile) * kTile, -1000.0f);
    for (const Chip& ch : chips) {
      for (int dy = -6; dy <= 6; ++dy) {
        for (int dx = -6; dx <= 6; ++dx) {
          const double px = dx, py = dy;
          const double along = px * ch.c + py * ch.s, across = -px * ch.s + py * ch.c;
          if (std::fabs(along) > ch.len || std::fabs(across) > ch.wid) continue;
          const int xx = ((static_cast<int>(ch.x) + dx) % kTile + kTile) % kTile;
          const int yy = ((static_cast<int>(ch.y) + dy) % kTile + kTile) % kTile;
          chip_map[static_cast<std::size_t>(yy) * kTile + xx] = static_cast<float>(ch.b);
        }
      }
    }
  }
  for (int y = 0; y < kTile; ++y) {
    for (int x = 0; x < kTile; ++x) {
      double b = 0, g = 0, r = 0;
      const double grain = 2.0 * hash_unit(static_cast<std::uint64_t>(x), static_cast<std::uint64_t>(y), salt + 5) - 1.0;
      switch (style) {
        case TextureStyle::Sand: {
          const double ripple = std::sin(2 * kPi * (x * 0.8 + y * 0.35) / 16.0 + 2.5 * tfbm(x, y, 64, 2, salt));
          const double v = 8 * grain + 7 * ripple + 6 * tfbm(x, y, 32, 3, salt + 1);
          b = 125 + v;
          g = 172 + v;
          r = 208 + v;
          break;
        }
        case TextureStyle::Soil: {
          const double v = 26 * tfbm(x, y, 16, 4, salt) + 10 * grain;
          b = 55 + v * 0.8;
          g = 85 + v;
          r = 125 + v * 1.1;
          break;
        }
        case TextureStyle::Gravel: {
          double d1, d2;
          std::uint64_t id;
          tvoronoi(x, y, 4, salt, d1, d2, id);
          const double pb = 2.0 * static_cast<double>(id >> 40) / 16777215.0 - 1.0;
          const double edge = std::clamp((d2 - d1) / 1.2, 0.0, 1.0);
          const double v = (45 * pb + 6 * grain) * edge - 55 * (1 - edge);
          b = 115 + v;
          g = 122 + v;
          r = 132 + v;
          break;
        }
        case TextureStyle::Bedrock: {
          const double crack = std::fabs(tfbm(x, y, 32, 3, salt + 2));
          const double v = 22 * tfbm(x, y, 64, 3, salt) + 4 * grain - (crack < 0.04 ? 70 * (1 - crack / 0.04) : 0);
          b = 150 + v;
          g = 160 + v;
          r = 178 + v;
          break;
        }
        case TextureStyle::Rocks: {
          double d1, d2;
          std::uint64_t id;
          tvoronoi(x, y, 16, salt, d1, d2, id);
          const double pb = 2.0 * static_cast<double>(id >> 40) / 16777215.0 - 1.0;
          const double edge = std::clamp((d2 - d1) / 3.0, 0.0, 1.0);
          const double v = (50 * pb + 12 * grain + 15 * tfbm(x, y, 8, 2, salt)) * edge - 45 * (1 - edge);
          b = 72 + v;
          g = 78 + v;
          r = 90 + v;
          break;
        }
        case TextureStyle::Asphalt: {
          const double stone = hash_unit(static_cast<std::uint64_t>(x), static_cast<std::uint64_t>(y), salt + 9) > 0.985 ? 70 : 0;
          const double v = 22 * grain + stone + 5 * tfbm(x, y, 64, 2, salt);
          b = 58 + v;
          g = 57 + v;
          r = 55 + v;
          break;
        }
        case TextureStyle::Woodchip: {
          const float cb = chip_map[static_cast<std::size_t>(y) * kTile + x];
          const double v = cb > -999 ? cb + 8 * grain : -45 + 6 * grain;
          b = 45 + v * 0.6;
          g = 95 + v * 0.9;
          r = 150 + v;
          break;
        }
        case TextureStyle::Grass: {
          // Blades: noise stretched along a per-clump direction.
          const double clump = tfbm(x, y, 32, 2, salt + 3);
          const int sx = x, sy = (y * 4) % kTile;
          const double blade = tfbm(sx, sy, 4, 2, salt + 4);
          const double v = 40 * blade + 15 * clump + 8 * grain;
          b = 45 + 0.5 * v;
          g = 125 + v;
          r = 70 + 0.6 * v;
          break;
        }
      }
      std::uint8_t* p = &m0.bgr[(static_cast<std::size_t>(y) * kTile + x) * 3];
      p[0] = clamp8(b);
      p[1] = clamp8(g);
      p[2] = clamp8(r);
    }
  }
  t.levels.push_back(std::move(m0));
  build_mips(t);
  return t;
}

namespace {

std::vector<std::string> list_images(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return out;
  while (dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    const auto ends = [&](const char* s) {
      const std::string x(s);
      return n.size() > x.size() && n.compare(n.size() - x.size(), x.size(), x) == 0;
    };
    if (ends(".png") || ends(".jpg") || ends(".jpeg") || ends(".PNG") || ends(".JPG")) out.push_back(dir + "/" + n);
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

// Mirror-tiles a square BGR patch into a seamless kTile x kTile tile.
void tile_from_patch(const cv::Mat& patch_bgr, ClassTexture& t, double patch_m, const std::string& source) {
  cv::Mat p;
  cv::resize(patch_bgr, p, cv::Size(kTile / 2, kTile / 2), 0, 0, cv::INTER_AREA);
  cv::Mat ph, pv, phv, top, bottom, tile;
  cv::flip(p, ph, 1);
  cv::flip(p, pv, 0);
  cv::flip(p, phv, -1);
  cv::hconcat(p, ph, top);
  cv::hconcat(pv, phv, bottom);
  cv::vconcat(top, bottom, tile);
  MipLevel m0;
  m0.size = kTile;
  m0.bgr.assign(tile.data, tile.data + static_cast<std::size_t>(kTile) * kTile * 3);
  t.levels.clear();
  t.levels.push_back(std::move(m0));
  t.tile_m = 2 * patch_m;
  t.source = source;
  build_mips(t);
}

bool ai4mars_patch(const std::string& dir, const std::string& class_name, std::uint64_t seed, cv::Mat& patch,
                   std::string& source) {
  int label = -1, column = -1;
  if (class_name == "soil") label = 0, column = 1;
  if (class_name == "bedrock") label = 1, column = 2;
  if (class_name == "sand") label = 2, column = 3;
  if (class_name == "rocks") label = 3, column = 4;
  if (label < 0) return false;
  std::ifstream in(dir + "/class_fractions.csv");
  if (!in) return false;
  std::string line;
  std::vector<std::pair<double, std::string>> ranked;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string tok;
    std::vector<std::string> cols;
    while (std::getline(ss, tok, ',')) cols.push_back(tok);
    if (static_cast<int>(cols.size()) <= column) continue;
    ranked.emplace_back(-std::atof(cols[static_cast<std::size_t>(column)].c_str()), cols[0]);
  }
  std::sort(ranked.begin(), ranked.end());
  const std::size_t candidates = std::min<std::size_t>(ranked.size(), 12);
  constexpr int kWin = 72;
  for (std::size_t k = 0; k < candidates; ++k) {
    const std::string& id = ranked[(k + seed) % candidates].second;
    const cv::Mat mask = cv::imread(dir + "/masks/" + id + ".png", cv::IMREAD_GRAYSCALE);
    const cv::Mat img = cv::imread(dir + "/images/" + id + ".jpg", cv::IMREAD_COLOR);
    if (mask.empty() || img.empty() || mask.size() != img.size()) continue;
    cv::Mat bin = (mask == label) / 255, integral;
    cv::integral(bin, integral, CV_32S);
    // lower rows are nearer ground (larger texels on the ground): prefer them
    for (int y = mask.rows - kWin; y >= 0; y -= 8) {
      for (int x = 0; x + kWin <= mask.cols; x += 8) {
        const int s = integral.at<int>(y + kWin, x + kWin) - integral.at<int>(y, x + kWin) -
                      integral.at<int>(y + kWin, x) + integral.at<int>(y, x);
        if (s == kWin * kWin) {
          patch = img(cv::Rect(x, y, kWin, kWin)).clone();
          source = "ai4mars:" + id;
          return true;
        }
      }
    }
  }
  return false;
}

}  // namespace

bool make_photo_texture(const std::string& dir, const std::string& class_name, std::uint64_t seed,
                        ClassTexture& out, std::string* why) {
  try {
    cv::Mat patch;
    std::string source;
    if (ai4mars_patch(dir, class_name, seed, patch, source)) {
      tile_from_patch(patch, out, 0.6, source);  // a 72 px Navcam window near the rover spans ~0.6 m
      return true;
    }
    std::vector<std::string> files = list_images(dir + "/" + class_name);
    if (files.empty() && class_name == "soil") files = list_images(dir + "/compacted_soil");
    if (files.empty()) {
      if (why) *why = "no photos for '" + class_name + "' in " + dir;
      return false;
    }
    // The largest of a few seeded picks (more texture detail).
    cv::Mat best;
    std::string best_name;
    for (int k = 0; k < 6; ++k) {
      const std::string& f = files[(seed * 7 + static_cast<std::uint64_t>(k) * 13) % files.size()];
      cv::Mat img = cv::imread(f, cv::IMREAD_COLOR);
      if (!img.empty() && (best.empty() || img.total() > best.total())) {
        best = img;
        best_name = f;
      }
    }
    if (best.empty()) {
      if (why) *why = "photos for '" + class_name + "' would not decode";
      return false;
    }
    const int side = std::min(best.cols, best.rows);
    const cv::Mat sq = best(cv::Rect((best.cols - side) / 2, (best.rows - side) / 2, side, side));
    tile_from_patch(sq, out, 0.5, "photo:" + best_name);  // ground-surface crops: ~0.5 m of ground
    return true;
  } catch (const cv::Exception& e) {
    if (why) *why = std::string("OpenCV: ") + e.what();
    return false;
  }
}

}  // namespace slipnav::sim
