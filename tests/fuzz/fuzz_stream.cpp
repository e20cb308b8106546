// libFuzzer target: every text file of a recorded stream directory (docs/formats.md), read the way
// `slipnav replay` reads it: stream.yaml, calibration.yaml, can.log, images.csv, pose.txt
// (sim_io/stream read_stream) and the simulator's truth files truth/terrain.yaml, classes.csv,
// slopes.csv, steps.csv (sim_io/replay load_truth). The PNGs are not part of the input: an 8x8
// class_map.png is written for every input, so truth files that say cells 8x8 reach the CSVs.
// Input: the files' contents in that order, separated by lines "====" (FuzzSupport.hpp); a missing
// section is a missing file. Every input rewrites the scratch folder from scratch.
// Properties (a violation traps): no crash, UB, unbounded loop or escaping exception; images kept
// have strictly increasing stamps, poses too, CAN frames non-decreasing stamps; a stream refused
// (not usable) carries a fault naming a file; truth that loads is self-consistent in size.
#include <cstdio>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "sim_io/replay/Truth.hpp"
#include "sim_io/stream/StreamIo.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using slipnav::fuzz::check;

namespace {
const char* const kFiles[] = {"stream.yaml", "calibration.yaml", "can.log", "images.csv", "pose.txt",
                              "truth/terrain.yaml", "truth/classes.csv", "truth/slopes.csv", "truth/steps.csv"};
constexpr std::size_t kFileCount = sizeof(kFiles) / sizeof(kFiles[0]);
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string dir = fuzz::scratch_dir() + "/stream";
  static_cast<void>(::mkdir(dir.c_str(), 0755));
  static_cast<void>(::mkdir((dir + "/truth").c_str(), 0755));
  const cv::Mat class_map(8, 8, CV_8UC1, cv::Scalar(1));
  check(cv::imwrite(dir + "/truth/class_map.png", class_map));
  const auto sections = fuzz::split_sections(data, size, kFileCount);
  for (std::size_t i = 0; i < kFileCount; ++i) {
    const std::string path = dir + "/" + kFiles[i];
    std::remove(path.c_str());
    if (sections[i].present) check(fuzz::write_file(path, sections[i].data, sections[i].size));
  }
  stream::StreamData sd;
  stream::ReadOptions ro;
  ro.check_image_files = false;  // the PNGs are not part of the input: keep the entries, test the index
  const bool usable = stream::read_stream(dir, sd, ro);
  check(usable == sd.usable);
  if (!usable) check(!sd.faults.empty());
  for (std::size_t i = 1; i < sd.images.size(); ++i) check(sd.images[i].stamp_ns > sd.images[i - 1].stamp_ns);
  for (std::size_t i = 1; i < sd.poses.size(); ++i) check(sd.poses[i].stamp_ns > sd.poses[i - 1].stamp_ns);
  for (std::size_t i = 1; i < sd.can.size(); ++i) check(sd.can[i].stamp_ns >= sd.can[i - 1].stamp_ns);
  replay::StreamTruth truth;
  std::string err;
  if (replay::load_truth(dir, truth, &err)) {
    check(truth.class_map.size() == static_cast<std::size_t>(truth.cells_x) * static_cast<std::size_t>(truth.cells_y));
    check(truth.slopes.size() == static_cast<std::size_t>(truth.slope_n) * static_cast<std::size_t>(truth.slope_n));
    for (std::size_t i = 1; i < truth.steps.size(); ++i) check(truth.steps[i].end_ns >= truth.steps[i - 1].end_ns);
  } else {
    check(!err.empty());
  }
  return 0;
}
