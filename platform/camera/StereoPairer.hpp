#pragma once
// StereoPairer: matches left and right frames by timestamp (pure logic, no clock, no threads).
// Each side owns kSideSlots converted frames; a frame waits "pending" until a frame of the other
// side lies within the tolerance. The pair handed over carries the left stamp; pair stamps rise
// strictly. A pending frame is dropped (counted unpaired) as soon as it can no longer match:
//   - a newer frame of its own side was paired (a pair older than the last one would go backwards),
//   - the other side's newest stamp is already more than the tolerance past it (the other side's
//     later frames only get later),
//   - its side is full (the oldest goes first: one camera running alone never blocks).
// A stamp that does not rise on its side is refused (counted): a stale frame is never paired.
// Callers serialise add() (the camera threads hold one lock); free_slot() tells a side where to
// convert its next frame.
#include <cstdint>

namespace slipnav::camera {

enum class Side : std::uint8_t { Left = 0, Right = 1 };

class StereoPairer {
 public:
  static constexpr int kSideSlots = 4;  // per side: kSideSlots - 1 pending + 1 being written

  explicit StereoPairer(std::int64_t tolerance_ns = 5000000) : tolerance_ns_(tolerance_ns) {}
  void set_tolerance_ns(std::int64_t t) { tolerance_ns_ = t; }
  std::int64_t tolerance_ns() const { return tolerance_ns_; }

  // A side slot not pending (always exists: at most kSideSlots - 1 are pending).
  int free_slot(Side s) const;

  struct Pair {
    bool paired = false;
    int left_slot = -1;
    int right_slot = -1;
    std::int64_t stamp_ns = 0;  // the left frame's stamp
    std::int64_t skew_ns = 0;   // left minus right
  };
  // A frame of side s, converted into `slot`, stamped stamp_ns. The result says whether it
  // completed a pair; the pair's slots stay the caller's until the next add() of that side.
  Pair add(Side s, int slot, std::int64_t stamp_ns);
  // Forgets every pending frame of one side (a camera lost: its frames are counted unpaired).
  void drop_side(Side s);
  // Forgets the side's last stamp (a reconnected camera may restart its clock).
  void reset_side(Side s);

  std::uint64_t pairs() const { return pairs_; }
  std::uint64_t unpaired(Side s) const { return unpaired_[idx(s)]; }
  std::uint64_t stamp_regressions(Side s) const { return regressions_[idx(s)]; }
  int pending(Side s) const { return count_[idx(s)]; }

 private:
  struct Entry {
    int slot;
    std::int64_t stamp_ns;
  };
  static int idx(Side s) { return static_cast<int>(s); }
  void drop_front(int side, int n);  // drops the n oldest pending of side (counted unpaired)

  std::int64_t tolerance_ns_;
  Entry pending_[2][kSideSlots - 1] = {};  // oldest first
  int count_[2] = {0, 0};
  bool has_last_[2] = {false, false};
  std::int64_t last_stamp_[2] = {0, 0};
  std::int64_t last_pair_ns_ = 0;
  bool has_pair_ = false;
  std::uint64_t pairs_ = 0;
  std::uint64_t unpaired_[2] = {0, 0};
  std::uint64_t regressions_[2] = {0, 0};
};

}  // namespace slipnav::camera
