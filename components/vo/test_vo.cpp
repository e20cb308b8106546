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

// A drive forward with turns: step_m a frame, yaw_deg[i] turned after frame i (about the vertical,
// the world's y axis), the camera pitched down 25 degrees like the rover's mast cameras.
std::vector<Frame> make_drive(const test::Scene& scene, const std::vector<double>& yaw_deg, double step_m) {
  const int frames = static_cast<int>(yaw_deg.size());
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
    yaw += yaw_deg[static_cast<std::size_t>(i)] * M_PI / 180.0;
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
  static const std::vector<Frame> frames = make_drive(scene, std::vector<double>(16, 1.0), 0.15);
  return frames;
}

// Poses of a whole drive: every frame after the first must be tracked (no failure); returns the
// end point error (m) and the heading error (deg) against the truth.
void run_drive(const test::Scene& scene, const std::vector<Frame>& frames, double* err_m, double* rot_deg,
               std::uint64_t* failures, std::uint64_t* coarse) {
  Engine e(scene.cam);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const VoOutput& o = e.vo.process(view(frames[i].left, scene.cam), view(frames[i].right, scene.cam),
                                     static_cast<std::int64_t>(i + 1) * 100000000);
    EXPECT_TRUE(o.pose_valid()) << "frame " << i << " verdict " << to_string(o.verdict) << " tracked " << o.tracked;
  }
  const VoOutput& o = e.vo.output();
  const Eigen::Vector3d end = frames[0].r * o.t_world_cam + frames[0].t;
  const Eigen::Matrix3d end_r = frames[0].r * o.r_world_cam;
  *err_m = (end - frames.back().t).norm();
  *rot_deg = Eigen::AngleAxisd(end_r.transpose() * frames.back().r).angle() * 180.0 / M_PI;
  *failures = e.vo.counters().failures;
  *coarse = e.vo.counters().coarse_searches;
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

// A sudden fast turn, as on the simulated mars-yard (11-19 degrees in one frame, then reversed):
// 16 degrees is ~70 px at this camera, beyond the pyramid's reach from the constant-velocity
// prediction (which is zero going in and the wrong way coming out); the coarse shift search
// recovers the tracks instead of failing and breaking the segment.
TEST(VisualOdometry, TracksThroughSuddenFastTurnsBothWays) {
  const test::Scene scene;
  std::vector<double> yaw(14, 0.0);
  yaw[3] = 16.0;  // as turn_drive()
  yaw[7] = -16.0;
  yaw[8] = -12.0;
  const std::vector<Frame> frames = make_drive(scene, yaw, 0.15);
  double err = 0, rot = 0;
  std::uint64_t failures = 0, coarse = 0;
  run_drive(scene, frames, &err, &rot, &failures, &coarse);
  const double dist = 0.15 * static_cast<double>(frames.size() - 1);
  EXPECT_EQ(failures, 0u);
  EXPECT_GE(coarse, 2u);  // the turns needed the search (the straight frames did not)
  // Measured 2.4 % (4.7 cm over 1.95 m: the turn frames cost ~1.5 cm, the gentle drive's rate is
  // ~1 %), heading 0.1 deg; without the search 3 frames fail and the heading is 12 deg off.
  EXPECT_LT(err, 0.03 * dist);
  EXPECT_LT(rot, 0.3);
}

// A drive with the sudden turn of TracksThroughSuddenFastTurnsBothWays after frame 3.
std::vector<Frame> turn_drive(const test::Scene& scene, int frames) {
  std::vector<double> yaw(static_cast<std::size_t>(frames), 0.0);
  yaw[3] = 16.0;
  return make_drive(scene, yaw, 0.15);
}

