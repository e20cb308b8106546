// MapCellIndex on a synthetic 9-image panorama of a flat, two-terrain ground plane: observations,
// lazy classification, the pixel savings against whole-image classification, caching, re-looks
// from better views, stale views, obstacle skipping, slicing and map scrolling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "components/map/test/TestHarness.hpp"
#include "components/patch_index/MapCellIndex.hpp"
#include "components/patch_index/test/MeanIntensityClassifier.hpp"
#include "components/patch_index/test/SyntheticPanorama.hpp"
#include "platform/alloc/CountingAllocator.hpp"

namespace slipnav {
namespace {

constexpr std::int32_t kW = 320, kH = 240;
const double kHfov = 70.0 * synth::kPi / 180.0;

void add_terrain_classes(MeanIntensityClassifier& c) {
  ASSERT_TRUE(c.add_class("smooth", 185.0f, 6.0f));
  ASSERT_TRUE(c.add_class("rough", 85.0f, 30.0f));
}

struct Rig {
  explicit Rig(const MapCellIndexConfig& icfg = MapCellIndexConfig{}, std::uint16_t slots = 16)
      : Rig(nullptr, icfg, slots) {}
  // The index over another classifier (a wrapper of the test's own) instead of the rig's.
  explicit Rig(PatchClassifier& external) : Rig(&external, MapCellIndexConfig{}, 16) {}
  Rig(PatchClassifier* external, const MapCellIndexConfig& icfg, std::uint16_t slots)
      : ring(ring_config(slots)), index(map, ring, external != nullptr ? *external : classifier, icfg) {
    add_terrain_classes(classifier);
    EXPECT_EQ(h.init(map), Status::Ok);
    EXPECT_EQ(h.init(ring), Status::Ok);
    EXPECT_EQ(h.init(index), Status::Ok);
    h.seal();
  }
  static ImageRingConfig ring_config(std::uint16_t slots) {
    ImageRingConfig c;
    c.slots = slots;
    c.max_width = kW;
    c.max_height = kH;
    c.max_channels = 1;
    return c;
  }
  void ground(double cx = 0, double cy = 0) {
    const auto pts = synth::plane_points(cx, cy, 6.0, 3);
    ASSERT_EQ(map.insert(pts.data(), pts.size(), Eigen::Vector3d(cx, cy, 1.5)), Status::Ok);
    WorkBudget unlimited(0);
    ASSERT_TRUE(map.update_slopes(unlimited));
  }
  ImageHandle publish(const synth::PanoramaFrame& f) {
    ImageHandle out;
    EXPECT_EQ(ring.write(ConstImageU8(f.pixels.data(), kW, kH, kW, 1), f.meta, &out), Status::Ok);
    return out;
  }
  void publish_and_index(const std::vector<synth::PanoramaFrame>& frames) {
    for (const auto& f : frames) (void)publish(f);
    ImageHandle hdl;
    while (ring.poll(hdl)) EXPECT_EQ(index.add_view(hdl), Status::Ok);
    WorkBudget unlimited(0);
    EXPECT_TRUE(index.process(unlimited));
  }
  testing_support::InitHarness h{1 << 23};
  ElevationMap map;
  ImageRing ring;
  MeanIntensityClassifier classifier;
  MapCellIndex index;
};

const std::vector<synth::PanoramaFrame>& nine() {
  static const auto frames = synth::panorama(9, kW, kH, kHfov);
  return frames;
}

TEST(MapCellIndex, PanoramaCellsAreClassifiedFromAFractionOfThePixels) {
  Rig r;
  r.ground();
  r.publish_and_index(nine());
  EXPECT_EQ(r.index.images_received(), 9u);
  EXPECT_EQ(r.index.cells_projected(), 9u * 900u);
  EXPECT_EQ(r.index.patches_classified(), 0u);  // nothing classified until asked
  int observed = 0;
  for (std::int32_t i = 0; i < r.map.cell_count(); ++i) observed += r.index.observation_count(i) > 0;
  EXPECT_GT(observed, 850);  // all but the cells under the mast

  r.index.query_region(-6, -6, 6, 6);
  WorkBudget unlimited(0);
  EXPECT_TRUE(r.index.process(unlimited));
  EXPECT_EQ(r.index.cells_classified(), static_cast<std::uint64_t>(observed));
  EXPECT_EQ(r.index.patches_classified(), static_cast<std::uint64_t>(observed));
  // Correct terrain for the cells not straddling the boundary.
  int right = 0, scored = 0;
  for (std::int32_t i = 0; i < r.map.cell_count(); ++i) {
    const CellTerrain t = r.index.cached(i);
    if (t.state != CellTerrainState::Classified) continue;
    double cx, cy;
    r.map.cell_centre(i, cx, cy);
    const int truth = synth::terrain_at(cx, cy);
    bool mixed = false;
    for (double dx : {-0.2, 0.2}) {
      for (double dy : {-0.2, 0.2}) mixed |= synth::terrain_at(cx + dx, cy + dy) != truth;
    }
    if (mixed) continue;
    ++scored;
    right += t.classes.best == truth;
  }
  EXPECT_GT(scored, 700);
  EXPECT_GE(right, scored * 98 / 100);
  // Pixels: the patch-centred path against classifying all 9 images whole.
  const double whole = 9.0 * kW * kH;
  const double fraction = static_cast<double>(r.index.pixels_classified()) / whole;
  std::printf("patch-centred: %llu px classified of %.0f (%.1f%%), %llu patches, images_processed=%llu, "
              "footprint px=%llu\n",
              static_cast<unsigned long long>(r.index.pixels_classified()), whole, 100 * fraction,
              static_cast<unsigned long long>(r.index.patches_classified()),
              static_cast<unsigned long long>(r.index.images_processed()),
              static_cast<unsigned long long>(r.index.footprint_pixels()));
  // The thesis reports about a third of the images' worth for its panorama; this geometry (mast
  // 1.5 m, 34 deg down, 70 deg lenses, 9 x 40 deg) needs 38%: well below classifying them whole.
  EXPECT_LT(fraction, 0.45);
  EXPECT_GT(fraction, 0.02);
  EXPECT_LE(r.index.images_processed(), 9u);
  EXPECT_GE(r.index.images_processed(), 1u);
  EXPECT_EQ(r.classifier.pixels(), r.index.pixels_classified());
  // Asking again costs nothing: everything is cached and confident.
  const std::uint64_t patches = r.index.patches_classified();
  r.index.query_region(-6, -6, 6, 6);
  EXPECT_TRUE(r.index.process(unlimited));
  EXPECT_EQ(r.index.patches_classified(), patches);
  // Telemetry.
  CycleContext ctx;
  WorkBudget b(0);
  ctx.budget = &b;
  r.index.step(ctx);
  const ChannelId id = r.h.telemetry.find("patch_index.images_received");
  ASSERT_NE(id, kInvalidChannel);
  EXPECT_DOUBLE_EQ(r.h.telemetry.channel(id).value, 9.0);
  const ChannelId px = r.h.telemetry.find("patch_index.images_processed");
  ASSERT_NE(px, kInvalidChannel);
  EXPECT_DOUBLE_EQ(r.h.telemetry.channel(px).value, static_cast<double>(r.index.images_processed()));
}

TEST(MapCellIndex, PicksTheLargestFootprintAndUsesItsRangeBand) {
  Rig r;
  r.ground();
  r.publish_and_index(nine());
  const std::int32_t cell = r.map.index_of(2.2, 0.2);
  ASSERT_GE(r.index.observation_count(cell), 1);
  float best = 0;
  for (std::int32_t k = 0; k < r.index.observation_count(cell); ++k) {
    if (r.index.observations(cell)[k].footprint_px2 > best) best = r.index.observations(cell)[k].footprint_px2;
  }
  WorkBudget unlimited(0);
  CellTerrain t;
  ASSERT_EQ(r.index.query(2.2, 0.2, unlimited, t), Status::Ok);
  EXPECT_FLOAT_EQ(t.footprint_px2, best);
  EXPECT_NEAR(t.range_m, std::sqrt(2.2 * 2.2 + 0.2 * 0.2 + 1.5 * 1.5), 0.05);
  EXPECT_EQ(r.classifier.calls_in_band(range_band(t.range_m)), 1u);
  EXPECT_EQ(t.classes.best, 0);
  EXPECT_EQ(t.looks, 1u);
  // A cell under the mast is not seen by any image.
  EXPECT_EQ(r.index.query(0.2, 0.2, unlimited, t), Status::Empty);
  EXPECT_EQ(t.state, CellTerrainState::NoView);
  EXPECT_EQ(r.index.query(50.0, 0.0, unlimited, t), Status::InvalidArgument);
}

TEST(MapCellIndex, ObstacleCellsAreNeverProcessed) {
  Rig r;
  r.ground();
  // A 0.5 m rock in one cell.
  std::vector<MapPoint> rock;
  rock.reserve(20);
  for (int k = 0; k < 20; ++k) rock.push_back({2.61f + 0.01f * k, 1.01f + 0.005f * k, 0.5f});
  ASSERT_EQ(r.map.insert(rock.data(), rock.size(), Eigen::Vector3d(0, 0, 1.5)), Status::Ok);
  WorkBudget unlimited(0);
  ASSERT_TRUE(r.map.update_slopes(unlimited));
  ASSERT_TRUE(r.map.slope_at(2.7, 1.1, 0).obstacle);
  r.publish_and_index(nine());
  r.index.query_region(1.6, 0.0, 3.6, 2.0);
  EXPECT_TRUE(r.index.process(unlimited));
  EXPECT_GT(r.index.obstacle_skips(), 0u);
  CellTerrain t;
  EXPECT_EQ(r.index.query(2.7, 1.1, unlimited, t), Status::Unsupported);
  EXPECT_EQ(r.index.cached(r.map.index_of(2.7, 1.1)).state, CellTerrainState::Unknown);
  // Outside the region nothing was touched.
  EXPECT_EQ(r.index.cached(r.map.index_of(-3.0, -3.0)).state, CellTerrainState::Unknown);
  EXPECT_LE(r.index.cells_classified(), 25u);
}

TEST(MapCellIndex, LowConfidenceLooksAgainOnlyWhenABetterViewArrives) {
  MapCellIndexConfig cfg;
  cfg.confidence_threshold = 1.5f;  // never confident: re-looks are allowed whenever a view is better
  Rig r(cfg);
  r.ground();
  const PinholeCamera cam = synth::camera(kW, kH, kHfov);
  synth::PanoramaFrame far;
  far.meta.camera = cam;
  far.meta.camera_pose = synth::mast_camera(-2.5, 0.0, 1.5, 0.0, 0.35);
  far.pixels = synth::render(far.meta.camera_pose, cam);
  r.publish_and_index({far});
  WorkBudget unlimited(0);
  CellTerrain t;
  ASSERT_EQ(r.index.query(2.2, -1.0, unlimited, t), Status::Ok);
  const ImageHandle first = t.view;
  const float first_area = t.footprint_px2;
  ASSERT_EQ(r.index.query(2.2, -1.0, unlimited, t), Status::Ok);  // same view: no re-look
  EXPECT_EQ(r.index.relooks(), 0u);
  EXPECT_EQ(t.looks, 1u);
  synth::PanoramaFrame near = far;
  near.meta.camera_pose = synth::mast_camera(0.0, 0.0, 1.5, 0.0, 0.6);
  near.pixels = synth::render(near.meta.camera_pose, cam);
  r.publish_and_index({near});
  ASSERT_EQ(r.index.query(2.2, -1.0, unlimited, t), Status::Ok);
  EXPECT_EQ(r.index.relooks(), 1u);
  EXPECT_NE(t.view, first);
  EXPECT_GT(t.footprint_px2, 1.5f * first_area);
  EXPECT_EQ(t.looks, 2u);
  EXPECT_EQ(r.index.cells_classified(), 1u);
  EXPECT_EQ(r.index.patches_classified(), 2u);
}

// Two views of the cell at (2.2, -1.0): from 2.5 m behind the origin, then from the origin (a
// footprint more than 1.5x larger).
void far_and_near(synth::PanoramaFrame& far, synth::PanoramaFrame& near) {
  const PinholeCamera cam = synth::camera(kW, kH, kHfov);
  far.meta.camera = cam;
  far.meta.camera_pose = synth::mast_camera(-2.5, 0.0, 1.5, 0.0, 0.35);
  far.pixels = synth::render(far.meta.camera_pose, cam);
  near = far;
  near.meta.camera_pose = synth::mast_camera(0.0, 0.0, 1.5, 0.0, 0.6);
  near.pixels = synth::render(near.meta.camera_pose, cam);
}

// A reporting classifier that is always sure (confidence 1) and calls its decisions provisional or
// not (a cascade's early exit or its texton stage); it keeps the cost limits it was told.
class SureClassifier final : public PatchClassifier {
 public:
  SureClassifier(PatchClassifier& inner, bool provisional) : inner_(inner), provisional_(provisional) {}
  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override {
    const Status s = inner_.classify(patch, range_m, out);
    for (std::int32_t c = 0; c < out.class_count; ++c) out.p[c] = c == out.best ? 1.0f : 0.0f;
    out.confidence = 1.0f;
    limits[calls < 4 ? calls : 3] = limit_;
    ++calls;
    limit_ = 0;
    return s;
  }
  std::int32_t class_count() const override { return inner_.class_count(); }
  const char* class_name(std::int32_t c) const override { return inner_.class_name(c); }
  std::uint32_t min_cost_units(std::int32_t pixels) const override { return 1u + static_cast<std::uint32_t>(pixels / 100); }
  std::uint32_t last_cost_units() const override { return 5; }
  void limit_next_cost_units(std::uint32_t units) override { limit_ = units; }
  bool last_provisional() const override { return provisional_; }
  std::uint32_t limits[4] = {};
  int calls = 0;

