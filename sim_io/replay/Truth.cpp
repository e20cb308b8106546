#include "sim_io/replay/Truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace slipnav::replay {

namespace {
std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream is(line);
  while (std::getline(is, cur, sep)) out.push_back(cur);
  return out;
}
bool yaml_value(const std::string& text, const std::string& key, std::string& out) {
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    if (line.rfind(key + ":", 0) == 0) {
      out = line.substr(key.size() + 1);
      while (!out.empty() && out.front() == ' ') out.erase(out.begin());
      return true;
    }
  }
  return false;
}
}  // namespace

std::int32_t StreamTruth::class_at(double x, double y) const {
  if (res_m <= 0) return -1;
  const double fi = std::floor((x - origin_x_m) / res_m);
  const double fj = std::floor((y - origin_y_m) / res_m);
  if (fi < 0 || fj < 0 || fi >= cells_x || fj >= cells_y) return -1;
  return class_map[static_cast<std::size_t>(fj) * static_cast<std::size_t>(cells_x) + static_cast<std::size_t>(fi)];
}

double StreamTruth::purity(double x0, double y0, double side, std::int32_t cls) const {
  int n = 0, same = 0;
  for (int j = 0; j < 8; ++j) {
    for (int i = 0; i < 8; ++i) {
      const std::int32_t c = class_at(x0 + (i + 0.5) * side / 8, y0 + (j + 0.5) * side / 8);
      ++n;
      same += c == cls ? 1 : 0;
    }
  }
  return n > 0 ? static_cast<double>(same) / n : 0.0;
}

const TruthCell* StreamTruth::slope_cell(double x, double y) const {
  if (slope_n <= 0) return nullptr;
  const double fi = std::floor((x - origin_x_m) / slope_cell_m);
  const double fj = std::floor((y - origin_y_m) / slope_cell_m);
  if (fi < 0 || fj < 0 || fi >= slope_n || fj >= slope_n) return nullptr;
  return &slopes[static_cast<std::size_t>(fj) * static_cast<std::size_t>(slope_n) + static_cast<std::size_t>(fi)];
}

