#pragma once
// The ports through which other members use the terrain index (components/patch_index/MapCellIndex):
// the perception stage hands it each finished frame's left image (ViewSink), the slip predictor
// asks for terrain ahead and reads what is known (CellTerrainQuery). A member holds the port, never
// the index itself; FlightSystem connects the two (docs/architecture.md, "Ports").
#include <cstdint>

#include "components/interfaces/Image.hpp"
#include "components/interfaces/Terrain.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

enum class CellTerrainState : std::uint8_t {
  Unknown = 0,      // never asked / nothing yet
  Classified,       // classes valid
  NoView,           // no still-valid image sees the cell (or it has no height)
  Obstacle,         // the map flags the cell: not processed
  OutOfMap,
  NeedsBudget,      // asked, but this cycle's budget is spent: ask again / keep processing
  ClassifierFailed,
};

struct CellTerrain {
  ClassDistribution classes;
  CellTerrainState state = CellTerrainState::Unknown;
  ImageHandle view;          // the image the classes came from
  float range_m = 0;
  float footprint_px2 = 0;
  std::int32_t patch_px = 0;  // side of the patch that was classified
  std::uint16_t looks = 0;    // classifications of this cell (1 + re-looks)
  bool provisional = false;   // decided early (PatchClassifier::last_provisional()): look again from a better view
};

// A sink of camera views: the image is queued for projection into the map (no work now).
// CapacityExceeded when the queue is full, InvalidArgument on an invalid handle; both counted by the sink.
class ViewSink {
 public:
  virtual ~ViewSink() = default;
  virtual Status add_view(const ImageHandle& handle) = 0;
};

// Terrain of the map's cells, classified lazily as the index's budget allows.
class CellTerrainQuery {
 public:
  virtual ~CellTerrainQuery() = default;
  // Starts (or replaces) the query of every cell whose centre lies in [x0, x1] x [y0, y1] (world, m).
  virtual void query_region(double x0_m, double y0_m, double x1_m, double y1_m) = 0;
  // Starts (or replaces) a nearest-first query around (x, y) (world, m).
  virtual void query_nearest(double x_m, double y_m) = 0;
  virtual bool region_active() const = 0;
  // What is known of a cell (ElevationMap storage index), no work.
  virtual CellTerrain cached(std::int32_t cell) const = 0;
};

}  // namespace slipnav
