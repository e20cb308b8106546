#include "platform/os/Realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace slipnav {

RealtimeResult apply_realtime(const RealtimeRequest& request) {
  RealtimeResult result;
  if (request.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = request.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (rc == 0) {
      result.fifo_applied = true;
    } else {
      result.fifo_errno = rc;
      std::fprintf(stderr, "slipnav: warning: SCHED_FIFO priority %d refused (%s); running with normal scheduling\n",
                   request.fifo_priority, std::strerror(rc));
    }
  }
  if (request.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      result.memory_locked = true;
    } else {
      result.mlock_errno = errno;
      std::fprintf(stderr, "slipnav: warning: mlockall refused (%s); pages may be swapped\n", std::strerror(errno));
    }
  }
  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(request.cpu), &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc == 0) {
      result.affinity_applied = true;
    } else {
      result.affinity_errno = rc;
      std::fprintf(stderr, "slipnav: warning: CPU affinity to CPU %d refused (%s)\n", request.cpu, std::strerror(rc));
    }
  }
  return result;
}

}  // namespace slipnav
