#include "sim_io/vo_tools/VoDataset.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include "sim_io/stream/StreamIo.hpp"

namespace slipnav::voeval {

namespace {

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

bool read_calib_line(const std::string& path, const std::string& key, double out[12]) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(key, 0) != 0) continue;
    std::istringstream is(line.substr(key.size()));
    for (int i = 0; i < 12; ++i) {
      if (!(is >> out[i])) return false;
    }
    return true;
  }
  return false;
}

std::string frame_name(const std::string& dir, const char* sub, std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu.png", i);
  return dir + "/" + sub + "/" + buf;
}

PoseSample from_pose3(const Pose3& p) {
  PoseSample s;
  s.t_s = static_cast<double>(p.stamp_ns) * 1e-9;
  s.r = p.q.normalized().toRotationMatrix();
  s.t = p.t;
  return s;
}

// Rover pose at stamp from a time-ordered list (linear position, slerp attitude).
bool interpolate(const std::vector<Pose3>& poses, std::int64_t stamp, Pose3* out) {
  if (poses.empty() || stamp < poses.front().stamp_ns || stamp > poses.back().stamp_ns) return false;
  std::size_t lo = 0, hi = poses.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (poses[mid].stamp_ns <= stamp ? lo : hi) = mid;
  }
  const Pose3& a = poses[lo];
  const Pose3& b = poses[hi];
  const double s = b.stamp_ns == a.stamp_ns ? 0.0 : static_cast<double>(stamp - a.stamp_ns) / (b.stamp_ns - a.stamp_ns);
  out->stamp_ns = stamp;
  out->t = a.t + s * (b.t - a.t);
  out->q = a.q.slerp(s, b.q);
  return true;
}

}  // namespace

bool load_kitti(const std::string& dir, VoDataset* ds, std::string* err) {
  double p0[12], p1[12];
  if (!read_calib_line(dir + "/calib.txt", "P0:", p0) || !read_calib_line(dir + "/calib.txt", "P1:", p1)) {
    *err = dir + "/calib.txt: P0:/P1: lines missing or malformed";
    return false;
  }
  ds->name = dir;
  ds->top_view_xz = true;
  ds->camera.fx = p0[0];
  ds->camera.fy = p0[5];
  ds->camera.cx = p0[2];
  ds->camera.cy = p0[6];
  ds->camera.baseline_m = -p1[3] / p1[0];
  if (!(ds->camera.fx > 0) || !(ds->camera.baseline_m > 0)) {
    *err = "calib.txt: focal length or baseline not positive";
    return false;
  }
  std::ifstream pf(dir + "/poses.txt");
  std::string line;
  while (std::getline(pf, line)) {
    std::istringstream is(line);
    double m[12];
    bool ok = true;
    for (double& v : m) ok = ok && static_cast<bool>(is >> v);
    if (!ok) {
      *err = dir + "/poses.txt: malformed line " + std::to_string(ds->truth.size() + 1);
      return false;
    }
    PoseSample s;
    s.r << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
    s.t << m[3], m[7], m[11];
    ds->truth.push_back(s);
  }
  std::ifstream tf(dir + "/times.txt");
  std::vector<double> times;
  for (double t = 0; tf >> t;) times.push_back(t);
  for (std::size_t i = 0; i < ds->truth.size(); ++i) {
    const std::string l = frame_name(dir, "image_0", i), r = frame_name(dir, "image_1", i);
    if (!exists(l) || !exists(r)) {
      *err = "missing image pair " + l;
      return false;
    }
    ds->left.push_back(l);
    ds->right.push_back(r);
    const double t = i < times.size() ? times[i] : 0.1 * static_cast<double>(i);  // KITTI's 10 Hz
    ds->truth[i].t_s = t;
    ds->stamp_ns.push_back(static_cast<std::int64_t>(std::llround(t * 1e9)) + 1);
  }
  if (ds->truth.size() < 2) {
    *err = dir + ": fewer than two frames with poses";
    return false;
  }
  return true;
}

bool load_stream_dataset(const std::string& dir, VoDataset* ds, std::string* err) {
  stream::StreamData data;
  if (!stream::read_stream(dir, data) || !data.has_calibration) {
    *err = dir + ": not a readable stream with calibration.yaml";
    return false;
  }
  if (data.meta.pose_source != "ground_truth" || !data.meta.has_truth) {
    *err = dir + ": no truth (vo-eval needs a simulated stream: truth/ and the true pose.txt)";
    return false;
  }
  const stream::StereoCalibration& c = data.calibration;
  ds->name = dir;
  ds->camera.fx = c.K1[0];
  ds->camera.fy = c.K1[4];
  ds->camera.cx = c.K1[2];
  ds->camera.cy = c.K1[5];
  ds->camera.baseline_m = c.baseline_m();
  ds->rover_from_left = from_pose3(c.rover_from_left);
  for (const stream::ImageEntry& e : data.images) {
    Pose3 rover;
    if (!interpolate(data.poses, e.stamp_ns, &rover)) continue;
    const PoseSample wr = from_pose3(rover);
    PoseSample cam;
    cam.t_s = static_cast<double>(e.stamp_ns - data.meta.start_ns) * 1e-9;
    cam.r = wr.r * ds->rover_from_left.r;
    cam.t = wr.r * ds->rover_from_left.t + wr.t;
    ds->truth.push_back(cam);
    ds->left.push_back(dir + "/" + e.left);
    ds->right.push_back(dir + "/" + e.right);
    ds->stamp_ns.push_back(e.stamp_ns);
  }
  if (ds->truth.size() < 2) {
    *err = dir + ": fewer than two stereo pairs with a true pose";
    return false;
  }
  return true;
}

}  // namespace slipnav::voeval