 private:
  PatchClassifier& inner_;
  bool provisional_;
  std::uint32_t limit_ = 0;
};

// A confident decision is final unless the classifier called it provisional (a cascade's early
// exit): then a better view is looked at whatever the confidence. The classifier is told the most
// the patch may use: what is left of the cycle.
TEST(MapCellIndex, ProvisionalDecisionsAreLookedAtAgainFromABetterView) {
  synth::PanoramaFrame far, near;
  far_and_near(far, near);
  for (const bool provisional : {false, true}) {
    MeanIntensityClassifier inner;
    add_terrain_classes(inner);
    SureClassifier sure(inner, provisional);
    Rig cr(sure);
    cr.ground();
    WorkBudget unlimited(0);
    for (const synth::PanoramaFrame* f : {&far, &near}) {
      ImageHandle hdl;
      ASSERT_EQ(cr.ring.write(ConstImageU8(f->pixels.data(), kW, kH, kW, 1), f->meta, &hdl), Status::Ok);
      ASSERT_EQ(cr.index.add_view(hdl), Status::Ok);
      ASSERT_TRUE(cr.index.process(unlimited));
      WorkBudget b(1000);
      CellTerrain t;
      ASSERT_EQ(cr.index.query(2.2, -1.0, b, t), Status::Ok);
      EXPECT_EQ(t.provisional, provisional);
      EXPECT_FLOAT_EQ(t.classes.confidence, 1.0f);
    }
    EXPECT_EQ(cr.index.relooks(), provisional ? 1u : 0u) << "provisional " << provisional;
    EXPECT_EQ(sure.calls, provisional ? 2 : 1);
    EXPECT_EQ(sure.limits[0], 1000u);  // a fresh cycle of 1000 units: all of it
    EXPECT_EQ(cr.index.cached(cr.map.index_of(2.2, -1.0)).looks, provisional ? 2u : 1u);
  }
}

// A classifier whose answers are scripted call by call (provisional, as a cascade's early exit).
class ScriptedClassifier final : public PatchClassifier {
 public:
  ScriptedClassifier(PatchClassifier& inner, const float (*p)[2]) : inner_(inner), p_(p) {}
  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override {
    const Status s = inner_.classify(patch, range_m, out);
    out.p[0] = p_[calls][0];
    out.p[1] = p_[calls][1];
    out.best = out.p[1] > out.p[0] ? 1 : 0;
    out.confidence = out.p[out.best];
    ++calls;
    return s;
  }
  std::int32_t class_count() const override { return inner_.class_count(); }
  const char* class_name(std::int32_t c) const override { return inner_.class_name(c); }
  bool last_provisional() const override { return true; }
  int calls = 0;

