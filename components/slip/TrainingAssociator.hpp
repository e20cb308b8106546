#pragma once
// TrainingAssociator: learning from the rover's own experience, without human labels (thesis
// §2.6, docs/science.md §6). When the map sees a cell from a distance it stores, keyed by the world
// cell, what the map held there at that time: the terrain class distribution and the cell's plane
// gradient (dz/dx, dz/dy: independent of the heading it was seen from). When the rover later drives
// over the cell (its position at the end of a measured step), the stored evidence is paired with
// the slip measured on that step: one TrainingExample for the SlipRegressor, its pitch and roll
// those of the gradient along the heading the step was driven on (slip depends on the slope along
// the direction of travel).
// Policy: only observations made from at least min_range_m are stored (a cell seen from nearby is
// not what the predictor will see); a newer such observation replaces an older one; entries older
// than max_age_ns are treated as free. An entry may pair with several steps (each one a new slip
// measurement of the same cell).
// Storage: open addressing (linear probing, at most max_probe slots) in a power-of-two table taken
// from the InitArena. A full neighbourhood refuses the observation (counted). No allocation after init.
#include <cstddef>
#include <cstdint>

#include "components/interfaces/Slip.hpp"
#include "components/interfaces/Terrain.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/Status.hpp"

namespace slipnav {

struct TrainingAssociatorConfig {
  double cell_size_m = 0.4;
  std::uint32_t capacity = 4096;           // rounded up to a power of two
  float min_range_m = 2.0f;
  std::int64_t max_age_ns = 600000000000;  // 10 min
  std::uint32_t max_probe = 32;
};

class TrainingAssociator {
 public:
  Status init(const TrainingAssociatorConfig& config, InitArena& arena);

  // Stores the map's evidence for the cell containing (x, y). Ok, Empty (too close: ignored),
  // CapacityExceeded (no free slot nearby: counted), BadData (non-finite / invalid classes).
  Status remember(double x_world_m, double y_world_m, const ClassDistribution& classes, double gradient_x,
                  double gradient_y, float range_m, std::int64_t stamp_ns);
  // Pairs a valid measured step with the evidence of the cell under the rover. Ok (out filled),
  // Empty (nothing stored for that cell), BadData (invalid measurement).
  Status associate(const SlipMeasurement& step, TrainingExample& out);

  std::size_t capacity() const { return capacity_; }
  std::size_t stored() const { return stored_; }
  std::uint64_t remembered() const { return remembered_; }
  std::uint64_t refused_full() const { return refused_full_; }
  std::uint64_t paired() const { return paired_; }
  std::uint64_t unmatched() const { return unmatched_; }
  std::uint64_t bad_inputs() const { return bad_; }

 private:
  struct Entry {
    std::int64_t key = 0;
    std::int64_t stamp_ns = 0;
    bool occupied = false;
    float range_m = 0.0f;
    ClassDistribution classes{};
    double gradient_x = 0.0, gradient_y = 0.0;
  };
  bool cell_of(double x, double y, std::int32_t& cx, std::int32_t& cy) const;
  static std::int64_t key_of(std::int32_t cx, std::int32_t cy) {
    return static_cast<std::int64_t>((static_cast<std::uint64_t>(static_cast<std::uint32_t>(cx)) << 32) |
                                     static_cast<std::uint32_t>(cy));
  }
  std::size_t home(std::int64_t key) const;
  bool expired(const Entry& e, std::int64_t now_ns) const { return now_ns - e.stamp_ns > config_.max_age_ns; }

  TrainingAssociatorConfig config_{};
  Entry* table_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t stored_ = 0;
  std::uint64_t remembered_ = 0, refused_full_ = 0, paired_ = 0, unmatched_ = 0, bad_ = 0;
};

}  // namespace slipnav
