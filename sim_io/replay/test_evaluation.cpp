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