 private:
  PatchClassifier& inner_;
  const float (*p_)[2];
};

// Fuse: the cell's distribution is the footprint-weighted mean of its views' decisions (a re-look
// adds evidence); Replace keeps the newest view's alone.
TEST(MapCellIndex, ReLooksFuseTheViewsWeightedByFootprint) {
  synth::PanoramaFrame far, near;
  far_and_near(far, near);
  const float script[2][2] = {{0.9f, 0.1f}, {0.3f, 0.7f}};
  for (const auto mode : {MapCellIndexConfig::ViewFusion::Fuse, MapCellIndexConfig::ViewFusion::Replace}) {
    MeanIntensityClassifier inner;
    add_terrain_classes(inner);
    ScriptedClassifier scripted(inner, script);
    MapCellIndexConfig cfg;
    cfg.fusion = mode;
    Rig cr(&scripted, cfg, 16);
    cr.ground();
    WorkBudget unlimited(0);
    float area[2] = {0, 0};
    CellTerrain t;
    for (int k = 0; k < 2; ++k) {
      const synth::PanoramaFrame& f = k == 0 ? far : near;
      ImageHandle hdl;
      ASSERT_EQ(cr.ring.write(ConstImageU8(f.pixels.data(), kW, kH, kW, 1), f.meta, &hdl), Status::Ok);
      ASSERT_EQ(cr.index.add_view(hdl), Status::Ok);
      ASSERT_TRUE(cr.index.process(unlimited));
      ASSERT_EQ(cr.index.query(2.2, -1.0, unlimited, t), Status::Ok);
      area[k] = t.footprint_px2;
    }
    ASSERT_EQ(scripted.calls, 2);
    ASSERT_GT(area[1], 1.2f * area[0]);
    if (mode == MapCellIndexConfig::ViewFusion::Fuse) {
      const float p0 = (area[0] * 0.9f + area[1] * 0.3f) / (area[0] + area[1]);
      EXPECT_NEAR(t.classes.p[0], p0, 1e-5f);
      EXPECT_NEAR(t.classes.p[1], 1.0f - p0, 1e-5f);
      EXPECT_EQ(t.classes.best, p0 > 0.5f ? 0 : 1);
      EXPECT_NEAR(t.classes.confidence, std::max(p0, 1.0f - p0), 1e-5f);
    } else {
      EXPECT_FLOAT_EQ(t.classes.p[0], 0.3f);
      EXPECT_EQ(t.classes.best, 1);
    }
  }
}

TEST(MapCellIndex, OverwrittenImagesAreNotUsed) {
  Rig r(MapCellIndexConfig{}, 4);
  r.ground();
  const auto& frames = nine();
  r.publish_and_index({frames[0]});
  const std::int32_t cell = r.map.index_of(3.0, -0.2);  // seen by image 0 (yaw 0)
  ASSERT_GE(r.index.observation_count(cell), 1);
  // Four more images (looking elsewhere) overwrite the whole 4-slot ring.
  for (int k = 3; k <= 6; ++k) (void)r.publish(frames[static_cast<std::size_t>(k)]);
  WorkBudget unlimited(0);
  CellTerrain t;
  const std::uint64_t stale0 = r.ring.stale_lookups();
  EXPECT_EQ(r.index.query(3.0, -0.2, unlimited, t), Status::Empty);
  EXPECT_EQ(r.index.patches_classified(), 0u);
  EXPECT_GE(r.ring.stale_lookups(), stale0);
}

TEST(MapCellIndex, SlicedProcessingStaysWithinBudgetAndMatchesOneShot) {
  Rig sliced, whole;
  sliced.ground();
  whole.ground();
  const auto& frames = nine();
  for (const auto& f : frames) (void)sliced.publish(f);
  ImageHandle hdl;
  while (sliced.ring.poll(hdl)) ASSERT_EQ(sliced.index.add_view(hdl), Status::Ok);
  whole.publish_and_index(frames);
  sliced.index.query_region(-6, -6, 6, 6);
  whole.index.query_region(-6, -6, 6, 6);
  WorkBudget unlimited(0);
  ASSERT_TRUE(whole.index.process(unlimited));
  int cycles = 0;
  const std::uint32_t limit = 6000;  // larger than one max patch (64 x 64)
  for (;;) {
    WorkBudget b(limit);
    const bool done = sliced.index.process(b);
    EXPECT_LE(b.used(), limit);
    ++cycles;
    if (done) break;
    ASSERT_LT(cycles, 1000);
  }
  EXPECT_GT(cycles, 10);
  EXPECT_EQ(sliced.index.patches_classified(), whole.index.patches_classified());
  for (std::int32_t i = 0; i < sliced.map.cell_count(); ++i) {
    const CellTerrain a = sliced.index.cached(i), b = whole.index.cached(i);
    ASSERT_EQ(a.state, b.state);
    EXPECT_EQ(a.classes.best, b.classes.best);
    EXPECT_FLOAT_EQ(a.classes.confidence, b.classes.confidence);
  }
  // A budget smaller than one patch still makes progress (one patch per fresh cycle).
  Rig tiny;
  tiny.ground();
  tiny.publish_and_index({frames[0]});
  tiny.index.query_region(1.0, -0.8, 2.6, 0.8);
  int tcycles = 0;
  for (; tcycles < 200; ++tcycles) {
    WorkBudget b(10);
    if (tiny.index.process(b)) break;
  }
  EXPECT_LT(tcycles, 200);
  EXPECT_GT(tiny.index.patches_classified(), 4u);
}

// A classifier that reports its cost per patch (as the cascade does): cheap for "smooth" patches,
// expensive for "rough" ones; it keeps the sums the index should have charged.
class CostReportingClassifier final : public PatchClassifier {
 public:
  explicit CostReportingClassifier(PatchClassifier& inner) : inner_(inner) {}
  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override {
    const Status s = inner_.classify(patch, range_m, out);
    const std::int32_t px = patch.width * patch.height;
    last_ = min_cost_units(px) + (out.best == 1 ? 60u : 0u);
    reported += last_;
    cut += static_cast<std::uint64_t>(std::ceil(0.04f * static_cast<float>(px)));
    return s;
  }
  std::int32_t class_count() const override { return inner_.class_count(); }
  const char* class_name(std::int32_t c) const override { return inner_.class_name(c); }
  std::uint32_t min_cost_units(std::int32_t pixels) const override { return 2u + static_cast<std::uint32_t>(pixels / 100); }
  std::uint32_t last_cost_units() const override { return last_; }
  std::uint64_t reported = 0, cut = 0;

