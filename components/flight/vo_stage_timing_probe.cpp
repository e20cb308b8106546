// Instruction-count probe for the VO member's timing tests (label timing): the VoStage on the
// ray-cast test scene (320x240 grey, 0.15 m a frame). Two frames warm up; then
//   cycle [N]: the member's run N (default 2, the most expensive) of a tracked frame (2400 units,
//          the FlightConfig budget): what one 50 Hz-vo tick really costs, against what it is
//          charged (2400 x 1.7 us);
//   frame: every run of one tracked frame, from offer() to the posed pair.
// Prints the runs and units the frame took (cost-model check: units x 1.4 k instructions).
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "components/flight/FlightSystem.hpp"
#include "components/flight/PoseSource.hpp"
#include "components/flight/VoStage.hpp"
#include "components/framework/Topology.hpp"
#include "components/vo/test/VoTestScene.hpp"

namespace {

struct Sink final : slipnav::PosedPairSink {
  int pairs = 0;
  slipnav::Status on_posed_pair(const slipnav::Pose3&, const slipnav::ConstImageU8&,
                                const slipnav::ConstImageU8&) override {
    ++pairs;
    return slipnav::Status::Ok;
  }
};

}  // namespace

int main(int argc, char** argv) {
  using namespace slipnav;
  const bool cycle_mode = argc > 1 && std::strcmp(argv[1], "cycle") == 0;
  const vo::test::Scene scene;
  std::vector<std::uint8_t> l[3], r[3];
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(-0.44, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    scene.render(rot, Eigen::Vector3d(0, 0, 0.15 * i), false, &l[i]);
    scene.render(rot, Eigen::Vector3d(0, 0, 0.15 * i), true, &r[i]);
  }
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  Topic<WheelState> wheels;
  Topic<ImuSample> imu;
  PoseSource poses;
  Sink sink;
  VoStageConfig c;
  c.vo.camera = scene.cam;
  c.channels = 1;
  VoStage stage(wheels, imu, c);
  stage.connect(poses, sink);
  if (topology.add(poses) != Status::Ok || topology.add(stage) != Status::Ok || topology.init_all(32u << 20) != Status::Ok) {
    return 1;
  }
  const FlightConfig fc;  // the flown budget
  std::int64_t now = 0;
  int runs = 0;
  auto run = [&](bool count) {
    WheelState w;
    w.stamp_ns = now;
    wheels.publish(w, now);
    WorkBudget budget(fc.vo.work_units);
    CycleContext ctx;
    ctx.now_ns = now;
    ctx.budget = &budget;
    if (count) {
      CALLGRIND_ZERO_STATS;
      CALLGRIND_START_INSTRUMENTATION;
    }
    stage.step(ctx);
    if (count) CALLGRIND_STOP_INSTRUMENTATION;
    now += 20000000;
    ++runs;
  };
  for (int i = 0; i < 2; ++i) {
    stage.offer(now, ConstImageU8(l[i].data(), scene.cam.width, scene.cam.height, scene.cam.width, 1),
                ConstImageU8(r[i].data(), scene.cam.width, scene.cam.height, scene.cam.width, 1));
    for (int k = 0; k < 200 && sink.pairs < i + 1; ++k) run(false);
  }
  const std::uint64_t units0 = stage.engine().counters().units;
  runs = 0;
  stage.offer(now, ConstImageU8(l[2].data(), scene.cam.width, scene.cam.height, scene.cam.width, 1),
              ConstImageU8(r[2].data(), scene.cam.width, scene.cam.height, scene.cam.width, 1));
  if (!cycle_mode) {
    CALLGRIND_ZERO_STATS;
    CALLGRIND_START_INSTRUMENTATION;
  }
  const int counted = argc > 2 ? std::atoi(argv[2]) : 2;  // run 2: the most expensive one
  for (int k = 0; k < 200 && sink.pairs < 3; ++k) run(cycle_mode && k == counted);
  if (!cycle_mode) CALLGRIND_STOP_INSTRUMENTATION;
  CALLGRIND_DUMP_STATS_AT("one-cycle");
  std::printf("runs %d units %llu vo poses %llu\n", runs,
              static_cast<unsigned long long>(stage.engine().counters().units - units0),
              static_cast<unsigned long long>(stage.poses_vo()));
  return sink.pairs == 3 && stage.poses_vo() == 3 && runs > 4 ? 0 : 1;
}