bool load_truth(const std::string& dir, StreamTruth& t, std::string* err) {
  t = StreamTruth{};
  const std::string td = dir + "/truth";
  std::ifstream yf(td + "/terrain.yaml");
  if (!yf) {
    if (err) *err = td + "/terrain.yaml: missing (stream has no truth)";
    return false;
  }
  std::stringstream ys;
  ys << yf.rdbuf();
  std::string v;
  if (!yaml_value(ys.str(), "cells_x", v)) {
    if (err) *err = td + "/terrain.yaml: no cells_x";
    return false;
  }
  t.cells_x = std::atoi(v.c_str());
  if (yaml_value(ys.str(), "cells_y", v)) t.cells_y = std::atoi(v.c_str());
  if (yaml_value(ys.str(), "resolution_m", v)) t.res_m = std::atof(v.c_str());
  if (yaml_value(ys.str(), "origin_x_m", v)) t.origin_x_m = std::atof(v.c_str());
  if (yaml_value(ys.str(), "origin_y_m", v)) t.origin_y_m = std::atof(v.c_str());
  if (yaml_value(ys.str(), "slope_cell_m", v)) t.slope_cell_m = std::atof(v.c_str());
  cv::Mat cls;
  try {
    cls = cv::imread(td + "/class_map.png", cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
  }
  if (cls.empty() || cls.cols != t.cells_x || cls.rows != t.cells_y || t.res_m <= 0) {
    if (err) *err = td + "/class_map.png: missing or not " + std::to_string(t.cells_x) + "x" + std::to_string(t.cells_y);
    return false;
  }
  t.class_map.assign(cls.data, cls.data + static_cast<std::size_t>(cls.total()));
  {
    double scale = 0.001, offset = 32768;
    if (yaml_value(ys.str(), "height_scale_m", v)) scale = std::atof(v.c_str());
    if (yaml_value(ys.str(), "height_offset", v)) offset = std::atof(v.c_str());
    cv::Mat h;
    try {
      h = cv::imread(td + "/height.png", cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
    }
    if (!h.empty() && h.type() == CV_16U && h.cols == t.cells_x && h.rows == t.cells_y) {
      t.height_m.resize(static_cast<std::size_t>(h.total()));
      for (int j = 0; j < h.rows; ++j) {
        for (int i = 0; i < h.cols; ++i) {
          t.height_m[static_cast<std::size_t>(j) * static_cast<std::size_t>(h.cols) + static_cast<std::size_t>(i)] =
              static_cast<float>((h.at<std::uint16_t>(j, i) - offset) * scale);
        }
      }
    }
  }
  std::ifstream cf(td + "/classes.csv");
  std::string line;
  std::getline(cf, line);
  while (std::getline(cf, line)) {
    const auto f = split(line, ',');
    // Class ids are the class map's u8 pixel values: anything else is ignored (fuzz_stream: a
    // huge or negative id made the name table allocate without bound).
    const int raw_id = f.size() >= 2 ? std::atoi(f[0].c_str()) : -1;
    if (raw_id >= 0 && raw_id <= 255) {
      const auto id = static_cast<std::size_t>(raw_id);
      if (t.class_names.size() <= id) t.class_names.resize(id + 1);
      t.class_names[id] = f[1];
    }
  }
  std::ifstream sf(td + "/slopes.csv");
  std::getline(sf, line);
  std::int32_t max_ix = -1;
  while (std::getline(sf, line)) {
    const auto f = split(line, ',');
    if (f.size() < 9) continue;
    TruthCell c;
    const int ix = std::atoi(f[0].c_str());
    if (ix < 0 || ix > 1 << 15) continue;  // not a cell of any map we write (and no overflow below)
    c.x_m = std::atof(f[2].c_str());
    c.y_m = std::atof(f[3].c_str());
    c.cls = std::atoi(f[4].c_str());
    c.dzdx = std::atof(f[5].c_str());
    c.dzdy = std::atof(f[6].c_str());
    c.height_m = std::atof(f[8].c_str());
    if (ix > max_ix) max_ix = ix;
    t.slopes.push_back(c);
  }
  t.slope_n = max_ix + 1;
  if (static_cast<std::size_t>(t.slope_n) * static_cast<std::size_t>(t.slope_n) != t.slopes.size()) {
    t.slope_n = 0;
    t.slopes.clear();
  }
  std::ifstream stf(td + "/steps.csv");
  if (!std::getline(stf, line)) {
    if (err) *err = td + "/steps.csv: missing";
    return false;
  }
  const auto header = split(line, ',');
  auto col = [&](const char* name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int c_end = col("end_ns"), c_valid = col("valid"), c_x = col("x_m"), c_y = col("y_m"),
            c_sx = col("slip_x_pct"), c_sy = col("slip_y_pct"), c_syaw = col("slip_yaw_pct");
  const int c_start = col("start_ns"), c_pitch = col("pitch_rad"), c_roll = col("roll_rad"), c_cls = col("class");
  const int c_yaw = col("yaw_rad"), c_act_yaw = col("act_yaw_rad");
  if (c_end < 0 || c_x < 0 || c_y < 0 || c_sx < 0) {
    if (err) *err = td + "/steps.csv: missing columns";
    return false;
  }
  while (std::getline(stf, line)) {
    const auto f = split(line, ',');
    // Every column used must be on this line (a short line is skipped, never read past).
    const int needed = std::max(std::max(c_end, c_valid), std::max(std::max(c_x, c_y), std::max(c_sx, std::max(c_sy, c_syaw))));
    if (static_cast<int>(f.size()) <= needed) continue;
    if (c_valid >= 0 && std::atoi(f[static_cast<std::size_t>(c_valid)].c_str()) == 0) continue;
    TruthStep s;
    s.end_ns = std::strtoll(f[static_cast<std::size_t>(c_end)].c_str(), nullptr, 10);
    s.x_m = std::atof(f[static_cast<std::size_t>(c_x)].c_str());
    s.y_m = std::atof(f[static_cast<std::size_t>(c_y)].c_str());
    s.slip_x_pct = std::atof(f[static_cast<std::size_t>(c_sx)].c_str());
    if (c_sy >= 0) s.slip_y_pct = std::atof(f[static_cast<std::size_t>(c_sy)].c_str());
    if (c_syaw >= 0) s.slip_yaw_pct = std::atof(f[static_cast<std::size_t>(c_syaw)].c_str());
    const auto has = [&](int c) { return c >= 0 && static_cast<std::size_t>(c) < f.size(); };
    if (has(c_start)) s.start_ns = std::strtoll(f[static_cast<std::size_t>(c_start)].c_str(), nullptr, 10);
    if (has(c_pitch)) s.pitch_rad = std::atof(f[static_cast<std::size_t>(c_pitch)].c_str());
    if (has(c_roll)) s.roll_rad = std::atof(f[static_cast<std::size_t>(c_roll)].c_str());
    if (has(c_cls)) s.cls = std::atoi(f[static_cast<std::size_t>(c_cls)].c_str());
    if (has(c_yaw) && has(c_act_yaw)) {  // the heading driven, as SlipMeasurement's for the step
      s.heading_rad = step_heading_rad(std::atof(f[static_cast<std::size_t>(c_yaw)].c_str()),
                                       std::atof(f[static_cast<std::size_t>(c_act_yaw)].c_str()));
    }
    if (!t.steps.empty() && s.end_ns <= t.steps.back().end_ns) continue;
    t.steps.push_back(s);
  }
  t.loaded = true;
  return true;
}

}  // namespace slipnav::replay
