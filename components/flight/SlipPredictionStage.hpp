#pragma once
// SlipPredictionStage: the slip map ahead of the rover (5 Hz group, after the map and the index).
// Each cycle it keeps a region query on the map window running in the MapCellIndex (cells are
// classified lazily, from their best view, within the index's budget), then visits cells
// round-robin within its own work budget (one unit a cell): a cell with terrain evidence and a
// known slope gets f(Z|A,G) = Σ_T P(T|A) f(Z|T,G) along the rover's heading (SlipPredictor), stored
// in the SlipMap with its cost; other cells are stored unknown (never zero slip). The evidence of
// cells seen from afar is remembered by the TrainingAssociator (learning from experience).
// Each cell's first prediction in each range band goes out on the record channel records(), for
// scoring (dropped and counted when the ground writer falls kRecordQueue records behind).
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/Navigation.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "components/map/ElevationMap.hpp"
#include "components/interfaces/TerrainIndex.hpp"
#include "components/slip/TrainingAssociator.hpp"
#include "components/slip_map/SlipMap.hpp"
#include "components/slip_map/SlipPredictor.hpp"

namespace slipnav {

struct PredictionRecord {
  std::int64_t stamp_ns = 0;
  float cell_x_m = 0, cell_y_m = 0, range_m = 0;
  float p[kMaxTerrainClasses] = {};
  std::int32_t class_count = 0;
  std::int32_t best_class = kNoClass;
  float pitch_rad = 0, roll_rad = 0;  // along / across the rover's heading when seen (the prediction's)
  // The cell's plane gradient (dz/dx, dz/dy) when seen, heading independent: with the classes
  // above, the prediction at any heading (the ground scores it at the heading later driven).
  float gradient_x = 0, gradient_y = 0;
  float slip_x_pct = 0, slip_yaw_pct = 0, sigma_x_pct = 0;
  bool known = false;
};

struct SlipPredictionConfig {
  SlipPredictorConfig predictor{};
  SlipCostConfig cost{};
  std::uint32_t cells_per_cycle = 0;  // 0 = the whole window (also bounded by the work budget)
  // Terrain is asked for nearest-first around the point this far ahead of the rover, restarted
  // every cycle (the index's budget goes to the cells the rover is about to drive over); < 0: the
  // whole map window in raster order, one pass at a time.
  double classify_ahead_m = 2.5;
  // Terrain evidence of a cell = its class distribution weighted neighbourhood_weight against each
  // classified 8-neighbour's (weight 1): isolated misclassifications are outvoted, as terrain comes
  // in patches larger than a 0.4 m cell. <= 0: the cell's own distribution only.
  float neighbourhood_weight = 2.0f;
};

class SlipPredictionStage final : public Component, public CellEvidence {
 public:
  static constexpr std::size_t kRecordQueue = 4096;

  SlipPredictionStage(const ElevationMap& map, CellTerrainQuery& index, const PoseHistory& poses, const SlipModel& model,
                      TrainingAssociator& associator, const SlipPredictionConfig& config)
      : Component("slip_prediction"),
        map_(map),
        index_(index),
        poses_(poses),
        model_(model),
        associator_(associator),
        config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }

  const SlipMap& slip_map() const { return slip_map_; }
  // The model the stage asks (the ground evaluates a frozen one again at other headings).
  const SlipModel& model() const { return model_; }
  const SlipPredictorConfig& predictor_config() const { return config_.predictor; }
  using RecordOut = RecordChannel<PredictionRecord, kRecordQueue>;
  RecordOut& records() { return records_; }
  std::uint64_t predictions_known() const { return known_; }
  std::uint64_t predictions_unknown() const { return unknown_; }
  std::uint64_t records_dropped() const { return records_.dropped(); }
  // CellEvidence (the planner): the cell's classes voted with its classified neighbours, as predicted.
  bool evidence(std::int32_t map_cell, ClassDistribution& out) const override;

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  void visit(std::int32_t cell, const Pose3& rover, std::int64_t stamp_ns);
  ClassDistribution smoothed_classes(std::int32_t cell, const ClassDistribution& own) const;

  const ElevationMap& map_;
  CellTerrainQuery& index_;
  const PoseHistory& poses_;
  const SlipModel& model_;
  TrainingAssociator& associator_;
  SlipPredictionConfig config_;
  SlipMap slip_map_;
  std::uint64_t* logged_key_ = nullptr;  // per storage cell: the world cell its band mask is for
  std::uint8_t* logged_bands_ = nullptr;
  std::int32_t cursor_ = 0;
  RecordOut records_;
  std::uint64_t known_ = 0, unknown_ = 0;
  ChannelId ch_known_ = kInvalidChannel;
};

}  // namespace slipnav