// Sliced and whole frames agree bit for bit, on a gentle drive and through the coarse shift search
// and re-tracking of a sudden turn.
TEST(VisualOdometry, SlicedUnderASmallBudgetGivesBitIdenticalPoses) {
  const test::Scene scene;
  const std::vector<Frame> turn = turn_drive(scene, 6);
  for (const std::vector<Frame>* drive_frames : {&drive(), &turn}) {
    Engine whole(scene.cam), sliced(scene.cam);
    const auto& frames = *drive_frames;
    std::uint64_t slices = 0, charged = 0;
    for (std::size_t i = 0; i < 6; ++i) {
      const std::int64_t stamp = static_cast<std::int64_t>(i + 1) * 100000000;
      const VoOutput& a = whole.vo.process(view(frames[i].left, scene.cam), view(frames[i].right, scene.cam), stamp);
      ASSERT_EQ(sliced.vo.begin(view(frames[i].left, scene.cam), view(frames[i].right, scene.cam), stamp),
                FrameStatus::Ok);
      bool done = false;
      for (int k = 0; k < 100000 && !done; ++k, ++slices) {
        WorkBudget budget(300);
        done = sliced.vo.run_slice(budget);
        charged += budget.used();  // may overdraw: work known only afterwards is charged in full
      }
      ASSERT_TRUE(done);
      const VoOutput& b = sliced.vo.output();
      EXPECT_EQ(a.status, b.status);
      EXPECT_EQ(a.t_world_cam, b.t_world_cam) << "frame " << i;
      EXPECT_EQ(a.r_world_cam, b.r_world_cam);
    }
    EXPECT_GT(slices, 30u);  // it really was sliced
    EXPECT_EQ(whole.vo.counters().units, sliced.vo.counters().units);
    EXPECT_EQ(charged, sliced.vo.counters().units);  // every unit counted went to the budget: none hidden
    EXPECT_EQ(whole.vo.counters().coarse_searches, sliced.vo.counters().coarse_searches);
    if (drive_frames == &turn) {
      EXPECT_EQ(sliced.vo.counters().coarse_searches, 1u);
      EXPECT_EQ(sliced.vo.counters().failures, 0u);
    }
  }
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

// The whole image's shift between two views of one texture, to a pixel, both ways; images of
// different sizes are refused.
TEST(CoarseShift, FindsAKnownShiftOfATexture) {
  const std::int32_t w = 80, h = 60;
  std::vector<std::uint8_t> a(static_cast<std::size_t>(w * h)), b(a.size());
  const int dx = -22, dy = 9;  // b(x + dx, y + dy) = a(x, y)
  for (std::int32_t y = 0; y < h; ++y) {
    for (std::int32_t x = 0; x < w; ++x) {
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      a[i] = static_cast<std::uint8_t>(test::texture(x / 40.0, y / 40.0, 5));
      b[i] =
          static_cast<std::uint8_t>(test::texture((x - dx) / 40.0, (y - dy) / 40.0, 5));
    }
  }
  InitArena arena;
  ASSERT_TRUE(arena.reserve(64u << 10));
  CoarseShift coarse;
  ASSERT_TRUE(coarse.init(arena, w, h, CoarseShiftConfig{}));
  const ConstImageU8 ia(a.data(), w, h, w, 1), ib(b.data(), w, h, w, 1);
  float sx = 0, sy = 0;
  ASSERT_TRUE(coarse.estimate(ia, ib, &sx, &sy));
  EXPECT_NEAR(sx, dx, 1.0);
  EXPECT_NEAR(sy, dy, 1.0);
  ASSERT_TRUE(coarse.estimate(ib, ia, &sx, &sy));
  EXPECT_NEAR(sx, -dx, 1.0);
  EXPECT_NEAR(sy, -dy, 1.0);
  const ConstImageU8 small(a.data(), w - 2, h, w, 1);
  EXPECT_FALSE(coarse.estimate(ia, small, &sx, &sy));
}

// The normal pass (strong) and the relaxed pass (weak) of a 32 px / 4-a-cell detector over a
// grey image.
void strong_and_relaxed_corners(const std::vector<std::uint8_t>& px, std::int32_t w, std::int32_t h,
                                std::vector<Corner>& strong, std::int32_t& n_strong, std::vector<Corner>& weak,
                                std::int32_t& n_weak) {
  InitArena arena;
  ASSERT_TRUE(arena.reserve(4u << 20));
  CornerConfig cfg;
  cfg.cell_px = 32;
  cfg.per_cell = 4;
  CornerDetector det;
  ASSERT_TRUE(det.init(arena, w, h, cfg));
  const ConstImageU8 im(px.data(), w, h, w, 1);
  strong.assign(400, Corner{});
  weak.assign(400, Corner{});
  ASSERT_TRUE(det.begin(im));
  while (!det.run_rows(16)) {
  }
  n_strong = det.select(strong.data(), 400);
  n_weak = det.select(weak.data(), 400, true);
}

// A low-contrast texture (like the simulator's sand): corners at the relaxed floor where the
// normal one finds few; the relaxed pass adds only corners the first did not take, within the
// cells' limits.
TEST(CornerDetector, RelaxedPassAddsWeakCornersOnly) {
  const std::int32_t w = 320, h = 240;
  const double kContrast = 0.35;  // grey levels 128 +- 33: measured 10 corners strong, 98 more relaxed
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w * h));
  for (std::int32_t y = 0; y < h; ++y) {
    for (std::int32_t x = 0; x < w; ++x) {
      const double t = test::texture(x / 60.0, y / 60.0, 7);  // 30..220
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      px[i] = static_cast<std::uint8_t>(std::lround(128.0 + (t - 125.0) * kContrast));
    }
  }
  std::vector<Corner> strong, weak;
  std::int32_t n_strong = 0, n_weak = 0;
  ASSERT_NO_FATAL_FAILURE(strong_and_relaxed_corners(px, w, h, strong, n_strong, weak, n_weak));
  EXPECT_LT(n_strong, 20);
  EXPECT_GT(n_weak, 40);
  EXPECT_LE(n_strong + n_weak, 4 * 10 * 8);  // per_cell x cells
  for (std::int32_t i = 0; i < n_weak; ++i) {
    for (std::int32_t j = 0; j < n_strong; ++j) {
      ASSERT_FALSE(weak[static_cast<std::size_t>(i)].x == strong[static_cast<std::size_t>(j)].x &&
                   weak[static_cast<std::size_t>(i)].y == strong[static_cast<std::size_t>(j)].y);
    }
  }
}

