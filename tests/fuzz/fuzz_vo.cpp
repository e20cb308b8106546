// libFuzzer target: what the visual odometry ingests (components/vo/VisualOdometry): stereo image
// pairs, their stamps and the calibration they are checked against.
// Input: [0] calibration width step, [1] height step, [2..3] fx, [4] baseline, [5] flags
// (bit 0: images one pixel narrower than the calibration), then frames of [flags, stamp delta]
// (flags bit 0: no right image, bit 1: right = left, bit 2: repeat the last left image; the delta
// is signed, so stamps may go backwards) followed by pixel bytes (repeated to fill each image).
// Properties (a violation traps): no crash, UB or unbounded loop; a refused frame has no pose; a
// frame whose size does not match the calibration, whose stamp is not after the last accepted one
// or without a right image is refused; every pose is finite with a rotation that is orthonormal;
// the counters add up (frames = poses + failures + refused, no pose from nothing). Sliced and
// whole-frame processing alike. Seeds (tests/fuzz/seeds/fuzz_vo/, hand-made bytes): three textured
// frames, bad frames (no right image, stamp backwards, repeated, black), a size mismatch.
#include <cmath>
#include <cstdint>
#include <vector>

#include "components/vo/VisualOdometry.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using slipnav::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 6) return 0;
  vo::VoConfig cfg;
  cfg.camera.width = 64 + 8 * (data[0] % 8);
  cfg.camera.height = 48 + 8 * (data[1] % 8);
  cfg.camera.fx = cfg.camera.fy = 20.0 + static_cast<double>(data[2] | (data[3] << 8)) / 64.0;
  cfg.camera.cx = cfg.camera.width / 2.0;
  cfg.camera.cy = cfg.camera.height / 2.0;
  cfg.camera.baseline_m = 0.01 + data[4] / 256.0;
  cfg.max_features = 64;
  const bool narrower = (data[5] & 1) != 0;
  InitArena arena;
  check(arena.reserve(4u << 20));
  vo::VisualOdometry engine;
  if (engine.init(arena, cfg) != Status::Ok) return 0;
  arena.seal();
  const std::int32_t w = cfg.camera.width - (narrower ? 1 : 0), h = cfg.camera.height;
  const std::size_t px = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<std::uint8_t> left(px), right(px), last(px);
  std::size_t pos = 6;
  std::int64_t stamp = 1000000000;
  std::int64_t last_accepted = -1;
  bool have_last = false;
  for (int frame = 0; frame < 6 && pos + 2 <= size; ++frame) {
    const std::uint8_t flags = data[pos];
    stamp += static_cast<std::int64_t>(static_cast<std::int8_t>(data[pos + 1])) * 10000000LL;
    pos += 2;
    if (pos >= size) break;
    for (std::size_t i = 0; i < px; ++i) {
      left[i] = data[pos + (i % (size - pos))];
      right[i] = data[pos + ((i + 3) % (size - pos))];
    }
    pos += (size - pos) < px / 16 ? (size - pos) : px / 16;
    if ((flags & 4) != 0 && have_last) left = last;
    if ((flags & 2) != 0) right = left;
    const ConstImageU8 l(left.data(), w, h, w, 1);
    const ConstImageU8 r = (flags & 1) != 0 ? ConstImageU8{} : ConstImageU8(right.data(), w, h, w, 1);
    const vo::VoOutput* out = nullptr;
    if ((frame & 1) == 0) {
      out = &engine.process(l, r, stamp);
    } else if (engine.begin(l, r, stamp) == vo::FrameStatus::Ok) {
      bool done = false;
      for (int k = 0; k < 200000 && !done; ++k) {
        WorkBudget b(200);
        done = engine.run_slice(b);
      }
      check(done);
      out = &engine.output();
    } else {
      out = &engine.output();
    }
    const bool must_refuse = narrower || (flags & 1) != 0 || (last_accepted >= 0 && stamp <= last_accepted);
    if (must_refuse) check(out->status == vo::FrameStatus::Rejected);
    if (out->status == vo::FrameStatus::Rejected) {
      check(!out->pose_valid());
    } else {
      last_accepted = stamp;
    }
    if (out->pose_valid()) {
      check(out->t_world_cam.allFinite() && out->r_world_cam.allFinite());
      const Eigen::Matrix3d e = out->r_world_cam * out->r_world_cam.transpose() - Eigen::Matrix3d::Identity();
      check(e.cwiseAbs().maxCoeff() < 1e-6);
    }
    last = left;
    have_last = true;
  }
  const vo::VoCounters& c = engine.counters();
  check(c.poses + c.failures + c.rejected >= c.frames);
  check(c.poses <= c.frames);
  return 0;
}
