#pragma once
// Runs our VO and the OpenCV reference over a VoDataset, frame by frame interleaved (so machine
// load hits both alike), on the same grey images decoded beforehand. Ground side.
#include <string>
#include <vector>

#include "components/vo/VisualOdometry.hpp"
#include "sim_io/vo_tools/VoDataset.hpp"

namespace slipnav::voeval {

struct VoRunResult {
  std::vector<PoseSample> poses;  // left camera in the first frame's camera frame, every frame
  double ms_per_frame = 0;
  int failures = 0;               // frames without a measured pose (bridged)
  std::size_t rejected = 0, keyframes = 0;
  double mean_inliers = 0;
  double units_per_frame = 0;     // VoCost units (~1000 instructions each)
  vo::VoCounters counters;
};

// Our VO's configuration for a camera: the defaults of VoConfig, nothing per data set.
vo::VoConfig default_vo_config(const vo::StereoCamera& cam);
bool run_both(VoDataset& ds, VoRunResult* ours, VoRunResult* ref, std::string* err);

}  // namespace slipnav::voeval
