#pragma once
// CostToGoMemory: what the planner found the rest of the way to cost from the places the rover
// has been (the learned heuristic of real-time search, LRTA*: Korf 1990). The planner sees a
// rover-centred window only and prices the way beyond its edge by the straight-line distance at
// the unknown-cell rate; a place the rover left scrolls out of the window and is forgotten, so a
// route it tried and found expensive looks cheap again from afar, and the rover went back and
// forth between two such routes for minutes (docs/planning.md, dune-crossing seed 21). Each
// replan raises the value of every place on its path to the cost still to go from there (a
// value only rises, as LRTA*'s: a loop raises it every time round until another way is
// cheaper); a window-edge exit near a remembered place costs at least its value less the
// distance between them (bound_near).
// Storage: a torus of side × side coarse cells (cell_m) over the world, each slot tagged with its
// cell so that a far place aliasing onto a slot replaces it (bounded memory: the newest place
// wins). From the InitArena at init; record/lookup are O(1) and allocate nothing.
#include <cstdint>

#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

class CostToGoMemory {
 public:
  // side <= 0: disabled (records nothing, remembers nothing). InvalidArgument for a bad cell size.
  Status init(InitArena& arena, std::int32_t side, double cell_m);
  bool enabled() const { return slots_ != nullptr; }
  // The place's value becomes max(value, cost_m). Non-finite positions or costs are ignored (false).
  bool raise(double x_m, double y_m, double cost_m);
  bool lookup(double x_m, double y_m, double& cost_m) const;
  // A lower bound from the remembered places around (x, y) (its coarse cell and the 8 around it):
  // max over them of value − distance to the place's cell centre (a move costs at least its
  // length), so an exit beside the rover's track is not a way round the memory. False: none.
  bool bound_near(double x_m, double y_m, double& cost_m) const;
  std::uint32_t places() const { return places_; }

 private:
  struct Slot {
    std::int32_t cx = 0, cy = 0;
    float cost_m = 0.0f;
    bool used = false;
  };
  bool coarse(double x_m, double y_m, std::int32_t& cx, std::int32_t& cy) const;
  std::int32_t slot_of(std::int32_t cx, std::int32_t cy) const;

  Slot* slots_ = nullptr;
  std::int32_t side_ = 0;
  double cell_m_ = 1.0;
  std::uint32_t places_ = 0;  // slots in use
};

}  // namespace slipnav
