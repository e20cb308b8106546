// `slipnav calibrate-stereo`: chessboard stereo calibration to calibration.yaml (+ .json report).
//   slipnav calibrate-stereo (--list stereo_calib.xml | --dir DIR) --board 9x6 --square-m 0.025
//                            --out calibration.yaml
#include "sim_io/stereo_tools/CalibrateStereo.hpp"

#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "components/stereo/CalibrationYaml.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/ground/GroundWriters.hpp"
#include "sim_io/stereo_tools/ImageList.hpp"

namespace slipnav::ground {
namespace {

std::string folder_of(const std::string& path) {
  const std::size_t s = path.find_last_of('/');
  return s == std::string::npos ? std::string(".") : path.substr(0, s);
}

bool find_corners(const std::string& path, cv::Size board, std::vector<cv::Point2f>* corners, cv::Size* size) {
  const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (img.empty()) return false;
  *size = img.size();
  if (!cv::findChessboardCorners(img, board, *corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return false;
  }
  cv::cornerSubPix(img, *corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return true;
}

void copy_mat(const cv::Mat& m, double* out, int n) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  d = d.reshape(1, 1);
  for (int i = 0; i < n && i < static_cast<int>(d.total()); ++i) out[i] = d.at<double>(0, i);
}

}  // namespace

bool read_image_list(const std::string& path, std::vector<std::pair<std::string, std::string>>* pairs,
                     std::string* error) {
  std::ifstream in(path, std::ios::binary);
  std::string text(kImageListMaxBytes + 1, '\0');
  if (!in) {
    *error = "cannot open " + path;
    return false;
  }
  in.read(&text[0], static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  std::vector<std::string> names;
  std::string why;
  if (in.bad() || !parse_image_list(text, &names, &why)) {
    *error = path + ": not an image list (" + (in.bad() ? std::string("read error") : why) + ")";
    return false;
  }
  if (names.size() < 2 || names.size() % 2 != 0) {
    *error = path + ": the list needs left/right pairs";
    return false;
  }
  const std::string dir = folder_of(path);
  for (std::size_t i = 0; i + 1 < names.size(); i += 2) {
    auto resolve = [&dir](const std::string& f) { return f[0] == '/' ? f : dir + "/" + f; };
    pairs->emplace_back(resolve(names[i]), resolve(names[i + 1]));
  }
  return true;
}

bool list_folder_pairs(const std::string& dir, std::vector<std::pair<std::string, std::string>>* pairs,
                       std::string* error) {
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) {
    *error = "cannot open folder " + dir;
    return false;
  }
  std::vector<std::string> lefts;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.rfind("left", 0) == 0) lefts.push_back(name);
  }
  ::closedir(d);
  std::sort(lefts.begin(), lefts.end());
  for (const std::string& l : lefts) {
    const std::string r = "right" + l.substr(4);
    FILE* f = std::fopen((dir + "/" + r).c_str(), "rb");
    if (f == nullptr) continue;
    std::fclose(f);
    pairs->emplace_back(dir + "/" + l, dir + "/" + r);
  }
  if (pairs->empty()) {
    *error = "no left*/right* pairs in " + dir;
    return false;
  }
  return true;
}

bool calibrate_stereo(const std::vector<std::pair<std::string, std::string>>& pairs, int board_w, int board_h,
                      double square_m, StereoCalibrationReport* report, std::string* error) {
  if (board_w < 2 || board_h < 2 || !(square_m > 0)) {
    *error = "bad board description";
    return false;
  }
  const cv::Size board(board_w, board_h);
  std::vector<std::vector<cv::Point2f>> pts_l, pts_r;
  cv::Size size;
  report->pairs_total = static_cast<int>(pairs.size());
  try {
    for (const auto& p : pairs) {
      std::vector<cv::Point2f> cl, cr;
      cv::Size sl, sr;
      if (!find_corners(p.first, board, &cl, &sl) || !find_corners(p.second, board, &cr, &sr)) continue;
      if (sl != sr || (!size.empty() && sl != size)) continue;
      size = sl;
      pts_l.push_back(cl);
      pts_r.push_back(cr);
    }
    report->pairs_used = static_cast<int>(pts_l.size());
    if (pts_l.size() < 3) {
      *error = "the board was found in fewer than 3 pairs";
      return false;
    }
    std::vector<cv::Point3f> model;
    for (int y = 0; y < board_h; ++y)
      for (int x = 0; x < board_w; ++x)
        model.emplace_back(static_cast<float>(x * square_m), static_cast<float>(y * square_m), 0.0f);
    const std::vector<std::vector<cv::Point3f>> obj(pts_l.size(), model);
    cv::Mat k1, d1, k2, d2, r, t, e, f;
    std::vector<cv::Mat> rv, tv;
    report->left_rms_px = cv::calibrateCamera(obj, pts_l, size, k1, d1, rv, tv);
    report->right_rms_px = cv::calibrateCamera(obj, pts_r, size, k2, d2, rv, tv);
    report->rms_px = cv::stereoCalibrate(
        obj, pts_l, pts_r, k1, d1, k2, d2, size, r, t, e, f, cv::CALIB_USE_INTRINSIC_GUESS,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));
    StereoCalibration& c = report->calibration;
    copy_mat(k1, c.k1, 9);
    copy_mat(d1, c.d1, 8);
    copy_mat(k2, c.k2, 9);
    copy_mat(d2, c.d2, 8);
    copy_mat(r, c.r, 9);
    copy_mat(t, c.t, 3);
    c.image_width = size.width;
    c.image_height = size.height;
    c.rms_px = report->rms_px;
    report->baseline_m = cv::norm(t);
  } catch (const cv::Exception& ex) {
    *error = std::string("OpenCV: ") + ex.what();
    return false;
  }
  return true;
}

}  // namespace slipnav::ground

