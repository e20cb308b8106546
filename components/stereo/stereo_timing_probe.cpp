// Instruction-count probe for the stereo timing test (label timing). Builds the rover's default
// stereo job (320x240, 48 disparities, rectification from a calibration, reprojection stride 2),
// runs one frame to warm up, starts a second and brackets exactly one scheduler-sized slice with
// callgrind client requests:
//   stereo_timing_probe match      one 54-unit slice in the matching stage (18 rows of 320 x 48)
//   stereo_timing_probe rectify    one 54-unit slice in the rectification stage (54 row pairs)
// A frame is 240 + 240*3 + 120 = 1080 units: 20 such slices, one per 100 Hz tick, is 5 Hz.
#include <valgrind/callgrind.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "components/stereo/StereoPipeline.hpp"
#include "components/stereo/test/StereoTestScene.hpp"

int main(int argc, char** argv) {
  using namespace slipnav;
  const bool rectify = argc > 1 && std::strcmp(argv[1], "rectify") == 0;
  StereoCalibration cal;
  const double k[9] = {280, 0, 161, 0, 282, 121, 0, 0, 1};
  for (int i = 0; i < 9; ++i) cal.k1[i] = cal.k2[i] = k[i];
  cal.d1[0] = -0.1;
  cal.d2[0] = -0.08;
  cal.t[0] = -0.15;
  cal.image_width = 320;
  cal.image_height = 240;
  StereoPipelineConfig config;
  config.num_disparities = 48;
  config.reproject.capacity = 20000;
  InitArena arena;
  if (!arena.reserve(StereoPipeline::arena_bytes(config, 320, 240))) return 1;
  StereoPipeline job;
  if (!ok(job.init(arena, config, &cal))) return 1;
  arena.seal();
  const test::SyntheticPair p = test::make_pair(320, 240, 12, 30, 90);
  const ConstImageU8 l(p.left.data(), 320, 240, 320, 1), r(p.right.data(), 320, 240, 320, 1);
  const double g[3] = {0, 0, -1};
  if (!ok(job.process(l, r, g))) return 1;  // warm up
  if (!ok(job.begin(l, r, g))) return 1;
  if (!rectify) {
    while (job.stage() != StereoPipeline::Stage::Match) {
      WorkBudget b(1);
      (void)job.run_slice(b);
    }
    WorkBudget pre(60);  // a few matched rows first, so the bracket is mid-frame
    (void)job.run_slice(pre);
  }
  WorkBudget budget(54);
  CALLGRIND_ZERO_STATS;
  CALLGRIND_START_INSTRUMENTATION;
  const bool done = job.run_slice(budget);
  CALLGRIND_STOP_INSTRUMENTATION;
  CALLGRIND_DUMP_STATS_AT("one-cycle");
  std::printf("mode=%s units=%u done=%d matched_rows=%d\n", rectify ? "rectify" : "match", budget.used(),
              done ? 1 : 0, job.matcher().rows_done());
  return budget.used() > 0 ? 0 : 1;
}
