#include "platform/os/Clock.hpp"

#include <cerrno>
#include <ctime>

namespace slipnav {

std::int64_t MonotonicClock::now_ns() const {
  timespec ts{};
  if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) return 0;
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void MonotonicClock::sleep_until_ns(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1000000000LL);
  // Absolute deadlines do not drift; EINTR (a signal) resumes the same deadline. Bounded retries.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc != EINTR) return;
  }
}

}  // namespace slipnav
