// Instruction-count probe for the VO timing test (label timing): the rover's 320x240 VO on the
// ray-cast test scene (camera pitched down 25 degrees, 0.15 m a frame); two frames warm up, then
// exactly one tracked frame (pyramid, tracking, stereo, RANSAC, refinement) is bracketed with
// callgrind client requests. Prints the work units the frame was charged (cost-model check).
// Mode "frame": the third frame drives straight on. Mode "turn": the third frame has turned 16
// degrees (a sudden fast turn): tracking loses the features, the coarse shift search and the
// re-tracking recover them (the frame's extra work).
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "components/vo/VisualOdometry.hpp"
#include "components/vo/test/VoTestScene.hpp"

int main(int argc, char** argv) {
  using namespace slipnav;
  using namespace slipnav::vo;
  const test::Scene scene;
  std::vector<std::uint8_t> l[3], r[3];
  const bool turn = argc > 1 && std::strcmp(argv[1], "turn") == 0;
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(-0.44, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    const double yaw_rad = turn && i == 2 ? 16.0 * M_PI / 180.0 : 0.0;
    const Eigen::Matrix3d r_i = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()).toRotationMatrix() * rot;
    scene.render(r_i, Eigen::Vector3d(0, 0, 0.15 * i), false, &l[i]);
    scene.render(r_i, Eigen::Vector3d(0, 0, 0.15 * i), true, &r[i]);
  }
  InitArena arena;
  if (!arena.reserve(16u << 20)) return 1;
  VisualOdometry vo;
  VoConfig cfg;
  cfg.camera = scene.cam;
  if (vo.init(arena, cfg) != Status::Ok) return 1;
  arena.seal();
  const StereoCamera& c = scene.cam;
  for (int i = 0; i < 2; ++i) {
    (void)vo.process(ConstImageU8(l[i].data(), c.width, c.height, c.width, 1),
                     ConstImageU8(r[i].data(), c.width, c.height, c.width, 1), (i + 1) * 100000000LL);
  }
  const std::uint64_t units0 = vo.counters().units;
  CALLGRIND_ZERO_STATS;
  CALLGRIND_START_INSTRUMENTATION;
  const VoOutput& o = vo.process(ConstImageU8(l[2].data(), c.width, c.height, c.width, 1),
                                 ConstImageU8(r[2].data(), c.width, c.height, c.width, 1), 300000000LL);
  CALLGRIND_STOP_INSTRUMENTATION;
  CALLGRIND_DUMP_STATS_AT("one-cycle");
  std::printf("status %d inliers %d units %llu coarse searches %llu\n", static_cast<int>(o.status), o.inliers,
              static_cast<unsigned long long>(vo.counters().units - units0),
              static_cast<unsigned long long>(vo.counters().coarse_searches));
  // A turn frame that did not need (or survive) the recovery would measure something else.
  if (turn && vo.counters().coarse_searches != 1) return 1;
  return o.status == FrameStatus::Ok ? 0 : 1;
}
