#pragma once
// MapCellIndex: the patch-centred architecture of thesis 2.7 (docs/science.md §3). The map, not the
// image, decides which pixels are ever processed.
//
// Each map cell keeps up to K observations (image handle = ring slot + generation, range from the
// camera, projected footprint area in pixels), recorded when an image arrives: add_view() queues
// the image, and the sliced projection job projects every cell that has a height (its four corners
// at the cell's mean height, pinhole + camera pose) and records it when all corners land inside
// the image. Nothing is classified then.
// When a cell's terrain is asked for (query(), or a region query by the planner / slip predictor,
// at any time after the images arrived) the index picks the best still-valid view (largest
// footprint, then closest), re-projects the cell with the current height, cuts the patch with its
// own bilinear sampling of the footprint quad into a fixed buffer (side = sqrt(footprint area),
// clamped to [patch_min_px, patch_max_px]; grey or colour), runs the PatchClassifier with the
// view's range (the classifier picks its range band), and caches the ClassDistribution, its
// confidence and the view. A cached cell is looked at again only when its confidence is below
// confidence_threshold AND a better view exists (footprint >= better_view_factor x the cached
// one); the new result then replaces the cached one (or, with ViewFusion::Fuse, joins it: the
// footprint-weighted mean of the views' distributions). Obstacle cells (map flag), cells with no
// valid view and cells outside the query region are never processed.
// Work units (WorkBudget, 1 unit = 2,200 instructions): projecting a new image costs 1 unit per
// project_cells_per_unit cells, a query 1 unit per scan_cells_per_unit cells looked at; cutting
// and classifying a patch costs its pixel count (side^2) + patch_fixed_cost_units. A classifier
// that reports its cost (the cascade) is charged the cut (cut_cost_units_per_pixel) + its least
// cost before the patch runs, told the most it may use (what is left of the cycle: the cascade
// then skips a texton stage that would not fit), and charged the rest of what it reports using
// after (WorkBudget::charge: past the limit too, so the cycle ends overdrawn; counted in
// cost_overflow_units). A decision the classifier calls provisional (a cascade's early exit) is
// looked at again whenever a view at least provisional_view_factor x as large exists, whatever its
// confidence. A classifier that estimates its cost (the texton model flown alone) is admitted on
// its estimate + the cut, the patch cut smaller until that fits estimated_patch_cycle_fraction of
// a cycle (a view whose smallest patch does not fit a whole cycle is not used: costly_skips), the
// estimate re-taken at the re-projected range, and settled on what it reports using after. A patch is never split: when the whole cycle's budget is smaller than one patch, the patch still runs
// alone in a fresh cycle (size the budget for patch_max_px: FlightSystem refuses less).
// Counters (accessors, telemetry channels "patch_index.*"): images_received, images_processed
// (distinct images any of whose pixels were classified), patches_classified, cells_classified
// (cells that got their first result), pixels_classified, plus stale views and skips.
//
// Call sequence (flight thread): the perception stage (every tick, as a frame completes) updates
// the map and queues the views; process() runs in the index's own 10 Hz group (ticks 5 and 15
// mod 20, FlightSystem's table):
//   map.recentre(pose); map.insert(points...); map.update_slopes(budget);   // ElevationMap
//   while (ring.poll(h)) index.add_view(h);      // queue; projection happens in process()
//   index.process(budget);                       // also run by step(): projections, then the
//                                                // active region query, resumed across cycles
//   index.query_region(x0, y0, x1, y1);          // planner / predictor: classify a region lazily
//   index.query(x, y, budget, terrain)           // one cell now (Ok = terrain.classes valid)
//   index.cached(index_of_cell)                  // what is known, no work
// What the patch-centred index saves against classifying whole images: docs/science.md §3 and
// the measured figures in docs/terrain.md ("patch-centred index").
// Limits: K <= kMaxViewsPerCell, pending views <= kMaxPendingViews, map cells as the map's.
// Memory from the InitArena at init; no allocation afterwards.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/image_ring/ImageRing.hpp"
#include "components/interfaces/Terrain.hpp"
#include "components/interfaces/TerrainIndex.hpp"
#include "components/map/ElevationMap.hpp"
#include "platform/base/RingBuffer.hpp"

