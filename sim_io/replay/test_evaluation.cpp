#include <gtest/gtest.h>

#include <cmath>

#include "sim_io/replay/Evaluation.hpp"

namespace slipnav::replay {
namespace {
std::int32_t left_is_sand(const void*, double x, double) { return x < 0 ? 1 : 0; }
}

TEST(Evaluation, PairsPredictionsWithLaterArrivalAndScoresByBand) {
  std::vector<TruthStep> steps = {
      {100, 1.0, 0.0, 10, 0, 0}, {200, 2.0, 0.0, 20, 0, 0}, {300, 3.0, 0.0, 30, 0, 0}, {400, -1.0, 0.0, 50, 0, 0}};
  std::vector<PredictionRecord> recs(4);
  recs[0].stamp_ns = 50;  // predicted at 2.5 m for the cell at x=2: truth 20, predicted 24 → e=4
  recs[0].cell_x_m = 2.0;
  recs[0].range_m = 2.5;
  recs[0].slip_x_pct = 24;
  recs[0].known = true;
  recs[0].best_class = 0;
  recs[1].stamp_ns = 250;  // the step at x=2 is before it: pairs with nothing
  recs[1].cell_x_m = 2.0;
  recs[1].range_m = 1.0;
  recs[1].known = true;
  recs[1].best_class = 1;  // wrong class (truth 0)
  recs[2].stamp_ns = 10;  // cell x=3 at 5.5 m: truth 30, predicted 27 → e=-3
  recs[2].cell_x_m = 3.0;
  recs[2].range_m = 5.5;
  recs[2].slip_x_pct = 27;
  recs[2].known = true;
  recs[2].best_class = 0;
  recs[3].stamp_ns = 10;  // unknown prediction: paired with truth but not scored as zero
  recs[3].cell_x_m = -1.0;
  recs[3].range_m = 3.5;
  recs[3].known = false;
  recs[3].best_class = 1;
  const Scores s = score(recs, steps, 0.4, left_is_sand, nullptr);
  EXPECT_EQ(s.slip_pairs, 2u);
  EXPECT_NEAR(s.slip_x_rmse_pct, std::sqrt((16.0 + 9.0) / 2.0), 1e-12);
  EXPECT_EQ(s.by_band[1].slip_pairs, 1u);
  EXPECT_NEAR(s.by_band[1].slip_x_rmse_pct, 4.0, 1e-12);
  EXPECT_NEAR(s.by_band[4].slip_x_rmse_pct, 3.0, 1e-12);
  EXPECT_TRUE(std::isnan(s.by_band[0].slip_x_rmse_pct));
  EXPECT_TRUE(recs[3].has_true_slip);
  EXPECT_FALSE(recs[1].has_true_slip);
  EXPECT_EQ(s.class_cells, 4u);
  EXPECT_NEAR(s.terrain_accuracy, 0.75, 1e-12);
  EXPECT_NEAR(s.by_band[0].terrain_accuracy, 0.0, 1e-12);
}

}  // namespace slipnav::replay

