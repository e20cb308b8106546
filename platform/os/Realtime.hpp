#pragma once
// Real-time setup for the flight thread on the rover: SCHED_FIFO priority, mlockall and CPU
// affinity, each applied when permitted. A refusal (no CAP_SYS_NICE, no CAP_IPC_LOCK, a CPU that
// does not exist) is reported in the result and as a warning, and the program falls back to normal
// scheduling rather than failing: a desktop replay must still run.
#include <cstdint>

namespace slipnav {

struct RealtimeRequest {
  int fifo_priority = 0;  // 0 = leave the scheduling policy alone; 1..99 = SCHED_FIFO
  bool lock_memory = false;
  int cpu = -1;  // -1 = no affinity
};

struct RealtimeResult {
  bool fifo_applied = false;
  bool memory_locked = false;
  bool affinity_applied = false;
  int fifo_errno = 0;
  int mlock_errno = 0;
  int affinity_errno = 0;
};

// Applies to the calling thread (and, for mlockall, the process). Prints one warning line per
// refused request to stderr.
RealtimeResult apply_realtime(const RealtimeRequest& request);

}  // namespace slipnav