namespace slipnav {

struct MapCellIndexConfig {
  std::int32_t max_views_per_cell = 4;      // K
  std::int32_t patch_max_px = 44;           // patch side cap (the fixed buffer is max x max x ch)
  std::int32_t patch_min_px = 4;
  std::int32_t patch_channels = 1;          // 1: grey patches (BGR converted), 3: colour
  float min_footprint_px2 = 16.0f;          // smaller projections are not recorded
  float near_m = 0.1f;                      // corners nearer than this to the camera: not visible
  float confidence_threshold = 0.6f;        // below: look again if a better view exists
  float better_view_factor = 1.5f;
  // The same for a provisional decision (a cascade's early exit, whatever its confidence): its
  // re-looks are cheap, so every new view at least as large as the decision's is classified (each
  // frame is classified, as in the thesis), and the newest replaces the older decision. 1.0 was
  // chosen over 1.05, 1.1 and 1.2 on a training-side traverse (mars-yard seed 14: 86.6 % against
  // 86.4 % at 1.2, 2.9x the patches; docs/terrain.md "Flown in the demo").
  float provisional_view_factor = 1.0f;
  // How a re-look's decision joins the cell's: Replace keeps the newest (largest-footprint) view's
  // distribution alone; Fuse keeps the footprint-weighted mean of every view's distribution
  // (weight: footprint area in pixels, so a view twice as near counts about four times as much),
  // so a re-look adds evidence instead of overwriting the earlier ones. Replace was the more
  // accurate on the training-side traverse (86.6 % against 85.9 % at the same 1.0 factor): far
  // views are the worse ones, and they dilute the nearest (docs/terrain.md).
  enum class ViewFusion : std::uint8_t { Replace, Fuse };
  ViewFusion fusion = ViewFusion::Replace;
  // Cells of a new image projected per work unit (a unit is 2,200 instructions): a projection and
  // its record (four corners, shoelace, range, the cell's views) took 111 instructions a cell on
  // average over a replay (timing.cost_model; ~260 where every cell has a height and is recorded).
  std::uint32_t project_cells_per_unit = 12;
  // Cells a query steps over (inside the map or not) per work unit: ~124 instructions each over a
  // replay (the cell's index, its cached result and views, the re-projection before a patch).
  std::uint32_t scan_cells_per_unit = 16;
  // Work units a patch costs beyond its pixels: the classifier's per-patch k-NN over its database,
  // in pixel-equivalents (≈ 290 measured for the demo's 3,600-histogram model; docs/resources.md).
  std::uint32_t patch_fixed_cost_units = 300;
  // A classifier that reports its own cost (PatchClassifier::min_cost_units() > 0, the cascade) is
  // charged what it reports, plus the bilinear cut at this many units a pixel.
  // ~75 instructions a pixel measured on large patches, ~120 with many small far ones (per-row
  // work); cut + classifier together charged 1.01x their instructions (timing.cost_model).
  float cut_cost_units_per_pixel = 0.04f;
  // A classifier that estimates its cost (PatchClassifier::estimate_cost_units() > 0, the texton
  // model flown alone) is admitted on its estimate + the cut, and settled on what it reports
  // after (WorkBudget::settle). Its near patches cost several cycles' worth (a 44 px patch
  // ~9,000 units against a 2,270-unit run): the patch is cut smaller, down to patch_min_px,
  // until its estimate fits this fraction of a whole cycle (the rest holds what the estimate,
  // an envelope of the past, may miss).
  float estimated_patch_cycle_fraction = 0.9f;
};

struct CellObservation {
  ImageHandle view;
  float range_m = 0;
  float footprint_px2 = 0;
};

namespace patch_index_event {
constexpr std::uint8_t kPendingFull = 0x01;      // args: slot, generation
constexpr std::uint8_t kClassifierFailed = 0x02;  // args: cell, status
constexpr std::uint8_t kStaleView = 0x03;         // args: slot, generation
}  // namespace patch_index_event

class MapCellIndex final : public Component, public ViewSink, public CellTerrainQuery {
 public:
  static constexpr std::int32_t kMaxViewsPerCell = 8;
  static constexpr std::size_t kMaxPendingViews = 32;

  MapCellIndex(const ElevationMap& map, ImageRing& ring, PatchClassifier& classifier,
               const MapCellIndexConfig& config = MapCellIndexConfig{})
      : Component("patch_index"), map_(map), ring_(ring), classifier_(classifier), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;
  const MapCellIndexConfig& config() const { return config_; }
  // The classifier estimates its cost (PatchClassifier::estimate_cost_units(): the texton model
  // flown alone) and is admitted and settled on it.
  bool classifier_estimates_cost() const { return classifier_.estimate_cost_units(1, 0.0f) > 0; }

