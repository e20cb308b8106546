#pragma once
// InitArena: the one place runtime-sized memory comes from. At init the topology reserves one block
// (aligned_alloc, once); components carve their configured buffers (image planes, map cells, receptive
// fields) out of it with take<T>(n). After seal() any take() is a fault, so memory cannot be taken
// on the periodic path. The arena reports how much each component took.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

#include "platform/base/Assert.hpp"

namespace slipnav {

class InitArena {
 public:
  InitArena() = default;
  ~InitArena() { std::free(base_); }
  InitArena(const InitArena&) = delete;
  InitArena& operator=(const InitArena&) = delete;

  // Reserves capacity_bytes once. Returns false if already reserved or malloc fails.
  bool reserve(std::size_t capacity_bytes) {
    if (base_ != nullptr || capacity_bytes == 0) return false;
    const std::size_t rounded = (capacity_bytes + 63) / 64 * 64;  // aligned_alloc needs a multiple
    base_ = static_cast<unsigned char*>(std::aligned_alloc(64, rounded));
    if (base_ == nullptr) return false;
    std::memset(base_, 0, capacity_bytes);  // touch every page now, not on the periodic path
    capacity_ = capacity_bytes;
    return true;
  }
  // n value-initialised Ts, 64-byte aligned; nullptr when the arena is exhausted (init must fail).
  template <typename T>
  T* take(std::size_t n) {
    SLIPNAV_ASSERT(!sealed_);  // memory is taken at init only
    if (base_ == nullptr) return nullptr;
    const std::size_t align = alignof(T) > 64 ? alignof(T) : 64;
    const std::size_t start = (used_ + align - 1) / align * align;
    const std::size_t bytes = sizeof(T) * n;
    if (start > capacity_ || bytes > capacity_ - start) {
      ++failed_takes_;
      return nullptr;
    }
    used_ = start + bytes;
    // The offset is aligned for T (above): the cast through void* says so to -Wcast-align.
    T* p = static_cast<T*>(static_cast<void*>(base_ + start));
    for (std::size_t i = 0; i < n; ++i) new (p + i) T();
    return p;
  }
  void seal() { sealed_ = true; }
  bool sealed() const { return sealed_; }
  std::size_t used_bytes() const { return used_; }
  std::size_t capacity_bytes() const { return capacity_; }
  std::uint32_t failed_takes() const { return failed_takes_; }

 private:
  unsigned char* base_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  std::uint32_t failed_takes_ = 0;
  bool sealed_ = false;
};

}  // namespace slipnav
