#pragma once
// GridPlanner: A* over an 8-connected grid of traversal costs (geometric cost + slip cost).
// Inputs: per-cell extra cost c ≥ 0 (kLethalCost or more = blocked), cell size, start, goal.
// A step between neighbours a → b costs its length × (1 + (c_a + c_b) / 2 [+ directional c_k(b)]);
// the octile distance
// is an admissible heuristic, so the path is optimal for that cost. Diagonal steps may not cut
// the corner of a blocked cell. Ties break deterministically (lower f, then higher g, then lower
// index), so the same costs always give the same path.
// Memory: g-values, parents, state and an indexed binary heap for max_cells, all from the
// InitArena at init; plan() allocates nothing and expands each cell at most once (bounded).
#include <cstddef>
#include <cstdint>

#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

struct GridCell {
  std::int32_t x = 0;
  std::int32_t y = 0;
};

struct PlanQuery {
  const float* cell_cost = nullptr;  // width × height, row-major (index = y · width + x)
  std::int32_t width = 0;
  std::int32_t height = 0;
  double cell_m = 1.0;
  GridCell start;
  GridCell goal;
  float lethal_cost = 1.0e30f;
  // Optional direction-dependent cost of entering a cell (slip depends on the heading: uphill
  // sand is expensive, the same cell crossed along the contour is not): 8 layers of width ×
  // height, layer k for the move (dx, dy) = kMoveDx[k], kMoveDy[k]. Added to the step cost as
  // step length × cost; >= lethal_cost forbids the move.
  const float* directional_cost = nullptr;
  // Optional exit costs (width × height): every cell with exit_cost < lethal_cost is a goal, the
  // path ends at the one minimising g + exit_cost (e.g. the window edge, priced by the distance
  // still to go to a goal outside the window). With exit costs the search is Dijkstra (no
  // heuristic) and `goal` is ignored.
  const float* exit_cost = nullptr;
};

constexpr std::int32_t kMoveDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr std::int32_t kMoveDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

struct PlanResult {
  GridCell* cells = nullptr;  // the path from start to goal (points into the planner's buffer)
  const double* g_m = nullptr;  // per path cell: the cost from the start to it (as cost, metres-equivalent)
  std::int32_t length = 0;    // number of cells in the path
  double cost = 0.0;          // accumulated cost
  double length_m = 0.0;      // geometric length
  std::uint32_t expansions = 0;
  GridCell goal;              // the cell the path ends in (the chosen exit with exit costs)
};

class GridPlanner {
 public:
  Status init(InitArena& arena, std::int32_t max_cells);
  // Empty when the goal cannot be reached; InvalidArgument for a bad query.
  Status plan(const PlanQuery& query, PlanResult& result);

 private:
  bool heap_less(std::int32_t a, std::int32_t b) const;
  void heap_push_or_decrease(std::int32_t cell);
  std::int32_t heap_pop();
  // plan()'s expansion of one closed cell: relax its 8 neighbours (no corner cutting).
  void relax_neighbours(const PlanQuery& q, std::int32_t cur, std::int32_t n);
  // plan()'s output: the parent chain from `goal`, reversed into path_, with its length and `cost`.
  void write_path(const PlanQuery& q, std::int32_t goal, std::int32_t n, double cost, PlanResult& result);
  void sift_up(std::int32_t pos);
  void sift_down(std::int32_t pos);
  void heap_swap(std::int32_t i, std::int32_t j);

  std::int32_t max_cells_ = 0;
  double* g_ = nullptr;
  double* f_ = nullptr;
  std::int32_t* parent_ = nullptr;
  std::int32_t* heap_ = nullptr;      // heap of cell indices
  std::int32_t* heap_pos_ = nullptr;  // cell → position in heap, -1 not in heap
  std::uint8_t* closed_ = nullptr;
  GridCell* path_ = nullptr;
  double* path_g_ = nullptr;
  std::int32_t heap_size_ = 0;
};

}  // namespace slipnav
