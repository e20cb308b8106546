#pragma once
// Runs our VO and the OpenCV reference over a VoDataset, frame by frame interleaved (so machine
// load hits both alike), on the same grey images decoded beforehand. Ground side.
#include <string>
#include <vector>

#include "components/vo/VisualOdometry.hpp"
#include "sim_io/vo_tools/VoDataset.hpp"

namespace slipnav::voeval {

// One frame of our VO as it came out (frames.csv of vo-eval: why a frame failed, where).
struct VoFrameRecord {
  vo::FrameStatus status = vo::FrameStatus::Rejected;
  vo::MotionVerdict verdict = vo::MotionVerdict::Ok;
  vo::Reject reject = vo::Reject::None;
  std::int32_t tracked = 0, inliers = 0, features = 0;
  bool keyframe = false;
  std::uint64_t coarse_searches = 0, relaxed_detections = 0;  // engine's counters after the frame
};

struct VoRunResult {
  std::vector<PoseSample> poses;  // left camera in the first frame's camera frame, every frame
  double ms_per_frame = 0;
  int failures = 0;               // frames without a measured pose (bridged)
  std::size_t rejected = 0, keyframes = 0;
  double mean_inliers = 0;
  double units_per_frame = 0;     // VoCost units (~1000 instructions each)
  vo::VoCounters counters;
  std::vector<VoFrameRecord> frames;  // ours only
};

// Our VO's configuration for a camera: the defaults of VoConfig, nothing per data set.
vo::VoConfig default_vo_config(const vo::StereoCamera& cam);
bool run_both(VoDataset& ds, VoRunResult* ours, VoRunResult* ref, std::string* err);

}  // namespace slipnav::voeval
