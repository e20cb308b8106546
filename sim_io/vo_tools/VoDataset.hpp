#pragma once
// Stereo sequences for `slipnav vo-eval` (ground side): the KITTI odometry layout (image_0/,
// image_1/, calib.txt with P0:/P1:, poses.txt, optional times.txt) and slipnav streams (images.csv,
// calibration.yaml, the simulator's true pose.txt with truth/). Truth is the left camera's pose in
// one world frame per frame.
#include <cstdint>
#include <string>
#include <vector>

#include "components/vo/MotionEstimator.hpp"
#include "sim_io/vo_tools/VoMetrics.hpp"

namespace slipnav::voeval {

struct VoDataset {
  std::string name;
  vo::StereoCamera camera;
  std::vector<std::string> left, right;  // image paths
  std::vector<std::int64_t> stamp_ns;
  std::vector<PoseSample> truth;         // left camera in the world, per frame
  bool top_view_xz = false;              // KITTI: camera frame (x right, z forward); streams: world x-y
  PoseSample rover_from_left;            // streams: camera-to-rover extrinsics
};

bool load_kitti(const std::string& dir, VoDataset* ds, std::string* err);
bool load_stream_dataset(const std::string& dir, VoDataset* ds, std::string* err);

}  // namespace slipnav::voeval