 private:
  PatchClassifier& inner_;
  std::uint32_t last_ = 0;
};

TEST(MapCellIndex, ChargesTheUnitsAReportingClassifierUsed) {
  Rig plain;  // charged pixels + patch_fixed_cost_units a patch
  plain.ground();
  plain.publish_and_index(nine());
  MeanIntensityClassifier inner;
  add_terrain_classes(inner);
  CostReportingClassifier reporting(inner);
  Rig cr(reporting);
  cr.ground();
  ElevationMap& map = cr.map;
  ImageRing& ring = cr.ring;
  MapCellIndex& index = cr.index;
  WorkBudget unlimited(0);
  for (const auto& f : nine()) {
    ImageHandle out;
    ASSERT_EQ(ring.write(ConstImageU8(f.pixels.data(), kW, kH, kW, 1), f.meta, &out), Status::Ok);
  }
  ImageHandle hdl;
  while (ring.poll(hdl)) ASSERT_EQ(index.add_view(hdl), Status::Ok);
  ASSERT_TRUE(index.process(unlimited));
  plain.index.query_region(-6, -6, 6, 6);
  index.query_region(-6, -6, 6, 6);
  const std::uint32_t limit = 3000;
  std::uint64_t charged = 0;
  int cycles = 0;
  for (bool done = false; !done && cycles < 2000; ++cycles) {
    WorkBudget b(limit);
    if (cycles == 0) {  // same first budget: many more patches when each is charged what it used
      WorkBudget pb(limit);
      (void)plain.index.process(pb);
    }
    const std::uint64_t before = index.patches_classified();
    const std::uint64_t over_before = index.cost_overflow_units();
    done = index.process(b);
    // Overdrawn by at most one patch's remaining stages, and exactly what the counter says.
    EXPECT_LE(b.used(), limit + 60u);
    EXPECT_EQ(index.cost_overflow_units() - over_before, b.used() > limit ? b.used() - limit : 0u);
    if (cycles == 0) {
      EXPECT_GE(index.patches_classified() - before, 4 * plain.index.patches_classified());
    }
    charged += b.used();
  }
  EXPECT_LT(cycles, 2000);
  // Every unit reported (and every cut) is charged, past a cycle's limit too.
  EXPECT_EQ(charged, reporting.reported + reporting.cut + index.scan_units());
  EXPECT_EQ(index.patch_units(), reporting.reported + reporting.cut);
  EXPECT_GT(index.cost_overflow_units(), 0u);  // rough patches outgrow the remaining budget
  ASSERT_TRUE(plain.index.process(unlimited));
  EXPECT_EQ(index.patches_classified(), plain.index.patches_classified());
  for (std::int32_t i = 0; i < map.cell_count(); ++i) EXPECT_EQ(index.cached(i).classes.best, plain.index.cached(i).classes.best);
}

// A classifier that estimates its cost before it runs (as the texton model flown alone does):
// 3 units a pixel + 10 estimated, 2 a pixel used; it records the largest patch it was given.
class EstimatingClassifier final : public PatchClassifier {
 public:
  explicit EstimatingClassifier(PatchClassifier& inner) : inner_(inner) {}
  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override {
    const std::int32_t px = patch.width * patch.height;
    last_ = 2u * static_cast<std::uint32_t>(px);
    reported += last_;
    cut += static_cast<std::uint64_t>(std::ceil(0.04f * static_cast<float>(px)));
    if (patch.width > largest_side) largest_side = patch.width;
    return inner_.classify(patch, range_m, out);
  }
  std::int32_t class_count() const override { return inner_.class_count(); }
  const char* class_name(std::int32_t c) const override { return inner_.class_name(c); }
  std::uint32_t estimate_cost_units(std::int32_t pixels, float) const override {
    return 10u + 3u * static_cast<std::uint32_t>(pixels);
  }
  std::uint32_t last_cost_units() const override { return last_; }
  std::uint64_t reported = 0, cut = 0;
  std::int32_t largest_side = 0;

