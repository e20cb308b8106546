// Instruction-count probe for the perception timing tests (run by tests/timing/callgrind-budget.sh
// under valgrind --tool=callgrind --instr-atstart=no). Sets up the map, ring and index on the
// synthetic panorama, warms up, then brackets exactly one budgeted cycle of one kind:
//   insert     map.insert of one frame of 2025 points (a 6 x 6 m patch of ground, 9 per cell)
//   slopes     one map.update_slopes cycle with a 300-cell budget
//   project    one index.process cycle projecting cells of a new image (budget 2000 units = 500 cells)
//   classify   one index.process cycle of the region query (budget 20000 px of patches)
// The per-cycle budgets used here are the ones to give the 5 Hz perception members.
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstring>

#include "components/framework/Topology.hpp"
#include "components/patch_index/MapCellIndex.hpp"
#include "components/patch_index/test/MeanIntensityClassifier.hpp"
#include "components/patch_index/test/SyntheticPanorama.hpp"

int main(int argc, char** argv) {
  using namespace slipnav;
  const char* mode = argc > 1 ? argv[1] : "classify";
  constexpr std::int32_t kW = 320, kH = 240;
  SimClock clock(0);
  EventLog events;
  TelemetryTable telemetry;
  Topology topology(clock, events, telemetry);
  ElevationMap map;
  ImageRingConfig rc;
  rc.slots = 16;
  rc.max_width = kW;
  rc.max_height = kH;
  rc.max_channels = 1;
  ImageRing ring(rc);
  MeanIntensityClassifier classifier;
  if (!classifier.add_class("smooth", 185, 6) || !classifier.add_class("rough", 85, 30)) return 1;
  // The cut is what this probe measures (with a trivial classifier): no per-patch k-NN units, and
  // the patch cap of the original budget (64 px).
  MapCellIndexConfig index_config;
  index_config.patch_fixed_cost_units = 0;
  index_config.patch_max_px = 64;
  MapCellIndex index(map, ring, classifier, index_config);
  if (!ok(topology.add(map)) || !ok(topology.add(ring)) || !ok(topology.add(index))) return 1;
  if (!ok(topology.init_all(8u << 20))) return 1;
  const bool map_only = std::strcmp(mode, "insert") == 0 || std::strcmp(mode, "slopes") == 0;
  const auto frames = synth::panorama(map_only ? 0 : 9, kW, kH, 70.0 * synth::kPi / 180.0);  // slow under valgrind
  const auto ground = synth::plane_points(0, 0, 6.0, 3);
  const auto frame_points = synth::plane_points(2.0, 0.0, 3.0, 3);
  for (const auto& f : frames) {
    if (!ok(ring.write(ConstImageU8(f.pixels.data(), kW, kH, kW, 1), f.meta))) return 1;
  }
  if (!ok(map.insert(ground.data(), ground.size(), Eigen::Vector3d(0, 0, 1.5)))) return 1;
  WorkBudget unlimited(0);
  (void)map.update_slopes(unlimited);
  ImageHandle h;
  while (ring.poll(h)) {
    if (!ok(index.add_view(h))) return 1;
  }
  unsigned long long units = 0;
  if (std::strcmp(mode, "insert") == 0) {
    (void)map.insert(frame_points.data(), frame_points.size(), Eigen::Vector3d(0, 0, 1.5));  // warm-up
    CALLGRIND_ZERO_STATS;
    CALLGRIND_START_INSTRUMENTATION;
    const Status s = map.insert(frame_points.data(), frame_points.size(), Eigen::Vector3d(0, 0, 1.5));
    CALLGRIND_STOP_INSTRUMENTATION;
    CALLGRIND_DUMP_STATS_AT("one-cycle");
    units = frame_points.size();
    if (!ok(s)) return 1;
  } else if (std::strcmp(mode, "slopes") == 0) {
    (void)map.insert(ground.data(), ground.size(), Eigen::Vector3d(0, 0, 1.5));  // all 900 dirty
    WorkBudget warm(300);
    (void)map.update_slopes(warm);
    WorkBudget budget(300);
    CALLGRIND_ZERO_STATS;
    CALLGRIND_START_INSTRUMENTATION;
    (void)map.update_slopes(budget);
    CALLGRIND_STOP_INSTRUMENTATION;
    CALLGRIND_DUMP_STATS_AT("one-cycle");
    units = budget.used();
  } else if (std::strcmp(mode, "project") == 0) {
    // 42 units = 504 cells at project_cells_per_unit 12 (the budget below: ~260 instructions a cell
    // here, where every cell has a height and is recorded).
    WorkBudget warm(42);
    (void)index.process(warm);
    WorkBudget budget(42);
    CALLGRIND_ZERO_STATS;
    CALLGRIND_START_INSTRUMENTATION;
    (void)index.process(budget);
    CALLGRIND_STOP_INSTRUMENTATION;
    CALLGRIND_DUMP_STATS_AT("one-cycle");
    units = budget.used();
  } else {
    (void)index.process(unlimited);  // all projections done
    index.query_region(-6, -6, 6, 6);
    WorkBudget warm(20000);
    (void)index.process(warm);
    WorkBudget budget(20000);
    CALLGRIND_ZERO_STATS;
    CALLGRIND_START_INSTRUMENTATION;
    (void)index.process(budget);
    CALLGRIND_STOP_INSTRUMENTATION;
    CALLGRIND_DUMP_STATS_AT("one-cycle");
    units = budget.used();
  }
  std::printf("mode=%s units=%llu patches=%llu slopes=%llu\n", mode, units,
              static_cast<unsigned long long>(index.patches_classified()),
              static_cast<unsigned long long>(map.slopes_computed()));
  return 0;
}