  // Queues a newly arrived image for projection. CapacityExceeded (counted, event) when the queue
  // of pending images is full; InvalidArgument on an invalid handle.
  Status add_view(const ImageHandle& handle) override;
  // Starts (or replaces) the region query: every cell whose centre lies in [x0, x1] x [y0, y1]
  // (world, m) is classified by process() as budget allows.
  void query_region(double x0_m, double y0_m, double x1_m, double y1_m) override;
  // Starts (or replaces) a nearest-first query: every map cell in order of distance from (x, y)
  // (world, m; e.g. a point ahead of the rover, so that the cells it will drive over are known
  // first when the classification budget cannot cover the whole map). Replaces a region query.
  void query_nearest(double x_m, double y_m) override;
  bool region_active() const override { return region_active_ || nearest_active_; }
  // Sliced work: pending projections first, then the region query. Returns true when both are done.
  bool process(WorkBudget& budget);
  std::size_t pending_views() const { return pending_.size() + (job_active_ ? 1 : 0); }

  // One cell now (world x, y or storage index). Ok: terrain.classes valid (cached or fresh).
  // Empty: no valid view. Unsupported: obstacle. InvalidArgument: outside the map. Timeout: the
  // budget is spent (ask again next cycle). BadData: the classifier failed.
  Status query(double x_m, double y_m, WorkBudget& budget, CellTerrain& out);
  Status query_index(std::int32_t cell, WorkBudget& budget, CellTerrain& out);
  // The cached result, no work (state Unknown if the slot now holds another world cell).
  CellTerrain cached(std::int32_t cell) const override;
  std::int32_t observation_count(std::int32_t cell) const;
  const CellObservation* observations(std::int32_t cell) const;