namespace slipnav::replay {
namespace {

// Slip that depends on the sign of the slope along the heading: 40 % uphill, 5 % level or down.
class UphillSlips final : public SlipModel {
 public:
  bool predict(std::int32_t terrain_class, SlipAxis axis, double pitch_rad, double, double& slip_pct,
               double& sigma_pct) const override {
    if (terrain_class != 0 || axis != SlipAxis::X) return false;
    slip_pct = pitch_rad > 1e-6 ? 40.0 : 5.0;
    sigma_pct = 1.0;
    return true;
  }
};

PredictionRecord seen_uphill(double cell_x_m) {
  PredictionRecord r;
  r.stamp_ns = 10;
  r.cell_x_m = cell_x_m;
  r.range_m = 3.0;
  r.class_count = 2;
  r.p = {1.0f, 0.0f};
  r.best_class = 0;
  // Seen from the rover facing +x: the ground rises along x (dz/dx 0.2), 11.3 deg uphill.
  r.gradient_x = 0.2;
  r.gradient_y = 0.0;
  r.pitch_deg = std::atan(0.2) * 180.0 / 3.14159265358979323846;
  r.slip_x_pct = 40.0;  // the flight's prediction at the seen heading
  r.known = true;
  return r;
}

}  // namespace

TEST(Evaluation, DrivenHeadingScoreAsksTheModelAtTheHeadingDrivenOnArrival) {
  const double pi = 3.14159265358979323846;
  // Cell x=2 driven downhill (heading pi): true slip 5. Cell x=4 driven across the slope: 6.
  // Cell x=6 driven up the slope it was seen on: 38.
  std::vector<TruthStep> steps = {{100, 2.0, 0.0, 5, 0, 0}, {200, 4.0, 0.0, 6, 0, 0}, {300, 6.0, 0.0, 38, 0, 0}};
  steps[0].heading_rad = pi;
  steps[1].heading_rad = pi / 2;
  steps[2].heading_rad = 0.0;
  std::vector<PredictionRecord> recs = {seen_uphill(2.0), seen_uphill(4.0), seen_uphill(6.0)};
  UphillSlips model;
  const DrivenHeadingPredictor driven(model, SlipPredictorConfig{});
  const Scores s = score(recs, steps, 0.4, nullptr, nullptr, &driven);
  // Seen heading: 40 predicted everywhere, errors 35, 34, 2.
  EXPECT_EQ(s.slip_pairs, 3u);
  EXPECT_NEAR(s.slip_x_rmse_pct, std::sqrt((35.0 * 35.0 + 34.0 * 34.0 + 2.0 * 2.0) / 3.0), 1e-9);
  // Driven heading: downhill and across are not uphill (5), up the slope 40: errors 0, -1, 2.
  ASSERT_TRUE(s.has_driven);
  EXPECT_EQ(s.driven_slip_pairs, 3u);
  EXPECT_NEAR(recs[0].driven_slip_x_pct, 5.0, 1e-12);
  EXPECT_NEAR(recs[1].driven_slip_x_pct, 5.0, 1e-12);
  EXPECT_NEAR(recs[2].driven_slip_x_pct, 40.0, 1e-12);
  EXPECT_NEAR(recs[0].driven_heading_rad, pi, 1e-12);
  EXPECT_NEAR(s.driven_slip_x_rmse_pct, std::sqrt((0.0 + 1.0 + 4.0) / 3.0), 1e-9);
  EXPECT_EQ(s.by_band[2].driven_slip_pairs, 3u);
  EXPECT_NEAR(s.by_band[2].driven_slip_x_rmse_pct, s.driven_slip_x_rmse_pct, 1e-12);
}

TEST(Evaluation, DrivenHeadingScoreNeedsAHeadingAndAModel) {
  std::vector<TruthStep> steps = {{100, 2.0, 0.0, 5, 0, 0}};  // no heading column
  std::vector<PredictionRecord> recs = {seen_uphill(2.0)};
  UphillSlips model;
  const DrivenHeadingPredictor driven(model, SlipPredictorConfig{});
  Scores s = score(recs, steps, 0.4, nullptr, nullptr, &driven);
  EXPECT_EQ(s.slip_pairs, 1u);
  EXPECT_EQ(s.driven_slip_pairs, 0u);  // unknown, never scored as zero
  EXPECT_FALSE(recs[0].driven_known);
  EXPECT_TRUE(std::isnan(s.driven_slip_x_rmse_pct));
  s = score(recs, steps, 0.4, nullptr, nullptr);  // no model: no driven-heading score
  EXPECT_FALSE(s.has_driven);
  EXPECT_EQ(s.driven_slip_pairs, 0u);
}

TEST(Evaluation, StepHeadingIsTheMeanOfStartAndEndYaw) {
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(step_heading_rad(1.0, 0.2), 0.9, 1e-12);
  // Across the wrap: ended at -pi + 0.05 after turning +0.1 (started at pi - 0.05): mean pi.
  EXPECT_NEAR(std::fabs(step_heading_rad(-pi + 0.05, 0.1)), pi, 1e-9);
  EXPECT_TRUE(std::isnan(step_heading_rad(std::nan(""), 0.0)));
}

}  // namespace slipnav::replay
