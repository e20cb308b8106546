#include "platform/alloc/CountingAllocator.hpp"

#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

#if defined(__SANITIZE_ADDRESS__)
#define SLIPNAV_HEAP_HOOKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SLIPNAV_HEAP_HOOKS 1
#endif
#endif

#if defined(SLIPNAV_HEAP_HOOKS)
// Declared by the sanitizer runtime (sanitizer/allocator_interface.h ships with clang, not gcc).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
#endif

namespace {

// Plain PODs with static TLS: reading them never allocates.
thread_local bool t_armed = false;
thread_local bool t_in_report = false;
thread_local std::uint64_t t_count = 0;
std::atomic<std::uint64_t> g_total{0};
std::atomic<bool> g_abort{false};
std::atomic<bool> g_env_read{false};

void report_and_abort() {
  t_in_report = true;
  static const char kMsg[] = "slipnav: heap allocation on an armed flight thread after init; backtrace:\n";
  ssize_t ignored = write(STDERR_FILENO, kMsg, sizeof(kMsg) - 1);
  (void)ignored;
  void* frames[64];
  const int n = backtrace(frames, 64);
  backtrace_symbols_fd(frames, n, STDERR_FILENO);
  std::abort();
}

inline void note_allocation() {
  if (!t_armed || t_in_report) return;
  ++t_count;
  g_total.fetch_add(1, std::memory_order_relaxed);
  if (g_abort.load(std::memory_order_relaxed)) report_and_abort();
}

#if defined(SLIPNAV_HEAP_HOOKS)
void sanitizer_malloc_hook(const volatile void*, std::size_t) { note_allocation(); }
void sanitizer_free_hook(const volatile void*) {}
std::atomic<bool> g_hooks_installed{false};
#endif

}  // namespace

#if !defined(SLIPNAV_HEAP_HOOKS)
// glibc's own entry points: the interposers count, then forward.
extern "C" {
void* __libc_malloc(std::size_t size);
void __libc_free(void* ptr);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void* __libc_valloc(std::size_t size);
void* __libc_pvalloc(std::size_t size);

void* malloc(std::size_t size) {
  note_allocation();
  return __libc_malloc(size);
}
void free(void* ptr) { __libc_free(ptr); }
void* calloc(std::size_t n, std::size_t size) {
  note_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* ptr, std::size_t size) {
  note_allocation();
  return __libc_realloc(ptr, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
// Page-aligned legacy entry points: glibc's valloc/pvalloc do not go through malloc, so without
// these an allocation through them would not be counted.
void* valloc(std::size_t size) {
  note_allocation();
  return __libc_valloc(size);
}
void* pvalloc(std::size_t size) {
  note_allocation();
  return __libc_pvalloc(size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  note_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr && size != 0) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
#endif

namespace slipnav::heap {

void arm_this_thread() {
  if (!g_env_read.exchange(true)) {
    const char* env = std::getenv("SLIPNAV_HEAP_ABORT");
    if (env != nullptr && std::strcmp(env, "1") == 0) g_abort.store(true);
  }
  {
    // backtrace() loads libgcc lazily (which allocates): do it once now, not in the report.
    void* frames[2];
    (void)backtrace(frames, 2);
  }
#if defined(SLIPNAV_HEAP_HOOKS)
  if (!g_hooks_installed.exchange(true)) {
    (void)__sanitizer_install_malloc_and_free_hooks(sanitizer_malloc_hook, sanitizer_free_hook);
  }
#endif
  t_armed = true;
}

void disarm_this_thread() { t_armed = false; }
bool this_thread_armed() { return t_armed; }
std::uint64_t this_thread_allocations() { return t_count; }
std::uint64_t armed_allocations_total() { return g_total.load(); }
void reset_counts_for_tests() {
  t_count = 0;
  g_total.store(0);
}
void set_abort_on_allocation(bool abort_on_allocation) { g_abort.store(abort_on_allocation); }

bool counting_works() {
  const bool was_armed = t_armed;
  const bool was_abort = g_abort.exchange(false);
  const std::uint64_t before = t_count;
  const std::uint64_t total_before = g_total.load();
  arm_this_thread();
  void* volatile p = std::malloc(24);
  t_armed = was_armed;
  std::free(p);
  const bool moved = t_count > before;
  t_count = before;
  g_total.store(total_before);
  g_abort.store(was_abort);
  return moved;
}

}  // namespace slipnav::heap
