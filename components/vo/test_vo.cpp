// Visual odometry on a ray-cast stereo scene with exact truth: accuracy, determinism, slicing,
// and every kind of bad input as a counted rejection that never yields a pose.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "components/vo/VisualOdometry.hpp"
#include "components/vo/test/VoTestScene.hpp"

namespace slipnav::vo {
namespace {

struct Frame {
  std::vector<std::uint8_t> left, right;
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
};

// A drive forward with a gentle turn: step_m a frame, yaw_deg a frame (about the vertical, the
// world's y axis), the camera pitched down 25 degrees like the rover's mast cameras.
std::vector<Frame> make_drive(const test::Scene& scene, int frames, double step_m, double yaw_deg) {
  std::vector<Frame> out(static_cast<std::size_t>(frames));
  double yaw = 0;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (int i = 0; i < frames; ++i) {
    Frame& f = out[static_cast<std::size_t>(i)];
    f.r = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-25.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
    f.t = t;
    scene.render(f.r, f.t, false, &f.left);
    scene.render(f.r, f.t, true, &f.right);
    yaw += yaw_deg * M_PI / 180.0;
    t += Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::Vector3d(0, 0, step_m);
  }
  return out;
}

ConstImageU8 view(const std::vector<std::uint8_t>& px, const StereoCamera& cam) {
  return ConstImageU8(px.data(), cam.width, cam.height, cam.width, 1);
}

struct Engine {
  InitArena arena;
  VisualOdometry vo;
  explicit Engine(const StereoCamera& cam) {
    EXPECT_TRUE(arena.reserve(16u << 20));
    VoConfig cfg;
    cfg.camera = cam;
    EXPECT_EQ(vo.init(arena, cfg), Status::Ok);
    arena.seal();
  }
};

const std::vector<Frame>& drive() {
  static const test::Scene scene;
  static const std::vector<Frame> frames = make_drive(scene, 16, 0.15, 1.0);
  return frames;
}

TEST(VisualOdometry, FollowsATurningDriveWithinOneAndAHalfPercent) {
  const test::Scene scene;
  Engine e(scene.cam);
  const auto& frames = drive();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const VoOutput& o = e.vo.process(view(frames[i].left, scene.cam), view(frames[i].right, scene.cam),
                                     static_cast<std::int64_t>(i + 1) * 100000000);
    ASSERT_TRUE(o.pose_valid()) << "frame " << i << " status " << static_cast<int>(o.status) << " verdict "
                                << to_string(o.verdict) << " tracked " << o.tracked;
    if (i > 0) {
      EXPECT_GT(o.inliers, 40) << "frame " << i;
    }
  }
  const VoOutput& o = e.vo.output();
  const double dist = 0.15 * static_cast<double>(frames.size() - 1);
  // The VO's world is the first camera's frame.
  const Eigen::Vector3d end = frames[0].r * o.t_world_cam + frames[0].t;
  const Eigen::Matrix3d end_r = frames[0].r * o.r_world_cam;
  const double err = (end - frames.back().t).norm();
  const double rot_deg = Eigen::AngleAxisd(end_r.transpose() * frames.back().r).angle() * 180.0 / M_PI;
  // Measured 1.0 % (2.3 cm over 2.25 m); KITTI and the simulator are scored by vo-eval (docs/vo.md).
  EXPECT_LT(err, 0.015 * dist) << "end point " << end.transpose() << " truth " << frames.back().t.transpose();
  EXPECT_LT(rot_deg, 0.2);
  EXPECT_EQ(e.vo.counters().failures, 0u);
  // The covariance is a proper one: symmetric positive definite, translation sigma mm to cm.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(o.covariance);
  EXPECT_GT(eig.eigenvalues()(0), 0.0);
  const double sigma_t = std::sqrt(o.covariance(5, 5));
  EXPECT_GT(sigma_t, 1e-5);
  EXPECT_LT(sigma_t, 0.05);
}

TEST(VisualOdometry, SlicedUnderASmallBudgetGivesBitIdenticalPoses) {
  const test::Scene scene;
  Engine whole(scene.cam), sliced(scene.cam);
  const auto& frames = drive();
  std::uint64_t slices = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    const std::int64_t stamp = static_cast<std::int64_t>(i + 1) * 100000000;
    const VoOutput& a = whole.vo.process(view(frames[i].left, scene.cam), view(frames[i].right, scene.cam), stamp);
    ASSERT_EQ(sliced.vo.begin(view(frames[i].left, scene.cam), view(frames[i].right, scene.cam), stamp),
              FrameStatus::Ok);
    bool done = false;
    for (int k = 0; k < 100000 && !done; ++k, ++slices) {
      WorkBudget budget(300);
      done = sliced.vo.run_slice(budget);
      ASSERT_LE(budget.used(), 300u);
    }
    ASSERT_TRUE(done);
    const VoOutput& b = sliced.vo.output();
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.t_world_cam, b.t_world_cam) << "frame " << i;
    EXPECT_EQ(a.r_world_cam, b.r_world_cam);
  }
  EXPECT_GT(slices, 30u);  // it really was sliced
  EXPECT_EQ(whole.vo.counters().units, sliced.vo.counters().units);
}