// The same low-contrast ground with a few high-contrast "rocks" in one corner (as on the horizon
// of mars-yard 12): 1 % of the rocks' best score lies far above the ground's texture, so the
// relaxed pass must take the ground's corners by the noise floor alone, not by the image's best.
TEST(CornerDetector, RelaxedPassIsNotCappedByAFewStrongCorners) {
  const std::int32_t w = 320, h = 240;
  const double kContrast = 0.35;
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w * h));
  for (std::int32_t y = 0; y < h; ++y) {
    for (std::int32_t x = 0; x < w; ++x) {
      const double t = test::texture(x / 60.0, y / 60.0, 7);
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      px[i] = static_cast<std::uint8_t>(std::lround(128.0 + (t - 125.0) * kContrast));
      // Rocks: a black and white checkerboard of 6 px squares in the top right 48x24 px.
      if (x >= w - 56 && x < w - 8 && y >= 8 && y < 32) px[i] = ((x / 6 + y / 6) % 2 == 0) ? 10 : 245;
    }
  }
  std::vector<Corner> strong, weak;
  std::int32_t n_strong = 0, n_weak = 0;
  ASSERT_NO_FATAL_FAILURE(strong_and_relaxed_corners(px, w, h, strong, n_strong, weak, n_weak));
  std::int32_t strong_on_ground = 0, weak_on_ground = 0;
  for (std::int32_t i = 0; i < n_strong; ++i) strong_on_ground += strong[static_cast<std::size_t>(i)].y >= 40 ? 1 : 0;
  for (std::int32_t i = 0; i < n_weak; ++i) weak_on_ground += weak[static_cast<std::size_t>(i)].y >= 40 ? 1 : 0;
  EXPECT_LT(strong_on_ground, 5);  // 1 % of the rocks' best: the ground's corners are not strong
  EXPECT_GT(weak_on_ground, 40);   // the relaxed floor finds them all the same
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
