#pragma once
// ObjectPool<T, N>: N slots of T reserved inline, handed out and returned in O(1) through an
// intrusive free list of indices. acquire() on an empty pool returns nullptr (the caller reports it).
#include <array>
#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>

#include "platform/base/Assert.hpp"

namespace slipnav {

template <typename T, std::size_t N>
class ObjectPool {
 public:
  static_assert(N > 0 && N < 0xFFFFFFFFu, "ObjectPool capacity");
  ObjectPool() {
    for (std::size_t i = 0; i < N; ++i) next_free_[i] = static_cast<std::uint32_t>(i + 1);
  }
  ~ObjectPool() {
    for (std::size_t i = 0; i < N; ++i) {
      if (in_use_[i]) object(i)->~T();
    }
  }
  ObjectPool(const ObjectPool&) = delete;
  ObjectPool& operator=(const ObjectPool&) = delete;

  template <typename... Args>
  T* acquire(Args&&... args) {
    if (free_head_ == kEnd) return nullptr;
    const std::uint32_t i = free_head_;
    free_head_ = next_free_[i];
    in_use_[i] = true;
    ++used_;
    return new (object(i)) T(std::forward<Args>(args)...);
  }
  void release(T* p) {
    const std::size_t i = index_of(p);
    SLIPNAV_ASSERT(in_use_[i]);  // double release is a fault
    p->~T();
    in_use_[i] = false;
    next_free_[i] = free_head_;
    free_head_ = static_cast<std::uint32_t>(i);
    --used_;
  }
  std::size_t index_of(const T* p) const {
    const auto* base = static_cast<const T*>(static_cast<const void*>(storage_));
    SLIPNAV_ASSERT(p >= base && p < base + N, p, base);
    return static_cast<std::size_t>(p - base);
  }
  std::size_t used() const { return used_; }
  std::size_t available() const { return N - used_; }
  static constexpr std::size_t capacity() { return N; }

 private:
  static constexpr std::uint32_t kEnd = static_cast<std::uint32_t>(N);
  T* object(std::size_t i) { return std::launder(static_cast<T*>(static_cast<void*>(storage_))) + i; }

  alignas(T) unsigned char storage_[sizeof(T) * N];
  std::array<std::uint32_t, N> next_free_{};
  std::array<bool, N> in_use_{};
  std::uint32_t free_head_ = 0;
  std::size_t used_ = 0;
};

}  // namespace slipnav
