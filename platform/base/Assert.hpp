#pragma once
// Invariant checks for flight code. A failed assertion is a software fault: it reports file and
// line on stderr and aborts (on the rover the process supervisor restarts the flight program).
// Assertions stay on in release builds: they guard invariants, not debugging conveniences.
#include <cstdio>
#include <cstdlib>

namespace slipnav {
[[noreturn]] inline void assertion_failed(const char* expr, const char* file, int line) {
  std::fprintf(stderr, "slipnav: assertion failed: %s at %s:%d\n", expr, file, line);
  std::abort();
}
}  // namespace slipnav

#define SLIPNAV_ASSERT(cond) \
  ((cond) ? static_cast<void>(0) : ::slipnav::assertion_failed(#cond, __FILE__, __LINE__))
