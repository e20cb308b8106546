#pragma once
// RingBuffer<T, N>: the last N values, oldest overwritten when full (single thread). Used for
// event logs, recent samples and averaging windows. T must be default-constructible and copyable.
#include <array>
#include <cstddef>
#include <cstdint>

#include "platform/base/Assert.hpp"

namespace slipnav {

template <typename T, std::size_t N>
class RingBuffer {
 public:
  static_assert(N > 0, "RingBuffer needs a capacity");
  // Appends; when full, the oldest is overwritten and counted.
  void push(const T& value) {
    items_[head_] = value;
    head_ = (head_ + 1) % N;
    if (size_ < N) {
      ++size_;
    } else {
      ++overwritten_;
    }
  }
  // Removes and returns the oldest; false when empty.
  bool pop(T& out) {
    if (size_ == 0) return false;
    out = items_[tail()];
    --size_;
    return true;
  }
  // i = 0 is the oldest kept value.
  const T& operator[](std::size_t i) const {
    SLIPNAV_ASSERT(i < size_, i, size_);
    return items_[(tail() + i) % N];
  }
  const T& newest() const { SLIPNAV_ASSERT(size_ > 0); return items_[(head_ + N - 1) % N]; }
  void clear() { size_ = 0; head_ = 0; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == N; }
  std::uint64_t overwritten() const { return overwritten_; }
  static constexpr std::size_t capacity() { return N; }

 private:
  std::size_t tail() const { return (head_ + N - size_) % N; }
  std::array<T, N> items_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  std::uint64_t overwritten_ = 0;
};

}  // namespace slipnav
