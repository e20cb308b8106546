#pragma once
// The counting allocator proves "no heap after init". Linking slipnav_counting_alloc into a program
// interposes malloc/calloc/realloc/free/memalign (and so operator new, which calls malloc). Every
// allocation made by a thread that has been armed is counted for that thread and in a process
// total. Flight threads arm themselves once the topology's init completes; tests fail on a non-zero
// count. With SLIPNAV_HEAP_ABORT=1 in the environment (or set_abort_on_allocation(true)) the first
// counted allocation prints a backtrace and aborts, pointing at the offending line.
// Under AddressSanitizer the sanitizer's allocator hooks are used instead of interposition.
#include <cstdint>

namespace slipnav::heap {

void arm_this_thread();     // start counting this thread's allocations
void disarm_this_thread();  // stop counting (e.g. at shutdown, before logs are flushed)
bool this_thread_armed();
std::uint64_t this_thread_allocations();  // since this thread was first armed
std::uint64_t armed_allocations_total();  // all armed threads, all time
void reset_counts_for_tests();
void set_abort_on_allocation(bool abort_on_allocation);

// True when allocations really are being observed (the interposer is linked and working): arms,
// allocates once, checks the count moved, and restores the state. A test that trusts a zero count
// must first check this, or a missing interposer would make it pass vacuously.
bool counting_works();

// RAII helper for tests: arms on construction, disarms on destruction, reports the delta.
class ScopedCount {
 public:
  ScopedCount() : start_(this_thread_allocations()) { arm_this_thread(); }
  ~ScopedCount() { disarm_this_thread(); }
  ScopedCount(const ScopedCount&) = delete;
  ScopedCount& operator=(const ScopedCount&) = delete;
  std::uint64_t allocations() const { return this_thread_allocations() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace slipnav::heap
