#pragma once
// StaticVector<T, N>: a vector with its storage inline (no heap ever). push_back on a full vector
// returns false instead of growing; callers count and report the refusal.
#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

#include "platform/base/Assert.hpp"

namespace slipnav {

template <typename T, std::size_t N>
class StaticVector {
 public:
  static_assert(N > 0, "StaticVector needs a capacity");
  StaticVector() = default;
  StaticVector(const StaticVector& other) { for (const T& v : other) (void)push_back(v); }
  StaticVector& operator=(const StaticVector& other) {
    if (this != &other) {
      clear();
      for (const T& v : other) (void)push_back(v);
    }
    return *this;
  }
  ~StaticVector() { clear(); }

  [[nodiscard]] bool push_back(const T& value) {
    if (size_ == N) return false;
    new (slot(size_)) T(value);
    ++size_;
    return true;
  }
  template <typename... Args>
  [[nodiscard]] bool emplace_back(Args&&... args) {
    if (size_ == N) return false;
    new (slot(size_)) T(std::forward<Args>(args)...);
    ++size_;
    return true;
  }
  void pop_back() {
    SLIPNAV_ASSERT(size_ > 0);
    --size_;
    slot(size_)->~T();
  }
  // Removes element i by moving the last one into its place (order not kept; O(1)).
  void swap_remove(std::size_t i) {
    SLIPNAV_ASSERT(i < size_, i, size_);
    if (i + 1 != size_) (*this)[i] = std::move((*this)[size_ - 1]);
    pop_back();
  }
  void clear() {
    while (size_ > 0) pop_back();
  }

  T& operator[](std::size_t i) { SLIPNAV_ASSERT(i < size_, i, size_); return *slot(i); }
  const T& operator[](std::size_t i) const { SLIPNAV_ASSERT(i < size_, i, size_); return *slot(i); }
  T& back() { SLIPNAV_ASSERT(size_ > 0); return *slot(size_ - 1); }
  T* begin() { return slot(0); }
  T* end() { return slot(0) + size_; }
  const T* begin() const { return slot(0); }
  const T* end() const { return slot(0) + size_; }
  T* data() { return slot(0); }
  const T* data() const { return slot(0); }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == N; }
  static constexpr std::size_t capacity() { return N; }

 private:
  // storage_ is alignas(T): the casts go through void* (no -Wcast-align on strict-alignment targets).
  T* slot(std::size_t i) { return std::launder(static_cast<T*>(static_cast<void*>(storage_))) + i; }
  const T* slot(std::size_t i) const {
    return std::launder(static_cast<const T*>(static_cast<const void*>(storage_))) + i;
  }

  // bugprone-sizeof-expression false positive for pointer element types (StaticVector<const X*, N>):
  // sizeof(T) is the element size wanted there, not a mistaken sizeof(pointer).
  // NOLINTNEXTLINE(bugprone-sizeof-expression)
  alignas(T) unsigned char storage_[sizeof(T) * N];
  std::size_t size_ = 0;
};

}  // namespace slipnav
