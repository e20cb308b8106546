#pragma once
// The replay's figures (ground side, OpenCV drawing through sim_io/report):
//   slip_map.png        predicted forward slip over the traversed area (world cells, nearest-range
//                       prediction of each), unknown cells hatched grey, the rover's path drawn
//   terrain_overlay.png classification of the cells over the last camera image (thesis Fig. 2.11)
//   slip_vs_truth.png   predicted (from afar) and measured slip along the traverse vs true slip
//   error_by_range.png  slip X RMS error and terrain accuracy per range band (Fig. 2.18)
#include <string>
#include <vector>

#include "components/flight/FlightSystem.hpp"
#include "components/interfaces/Pose.hpp"
#include "sim_io/replay/Evaluation.hpp"
#include "sim_io/replay/Truth.hpp"

namespace slipnav::replay {

struct FigureInputs {
  const std::vector<PredictionRecord>* records = nullptr;
  const std::vector<MeasuredStep>* measured = nullptr;
  const std::vector<Pose3>* path = nullptr;
  const StreamTruth* truth = nullptr;  // null: no truth
  const Scores* scores = nullptr;
  std::int32_t class_count = 0;
  std::vector<std::string> class_names;
  FlightSystem* system = nullptr;
  std::int64_t t0_ns = 0;
};

bool write_figures(const std::string& out_dir, const FigureInputs& in, std::string* err);

}  // namespace slipnav::replay
