// libFuzzer target: OpenCV FileStorage stereo calibration, through both readers that take one:
// the flight loader (components/stereo load_stereo_calibration, calibrate-stereo's output) and the
// stream reader's calibration.yaml (sim_io/stream read_calibration, with the extrinsics).
// Properties (a violation traps): no crash, UB, unbounded loop or escaping exception; a stream
// calibration refused carries a fault; an accepted flight calibration is valid(), and saved and
// loaded again it gives back exactly the same numbers.
#include <cstring>
#include <string>
#include <vector>

#include "components/stereo/StereoCalibration.hpp"
#include "sim_io/stream/StreamIo.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using slipnav::fuzz::check;

namespace {
bool same(const StereoCalibration& a, const StereoCalibration& b) {
  return std::memcmp(a.k1, b.k1, sizeof a.k1) == 0 && std::memcmp(a.d1, b.d1, sizeof a.d1) == 0 &&
         std::memcmp(a.k2, b.k2, sizeof a.k2) == 0 && std::memcmp(a.d2, b.d2, sizeof a.d2) == 0 &&
         std::memcmp(a.r, b.r, sizeof a.r) == 0 && std::memcmp(a.t, b.t, sizeof a.t) == 0 &&
         a.image_width == b.image_width && a.image_height == b.image_height;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::scratch_dir() + "/calibration.yaml";
  check(fuzz::write_file(path, data, size));
  StereoCalibration cal;
  if (load_stereo_calibration(path.c_str(), &cal) == Status::Ok) {
    check(cal.valid());
    const std::string again = fuzz::scratch_dir() + "/calibration-again.yaml";
    check(save_stereo_calibration(again.c_str(), cal) == Status::Ok);
    StereoCalibration back;
    check(load_stereo_calibration(again.c_str(), &back) == Status::Ok);
    check(same(cal, back));
  }
  stream::StereoCalibration sc;
  std::vector<stream::StreamFault> faults;
  if (!stream::read_calibration(path, sc, faults)) check(!faults.empty());
  return 0;
}