  // Counters.
  std::uint64_t images_received() const { return images_received_; }
  std::uint64_t images_processed() const { return images_processed_; }
  std::uint64_t patches_classified() const { return patches_classified_; }
  std::uint64_t cells_classified() const { return cells_classified_; }
  std::uint64_t pixels_classified() const { return pixels_classified_; }
  std::uint64_t footprint_pixels() const { return footprint_pixels_; }
  std::uint64_t observations_recorded() const { return observations_recorded_; }
  std::uint64_t cells_projected() const { return cells_projected_; }
  std::uint64_t stale_views() const { return stale_views_; }
  std::uint64_t obstacle_skips() const { return obstacle_skips_; }
  std::uint64_t relooks() const { return relooks_; }
  std::uint64_t classifier_failures() const { return classifier_failures_; }
  std::uint64_t pending_drops() const { return pending_drops_; }
  // Units a cost-reporting classifier used beyond its cycle's limit (charged as overdraw).
  std::uint64_t cost_overflow_units() const { return cost_overflow_units_; }
  // Views an estimating classifier could not afford even at patch_min_px (Admit::TooCostly).
  std::uint64_t costly_skips() const { return costly_skips_; }
  // Units charged, by kind of work: projections of new images, patches (cut + classifier), scans.
  std::uint64_t projection_units() const { return projection_units_; }
  std::uint64_t patch_units() const { return patch_units_; }
  std::uint64_t scan_units() const { return scan_units_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  struct Entry {
    std::uint64_t key = 0;
    bool key_valid = false;
    std::uint8_t n_obs = 0;
    CellObservation obs[kMaxViewsPerCell];
    CellTerrain result;
    float fused_sum[kMaxTerrainClasses] = {};  // sum of weight x p over the fused views (Fuse only)
    float fused_weight = 0;                    // sum of their weights (footprint px^2)
  };
  // Projection of one cell's footprint into a view.
  struct Projector {
    Eigen::Matrix3d r_cw = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t_cw = Eigen::Vector3d::Zero();
    Eigen::Vector3d cam_w = Eigen::Vector3d::Zero();
    PinholeCamera cam;
    std::int32_t width = 0, height = 0;
  };
  Entry& entry(std::int32_t cell);
  void setup_projector(const ImageMeta& meta, std::int32_t width, std::int32_t height, Projector& p) const;
  bool project(const Projector& p, std::int32_t cell, float quad[8], float& area, float& range) const;
  void record(std::int32_t cell, const ImageHandle& view, float area, float range);
  bool projection_step(WorkBudget& budget);
  bool region_step(WorkBudget& budget);
  bool nearest_step(WorkBudget& budget);
  CellTerrainState classify_cell(std::int32_t cell, WorkBudget& budget);
  // A patch's side and the units taken for it before it runs.
  struct PatchAdmission {
    std::int32_t side = 0;
    std::uint32_t cost = 0;      // taken: the classifier's least / estimated / declared cost + the cut
    std::uint32_t least = 0;     // a reporting classifier's least cost (the cascade), else 0
    std::uint32_t estimate = 0;  // an estimating classifier's estimate (the texton model), else 0
    std::uint32_t left = 0;      // what was left of the cycle before
  };
  // Sizes the patch of a view of footprint `area` at `range_m` and takes its cost. Wait: it does
  // not fit what is left of this cycle (and the cycle has already been used); TooCostly: an
  // estimating classifier's smallest patch does not fit a whole cycle (a far band's large k-NN
  // database): the view is not used (the cell waits for a nearer one).
  enum class Admit : std::uint8_t { Admitted, Wait, TooCostly };
  Admit admit_patch(float area, float range_m, WorkBudget& budget, PatchAdmission& a);
  // The estimate again at the re-projected range (its band may differ from the recorded view's):
  // takes the difference when it is more. False: it does not fit this cycle (wait for the next).
  bool readmit_at_range(WorkBudget& budget, PatchAdmission& a, float range_m);
  std::uint32_t cut_units(std::int32_t side) const;
  // After the patch ran (or was dropped unrun: ran = false), replaces an estimate by what the
  // classifier reported.
  void settle_estimate(WorkBudget& budget, const PatchAdmission& a, bool ran);
  // Charges what a cost-reporting classifier used beyond the `taken` units already charged.
  void charge_reported(WorkBudget& budget, std::uint32_t taken);
  // One cell of a query looked at: false when the scan unit it needs does not fit.
  bool take_scan(WorkBudget& budget);
  Status to_status(CellTerrainState s) const;
  // Stores a new decision of the cell from a view of footprint `area` (Replace or Fuse).
  void store_decision(Entry& e, const ClassDistribution& classes, float area) const;
  void cut_patch(const ConstImageU8& image, const float quad[8], std::int32_t side, std::int32_t channels);

  const ElevationMap& map_;
  ImageRing& ring_;
  PatchClassifier& classifier_;
  MapCellIndexConfig config_;
  std::int32_t cells_ = 0;
  Entry* entries_ = nullptr;
  std::uint8_t* patch_ = nullptr;
  std::uint32_t* counted_generation_ = nullptr;  // per ring slot: generation already counted
  RingBuffer<ImageHandle, kMaxPendingViews> pending_;
  // Projection job.
  bool job_active_ = false;
  ImageHandle job_view_;
  Projector job_;
  std::int32_t job_cursor_ = 0;
  // Region job (global cell coordinates, robust to map scrolling).
  bool region_active_ = false;
  std::int64_t rgx0_ = 0, rgy0_ = 0, rgx1_ = -1, rgy1_ = -1, rgx_ = 0, rgy_ = 0;
  // Nearest-first job: cell offsets (dx, dy) sorted by distance, built at init.
  std::int16_t* near_order_ = nullptr;  // 2 per offset
  std::int32_t near_count_ = 0;
  bool nearest_active_ = false;
  std::int64_t near_gx_ = 0, near_gy_ = 0;
  std::int32_t near_cursor_ = 0;

  std::uint64_t images_received_ = 0, images_processed_ = 0, patches_classified_ = 0, cells_classified_ = 0;
  std::uint64_t pixels_classified_ = 0, footprint_pixels_ = 0, observations_recorded_ = 0, cells_projected_ = 0;
  std::uint64_t stale_views_ = 0, obstacle_skips_ = 0, relooks_ = 0, classifier_failures_ = 0, pending_drops_ = 0;
  std::uint64_t cost_overflow_units_ = 0, costly_skips_ = 0;
  std::uint64_t projection_units_ = 0, patch_units_ = 0, scan_units_ = 0;
  std::uint32_t scan_count_ = 0;  // cells scanned since the last scan unit was charged
  ChannelId ch_received_ = kInvalidChannel, ch_processed_ = kInvalidChannel, ch_patches_ = kInvalidChannel,
            ch_cells_ = kInvalidChannel, ch_pixels_ = kInvalidChannel;
};

}  // namespace slipnav