TEST(VisualOdometry, BadInputIsRejectedAndCountedWithoutAPose) {
  const test::Scene scene;
  Engine e(scene.cam);
  const auto& frames = drive();
  const StereoCamera& cam = scene.cam;
  std::int64_t stamp = 100000000;
  ASSERT_TRUE(e.vo.process(view(frames[0].left, cam), view(frames[0].right, cam), stamp).pose_valid());
  std::vector<std::uint8_t> black(frames[0].left.size(), 0), white(frames[0].left.size(), 255),
      flat(frames[0].left.size(), 128);
  struct Case {
    ConstImageU8 l, r;
    std::int64_t stamp;
    Reject why;
  };
  const ConstImageU8 small(frames[1].left.data(), cam.width - 2, cam.height, cam.width, 1);
  const Case cases[] = {
      {view(black, cam), view(frames[1].right, cam), stamp + 1, Reject::Black},
      {view(white, cam), view(white, cam), stamp + 2, Reject::Saturated},
      {view(frames[1].left, cam), view(flat, cam), stamp + 3, Reject::NoTexture},
      {view(frames[1].left, cam), ConstImageU8(), stamp + 4, Reject::MissingRight},
      {small, view(frames[1].right, cam), stamp + 5, Reject::SizeMismatch},
      {view(frames[1].left, cam), view(frames[1].right, cam), stamp - 1, Reject::OutOfOrder},
      {view(frames[0].left, cam), view(frames[0].right, cam), stamp + 6, Reject::Repeated},
  };
  for (const Case& c : cases) {
    const VoOutput& o = e.vo.process(c.l, c.r, c.stamp);
    EXPECT_EQ(o.status, FrameStatus::Rejected) << to_string(c.why);
    EXPECT_EQ(o.reject, c.why) << "got " << to_string(o.reject);
    EXPECT_FALSE(o.pose_valid());
  }
  EXPECT_EQ(e.vo.counters().rejected, 7u);
  EXPECT_EQ(e.vo.counters().poses, 1u);
  // The state survived: the next good frame is tracked from the last good one.
  const VoOutput& o = e.vo.process(view(frames[1].left, cam), view(frames[1].right, cam), stamp + 10);
  EXPECT_EQ(o.status, FrameStatus::Ok) << to_string(o.verdict);
  EXPECT_LT((frames[0].r * o.t_world_cam - frames[1].t).norm(), 0.01);
}

TEST(VisualOdometry, UnrelatedFramesFailWithAVerdictNotAPose) {
  const test::Scene scene;
  Engine e(scene.cam);
  const StereoCamera& cam = scene.cam;
  // Random noise pairs (fixed seed): stereo finds nothing consistent, motion cannot be estimated.
  std::uint64_t s = 12345;
  std::vector<std::uint8_t> l(static_cast<std::size_t>(cam.width) * cam.height), r(l.size());
  std::uint64_t valid_after_first = 0;
  for (int i = 0; i < 12; ++i) {
    for (std::size_t k = 0; k < l.size(); ++k) {
      s ^= s << 13;
      s ^= s >> 7;
      s ^= s << 17;
      l[k] = static_cast<std::uint8_t>(s);
      r[k] = static_cast<std::uint8_t>(s >> 8);
    }
    const VoOutput& o = e.vo.process(view(l, cam), view(r, cam), (i + 1) * 100000000LL);
    EXPECT_NE(o.status, FrameStatus::Rejected);
    if (i > 0 && o.status == FrameStatus::Ok) ++valid_after_first;
  }
  EXPECT_EQ(valid_after_first, 0u);
  EXPECT_GE(e.vo.counters().failures, 11u);
}

TEST(VisualOdometry, RefusesABadConfiguration) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(64u << 10));
  VisualOdometry vo;
  VoConfig cfg;  // no camera
  EXPECT_EQ(vo.init(arena, cfg), Status::InvalidArgument);
  cfg.camera = test::Scene().cam;
  EXPECT_EQ(vo.init(arena, cfg), Status::CapacityExceeded);  // 64 KiB is too little
}

// A wide, short camera (the Aravis test's 2056x120 calibration) gets fewer pyramid levels, not a
// refusal that would be reported as an arena shortage.
TEST(VisualOdometry, WideShortImageGetsFewerPyramidLevels) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(16u << 20));
  VisualOdometry vo;
  VoConfig cfg;
  cfg.camera = test::Scene().cam;
  cfg.camera.width = 2056;
  cfg.camera.height = 120;
  EXPECT_EQ(vo.init(arena, cfg), Status::Ok);
}

}  // namespace
}  // namespace slipnav::vo
