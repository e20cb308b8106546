#include "platform/camera/StereoPairer.hpp"

namespace slipnav::camera {

int StereoPairer::free_slot(Side s) const {
  const int i = idx(s);
  for (int slot = 0; slot < kSideSlots; ++slot) {
    bool used = false;
    for (int k = 0; k < count_[i]; ++k) used = used || pending_[i][k].slot == slot;
    if (!used) return slot;
  }
  return -1;  // unreachable: at most kSideSlots - 1 pending
}

void StereoPairer::drop_front(int side, int n) {
  if (n <= 0) return;
  if (n > count_[side]) n = count_[side];
  for (int k = n; k < count_[side]; ++k) pending_[side][k - n] = pending_[side][k];
  count_[side] -= n;
  unpaired_[side] += static_cast<std::uint64_t>(n);
}

void StereoPairer::drop_side(Side s) { drop_front(idx(s), count_[idx(s)]); }

void StereoPairer::reset_side(Side s) {
  drop_side(s);
  has_last_[idx(s)] = false;
}

StereoPairer::Pair StereoPairer::add(Side s, int slot, std::int64_t stamp_ns) {
  Pair out;
  const int me = idx(s), other = 1 - me;
  if (slot < 0 || slot >= kSideSlots || (has_last_[me] && stamp_ns <= last_stamp_[me]) ||
      (has_pair_ && s == Side::Left && stamp_ns <= last_pair_ns_)) {
    ++regressions_[me];
    return out;
  }
  has_last_[me] = true;
  last_stamp_[me] = stamp_ns;
  // The closest pending frame of the other side within the tolerance.
  int best = -1;
  std::int64_t best_abs = 0;
  for (int k = 0; k < count_[other]; ++k) {
    const std::int64_t d = stamp_ns - pending_[other][k].stamp_ns;
    const std::int64_t a = d < 0 ? -d : d;
    const std::int64_t left_stamp = s == Side::Left ? stamp_ns : pending_[other][k].stamp_ns;
    if (a <= tolerance_ns_ && (!has_pair_ || left_stamp > last_pair_ns_) && (best < 0 || a < best_abs)) {
      best = k;
      best_abs = a;
    }
  }
  if (best >= 0) {
    const Entry o = pending_[other][best];
    drop_front(other, best);  // older frames of the other side can no longer pair
    for (int k = 1; k < count_[other]; ++k) pending_[other][k - 1] = pending_[other][k];
    --count_[other];
    drop_side(s);  // older frames of this side would give a pair older than this one
    out.paired = true;
    out.left_slot = s == Side::Left ? slot : o.slot;
    out.right_slot = s == Side::Left ? o.slot : slot;
    out.stamp_ns = s == Side::Left ? stamp_ns : o.stamp_ns;
    out.skew_ns = s == Side::Left ? stamp_ns - o.stamp_ns : o.stamp_ns - stamp_ns;
    last_pair_ns_ = out.stamp_ns;
    has_pair_ = true;
    ++pairs_;
    return out;
  }
  // No match: frames of the other side more than the tolerance older than this one are dead
  // (this side's later frames are later still); so are this side's frames the other side's newest
  // has passed by more than the tolerance.
  int dead = 0;
  while (dead < count_[other] && pending_[other][dead].stamp_ns < stamp_ns - tolerance_ns_) ++dead;
  drop_front(other, dead);
  if (has_last_[other]) {
    dead = 0;
    while (dead < count_[me] && pending_[me][dead].stamp_ns < last_stamp_[other] - tolerance_ns_) ++dead;
    drop_front(me, dead);
  }
  if (count_[me] == kSideSlots - 1) drop_front(me, 1);
  pending_[me][count_[me]++] = Entry{slot, stamp_ns};
  return out;
}

}  // namespace slipnav::camera