 private:
  PatchClassifier& inner_;
  std::uint32_t last_ = 0;
};

// Admitted on the estimate (cut smaller until it fits estimated_patch_cycle_fraction of a cycle),
// settled on what the classifier used: every unit used is charged, none estimated but unused.
TEST(MapCellIndex, AdmitsAnEstimatingClassifierOnItsEstimateAndSettlesOnItsCost) {
  MeanIntensityClassifier inner;
  add_terrain_classes(inner);
  EstimatingClassifier unlimited_cls(inner);
  Rig free_rig(unlimited_cls);
  free_rig.ground();
  free_rig.publish_and_index(nine());
  EXPECT_TRUE(free_rig.index.classifier_estimates_cost());
  free_rig.index.query_region(-6, -6, 6, 6);
  WorkBudget unlimited(0);
  ASSERT_TRUE(free_rig.index.process(unlimited));
  const std::uint32_t limit = 1000;  // 0.9 of it: sides up to 17 px (10 + 3 x 289 + 12 cut = 889)
  EXPECT_GT(unlimited_cls.largest_side, 17);  // without a limit, larger patches
  EstimatingClassifier estimating(inner);
  Rig est(estimating);
  est.ground();
  est.publish_and_index(nine());
  est.index.query_region(-6, -6, 6, 6);
  std::uint64_t charged = 0;
  int cycles = 0;
  ASSERT_TRUE(heap::counting_works());
  std::uint64_t allocations = 0;
  {
    heap::ScopedCount count;  // admission on the estimate and settling allocate nothing
    for (bool done = false; !done && cycles < 2000; ++cycles) {
      WorkBudget b(limit);
      done = est.index.process(b);
      EXPECT_LE(b.used(), limit);  // the estimate is above the use: never overdrawn
      charged += b.used();
    }
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_LT(cycles, 2000);
  EXPECT_EQ(estimating.largest_side, 17);
  EXPECT_EQ(est.index.patches_classified(), free_rig.index.patches_classified());
  EXPECT_EQ(est.index.patch_units(), estimating.reported + estimating.cut);
  EXPECT_EQ(charged, estimating.reported + estimating.cut + est.index.scan_units());
  EXPECT_EQ(est.index.cost_overflow_units(), 0u);
  EXPECT_EQ(est.index.costly_skips(), 0u);
  // A cycle smaller than the smallest patch's estimate (10 + 3 x 16 + 1 cut = 59 units): no view
  // is used, the query still ends (it does not wait for ever on one cell).
  EstimatingClassifier dear(inner);
  Rig tight(dear);
  tight.ground();
  tight.publish_and_index(nine());
  tight.index.query_region(-6, -6, 6, 6);
  int tcycles = 0;
  for (bool done = false; !done && tcycles < 2000; ++tcycles) {
    WorkBudget b(50);
    done = tight.index.process(b);
  }
  EXPECT_LT(tcycles, 2000);
  EXPECT_EQ(tight.index.patches_classified(), 0u);
  EXPECT_GT(tight.index.costly_skips(), 0u);
}

// Nearest-first: with a budget for a few patches, the cells classified are the ones closest to the
// asked point; run to the end it classifies what a whole-map region query does.
TEST(MapCellIndex, NearestFirstQuerySpendsTheBudgetClosestToThePoint) {
  Rig r, whole;
  r.ground();
  whole.ground();
  r.publish_and_index(nine());
  whole.publish_and_index(nine());
  const double px = 3.0, py = 1.0;
  r.index.query_nearest(px, py);
  EXPECT_TRUE(r.index.region_active());
  WorkBudget few(5 * (24 * 24 + r.index.config().patch_fixed_cost_units));
  EXPECT_FALSE(r.index.process(few));
  const std::uint64_t done = r.index.cells_classified();
  ASSERT_GE(done, 2u);
  double worst_classified = 0.0, best_unclassified = 1e9;
  for (std::int32_t i = 0; i < r.map.cell_count(); ++i) {
    if (r.index.observation_count(i) == 0) continue;
    double cx, cy;
    r.map.cell_centre(i, cx, cy);
    const double d = std::hypot(cx - px, cy - py);
    if (r.index.cached(i).state == CellTerrainState::Classified) {
      worst_classified = std::max(worst_classified, d);
    } else {
      best_unclassified = std::min(best_unclassified, d);
    }
  }
  EXPECT_LE(worst_classified, best_unclassified + 1e-9) << done << " cells";
  EXPECT_LT(worst_classified, 1.0);
  WorkBudget unlimited(0);
  EXPECT_TRUE(r.index.process(unlimited));
  EXPECT_FALSE(r.index.region_active());
  whole.index.query_region(-6, -6, 6, 6);
  EXPECT_TRUE(whole.index.process(unlimited));
  EXPECT_EQ(r.index.cells_classified(), whole.index.cells_classified());
  // A region query replaces a nearest-first one and the other way round.
  r.index.query_nearest(0, 0);
  r.index.query_region(0, 0, 1, 1);
  EXPECT_TRUE(r.index.process(unlimited));
  r.index.query_nearest(std::nan(""), 0.0);
  EXPECT_FALSE(r.index.region_active());
}

TEST(MapCellIndex, ScrollingTheMapForgetsCellsThatLeft) {
  Rig r;
  r.ground();
  r.publish_and_index(nine());
  WorkBudget unlimited(0);
  CellTerrain t;
  ASSERT_EQ(r.index.query(4.2, 4.2, unlimited, t), Status::Ok);
  const std::int32_t cell = r.map.index_of(4.2, 4.2);
  r.map.recentre(-8.0, -8.0);  // (4.2, 4.2) leaves the window; its slot holds another cell now
  EXPECT_EQ(r.index.cached(cell).state, CellTerrainState::Unknown);
  EXPECT_EQ(r.index.observation_count(cell), 0);
  EXPECT_EQ(r.index.query(4.2, 4.2, unlimited, t), Status::InvalidArgument);
}

TEST(MapCellIndex, BadInputAndFailingClassifier) {
  Rig r;
  EXPECT_EQ(r.index.add_view(ImageHandle{}), Status::InvalidArgument);
  ImageHandle h;
  h.slot = 3;
  h.generation = 77;  // never published
  for (std::size_t k = 0; k < MapCellIndex::kMaxPendingViews; ++k) ASSERT_EQ(r.index.add_view(h), Status::Ok);
  EXPECT_EQ(r.index.add_view(h), Status::CapacityExceeded);
  EXPECT_EQ(r.index.pending_drops(), 1u);
  WorkBudget unlimited(0);
  EXPECT_TRUE(r.index.process(unlimited));  // stale views are dropped, counted
  EXPECT_EQ(r.index.stale_views(), MapCellIndex::kMaxPendingViews);
  r.index.query_region(NAN, 0, 1, 1);
  EXPECT_FALSE(r.index.region_active());

  // A classifier with no classes fails every call: reported, counted, no crash.
  testing_support::InitHarness hh(1 << 23);
  ElevationMap map;
  ImageRing ring(Rig::ring_config(16));
  MeanIntensityClassifier empty;
  MapCellIndex index(map, ring, empty);
  ASSERT_EQ(hh.init(map), Status::Ok);
  ASSERT_EQ(hh.init(ring), Status::Ok);
  ASSERT_EQ(hh.init(index), Status::Ok);
  const auto pts = synth::plane_points(0, 0, 6.0, 3);
  ASSERT_EQ(map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5)), Status::Ok);
  ASSERT_TRUE(map.update_slopes(unlimited));
  ImageHandle out;
  ASSERT_EQ(ring.write(ConstImageU8(nine()[0].pixels.data(), kW, kH, kW, 1), nine()[0].meta, &out), Status::Ok);
  ASSERT_EQ(index.add_view(out), Status::Ok);
  ASSERT_TRUE(index.process(unlimited));
  CellTerrain t;
  EXPECT_EQ(index.query(3.0, 0.2, unlimited, t), Status::BadData);
  EXPECT_EQ(index.classifier_failures(), 1u);
  // Components initialised in the wrong order are refused.
  testing_support::InitHarness h2(1 << 20);
  ElevationMap m2;
  ImageRing r2(Rig::ring_config(2));
  MapCellIndex early(m2, r2, empty);
  EXPECT_EQ(h2.init(early), Status::NotInitialized);
}

// Records the last patch it was given (copy into a fixed buffer) and answers class 0.
class RecordingClassifier final : public PatchClassifier {
 public:
  Status classify(const ConstImageU8& patch, float range_m, ClassDistribution& out) override {
    w = patch.width;
    h = patch.height;
    ch = patch.channels;
    range = range_m;
    for (std::int32_t y = 0; y < h; ++y) {
      for (std::int32_t x = 0; x < w * ch; ++x) px[static_cast<std::size_t>(y) * w * ch + x] = patch.row(y)[x];
    }
    out = ClassDistribution{};
    out.class_count = 1;
    out.p[0] = 1.0f;
    out.best = 0;
    out.confidence = 1.0f;
    return Status::Ok;
  }
  std::int32_t class_count() const override { return 1; }
  const char* class_name(std::int32_t) const override { return "any"; }
  double mean(std::int32_t k) const {
    double s = 0;
    for (std::int32_t i = 0; i < w * h; ++i) s += px[static_cast<std::size_t>(i) * ch + k];
    return s / (w * h);
  }
  std::uint8_t px[64 * 64 * 3] = {};
  std::int32_t w = 0, h = 0, ch = 0;
  float range = 0;
};

// Ramp image I(u, v) = (u + 2 v) / 4 (grey) or B = u / 2, G = 100, R = v (colour).
std::vector<std::uint8_t> ramp(std::int32_t channels) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(kW) * kH * channels);
  for (std::int32_t v = 0; v < kH; ++v) {
    for (std::int32_t u = 0; u < kW; ++u) {
      std::uint8_t* p = &img[(static_cast<std::size_t>(v) * kW + u) * channels];
      if (channels == 1) {
        p[0] = static_cast<std::uint8_t>((u + 2 * v) / 4);
      } else {
        p[0] = static_cast<std::uint8_t>(u / 2);
        p[1] = 100;
        p[2] = static_cast<std::uint8_t>(v);
      }
    }
  }
  return img;
}