namespace slipnav::app {

namespace {

struct CalibrateOptions {
  std::string list, dir, board = "9x6", out = "calibration.yaml", stamp;
  double square_m = 0.025;
};

// --stamp: a calibration edited by hand gets its checksum line again, once its shape is checked.
int stamp_command(const std::string& path) {
  const auto doc = std::make_unique<CalYamlDoc>();  // ~10 kB: not on the stack
  const Status s = stamp_calibration_crc(path.c_str(), doc.get());
  if (!ok(s)) std::fprintf(stderr, "calibrate-stereo: %s: %s (%s)\n", path.c_str(), doc->why, to_string(s));
  if (ok(s)) std::printf("calibrate-stereo: %s: checksum line written\n", path.c_str());
  return ok(s) ? 0 : 1;
}

// "COLSxROWS" inner corners, each 2..100.
bool parse_board(const std::string& text, int& cols, int& rows) {
  char tail = 0;
  return std::sscanf(text.c_str(), "%dx%d%c", &cols, &rows, &tail) == 2 && cols >= 2 && rows >= 2 && cols <= 100 &&
         rows <= 100;
}

int calibrate_command(const CLI::App& cmd, const CalibrateOptions& options) {
  const std::string& list = options.list;
  const std::string& dir = options.dir;
  const double square = options.square_m;
  const std::string& out = options.out;
  int bw = 0, bh = 0;
  if (!options.stamp.empty()) {
    if (!list.empty() || !dir.empty()) return refuse_usage(cmd, "--stamp takes no images");
    return stamp_command(options.stamp);
  }
  if (list.empty() == dir.empty()) return refuse_usage(cmd, "give exactly one of --list and --dir");
  if (!parse_board(options.board, bw, bh)) return refuse_usage(cmd, "--board expects COLSxROWS inner corners, e.g. 9x6");
  std::vector<std::pair<std::string, std::string>> pairs;
  std::string error;
  const bool listed = list.empty() ? ground::list_folder_pairs(dir, &pairs, &error)
                                   : ground::read_image_list(list, &pairs, &error);
  ground::StereoCalibrationReport rep;
  if (!listed || !ground::calibrate_stereo(pairs, bw, bh, square, &rep, &error)) {
    std::fprintf(stderr, "calibrate-stereo: %s\n", error.c_str());
    return 1;
  }
  if (!ok(save_stereo_calibration(out.c_str(), rep.calibration))) {
    std::fprintf(stderr, "calibrate-stereo: cannot write %s\n", out.c_str());
    return 1;
  }
  std::string json = out;
  const std::size_t dot = json.find_last_of('.');
  json = (dot == std::string::npos || dot < json.find_last_of('/') + 1 ? json : json.substr(0, dot)) + ".json";
  ground::JsonObject o;
  o.add("rms_px", rep.rms_px)
      .add("left_rms_px", rep.left_rms_px)
      .add("right_rms_px", rep.right_rms_px)
      .add("pairs_total", rep.pairs_total)
      .add("pairs_used", rep.pairs_used)
      .add("baseline_m", rep.baseline_m)
      .add("image_width", rep.calibration.image_width)
      .add("image_height", rep.calibration.image_height)
      .add("calibration", out);
  if (!o.write(json)) {
    std::fprintf(stderr, "calibrate-stereo: cannot write %s\n", json.c_str());
    return 1;
  }
  std::printf("pairs used %d of %d; reprojection RMS: stereo %.3f px (left %.3f, right %.3f); baseline %.4f m\n",
              rep.pairs_used, rep.pairs_total, rep.rms_px, rep.left_rms_px, rep.right_rms_px, rep.baseline_m);
  std::printf("wrote %s and %s\n", out.c_str(), json.c_str());
  return 0;
}

}  // namespace

Job declare_calibrate_stereo(CLI::App& cmd) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::Option* list = cmd.add_option("--list", o->list, "OpenCV image list (stereo_calib.xml: left, right, ...)");
  cmd.add_option("--dir", o->dir, "folder of left*/right* image pairs")->excludes(list);
  cmd.add_option("--board", o->board, "chessboard inner corners, COLSxROWS")->check(CLI::Validator(
      [](std::string& v) {
        int c = 0, r = 0;
        return parse_board(v, c, r) ? std::string() : "expects COLSxROWS inner corners, e.g. 9x6";
      },
      "COLSxROWS"));
  cmd.add_option("--square-m", o->square_m, "chessboard square size")->check(CLI::Range(0.001, 1.0));
  cmd.add_option("--out", o->out, "calibration YAML to write (and .json beside it with the errors)");
  cmd.add_option("--stamp", o->stamp,
                 "only check the shape of calibration FILE (edited by hand) and write its checksum line again");
  return [o, &cmd] { return calibrate_command(cmd, *o); };
}

}  // namespace slipnav::app
