#pragma once
// Trajectory metrics of the visual odometry evaluation (ground side):
//   KITTI-style relative error: for every start frame and every sub-segment length L (10, 20, 30,
//   40 m of true path), the error of the estimated relative pose over the first frame pair at least
//   L apart, translation as percent of L and rotation in degrees per metre, averaged over all
//   sub-segments (the KITTI devkit starts every 10th frame; we start at every frame);
//   end-point drift in percent of the distance travelled.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace slipnav::voeval {

struct PoseSample {
  double t_s = 0;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();  // p_world = r p + t
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

struct TrajectoryScore {
  double translation_error_pct = 0;  // NaN when no sub-segment fits
  double rotation_error_deg_per_m = 0;
  double endpoint_drift_pct = 0;
  std::size_t segments = 0;
};

double path_length_m(const std::vector<PoseSample>& truth);
// truth and estimate: same frames, same world frame.
TrajectoryScore score_trajectory(const std::vector<PoseSample>& truth, const std::vector<PoseSample>& estimate,
                                 const std::vector<double>& lengths_m);
// TUM lines "t tx ty tz qx qy qz qw".
bool write_tum(const std::string& path, const std::vector<PoseSample>& poses);

}  // namespace slipnav::voeval