// The patch is cut where the cell projects: its mean equals the ramp at the projected cell
// centre (the ramp is linear, so the footprint's mean is its centre's value), and its corners
// follow the projected corners.
void check_patch_sampling(std::int32_t image_channels, std::int32_t patch_channels) {
  testing_support::InitHarness hh(1 << 23);
  ElevationMap map;
  ImageRingConfig rc = Rig::ring_config(4);
  rc.max_channels = 3;
  ImageRing ring(rc);
  RecordingClassifier rec;
  MapCellIndexConfig cfg;
  cfg.patch_channels = patch_channels;
  MapCellIndex index(map, ring, rec, cfg);
  ASSERT_EQ(hh.init(map), Status::Ok);
  ASSERT_EQ(hh.init(ring), Status::Ok);
  ASSERT_EQ(hh.init(index), Status::Ok);
  const auto pts = synth::plane_points(0, 0, 6.0, 3, 0.1);  // ground at z = 0.1
  ASSERT_EQ(map.insert(pts.data(), pts.size(), Eigen::Vector3d(0, 0, 1.5)), Status::Ok);
  WorkBudget unlimited(0);
  ASSERT_TRUE(map.update_slopes(unlimited));
  ImageMeta meta;
  meta.camera = synth::camera(kW, kH, 70.0 * synth::kPi / 180.0);
  meta.camera_pose = synth::mast_camera(0, 0, 1.5, 0.3, 0.6);
  const auto img = ramp(image_channels);
  ImageHandle h;
  ASSERT_EQ(ring.write(ConstImageU8(img.data(), kW, kH, kW * image_channels, image_channels), meta, &h), Status::Ok);
  ASSERT_EQ(index.add_view(h), Status::Ok);
  ASSERT_TRUE(index.process(unlimited));
  const Pose3 cw = meta.camera_pose.inverse();
  int checked = 0;
  for (double x : {1.4, 2.2, 3.4}) {
    for (double y : {-0.2, 0.6, 1.4}) {
      CellTerrain t;
      if (!ok(index.query(x, y, unlimited, t))) continue;
      ++checked;
      double cx, cy, x0, y0, x1, y1;
      map.cell_centre(map.index_of(x, y), cx, cy);
      map.cell_bounds(map.index_of(x, y), x0, y0, x1, y1);
      // The sampling grid is the bilinear blend of the projected corners: its mean position is
      // the corners' mean, and the ramp is linear, so the patch mean is the ramp there.
      double u = 0, v = 0;
      for (const auto& corner : {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x1, y1),
                                 Eigen::Vector2d(x0, y1)}) {
        const Eigen::Vector3d pc = cw.apply(Eigen::Vector3d(corner.x(), corner.y(), 0.1));
        u += 0.25 * (meta.camera.fx * pc.x() / pc.z() + meta.camera.cx);
        v += 0.25 * (meta.camera.fy * pc.y() / pc.z() + meta.camera.cy);
      }
      EXPECT_EQ(rec.ch, patch_channels);
      EXPECT_EQ(rec.w, t.patch_px);
      EXPECT_NEAR(rec.range, (Eigen::Vector3d(cx, cy, 0.1) - meta.camera_pose.t).norm(), 1e-3);
      // Tolerance: 8-bit rounding of the ramp and of the interpolation.
      if (image_channels == 1) {
        EXPECT_NEAR(rec.mean(0), (u + 2 * v) / 4, 0.8) << x << "," << y;
      } else if (patch_channels == 3) {
        EXPECT_NEAR(rec.mean(0), u / 2, 0.8);
        EXPECT_NEAR(rec.mean(1), 100, 0.01);
        EXPECT_NEAR(rec.mean(2), v, 0.8);
      } else {
        EXPECT_NEAR(rec.mean(0), (29 * (u / 2) + 150 * 100 + 77 * v) / 256, 0.8);  // BGR -> grey
      }
    }
  }
  EXPECT_GE(checked, 6);
}

TEST(MapCellIndex, PatchIsCutFromTheCellsFootprintGrey) { check_patch_sampling(1, 1); }
TEST(MapCellIndex, PatchIsCutFromTheCellsFootprintColour) { check_patch_sampling(3, 3); }
TEST(MapCellIndex, ColourImagesGiveGreyPatchesWhenConfigured) { check_patch_sampling(3, 1); }

}  // namespace
}  // namespace slipnav
