#pragma once
// Typed topics between components (after PX4's uORB Publication / Subscription, F Prime's typed
// ports): the topology connects a publisher's Topic to its readers' Subscriptions, so no
// component holds a reference to another concrete component.
//
//   Topic<T>            fixed storage for the latest value, its stamp and a sequence number; one
//                       writer (the component that owns it), any number of readers on the same
//                       thread (the flight thread). publish() is a copy, never an allocation.
//   Subscription<T>     a reader's cursor: updated() says whether a value was published since it
//                       last looked, update(out) copies it and moves the cursor (PX4's copy-only-
//                       when-updated). An unconnected subscription never reports an update.
//   RecordChannel<T,N>  outputs that must not be lost between a component and the ground writer or
//                       the next stage: a bounded lock-free SPSC queue whose overflow is counted
//                       (the writer never blocks; the count goes to telemetry and summary.json).
#include <cstddef>
#include <cstdint>

#include "components/framework/SpscQueue.hpp"

namespace slipnav {

template <typename T>
class Topic {
 public:
  void publish(const T& value, std::int64_t stamp_ns) {
    value_ = value;
    stamp_ns_ = stamp_ns;
    ++sequence_;
  }
  const T& latest() const { return value_; }    // default-constructed until the first publish
  std::int64_t stamp_ns() const { return stamp_ns_; }
  std::uint64_t sequence() const { return sequence_; }  // 0: never published

 private:
  T value_{};
  std::int64_t stamp_ns_ = 0;
  std::uint64_t sequence_ = 0;
};

template <typename T>
class Subscription {
 public:
  Subscription() = default;
  explicit Subscription(const Topic<T>& topic) : topic_(&topic) {}
  void subscribe(const Topic<T>& topic) {
    topic_ = &topic;
    seen_ = 0;
  }
  bool connected() const { return topic_ != nullptr; }
  bool updated() const { return topic_ != nullptr && topic_->sequence() != seen_; }
  // Copies the value when it changed since the last update(); false (out untouched) otherwise.
  bool update(T& out) {
    if (!updated()) return false;
    out = topic_->latest();
    seen_ = topic_->sequence();
    return true;
  }
  // The latest value whether or not it changed (a default T when unconnected or never published).
  const T& get() const { return topic_ != nullptr ? topic_->latest() : empty_; }
  std::uint64_t sequence_seen() const { return seen_; }

 private:
  const Topic<T>* topic_ = nullptr;
  std::uint64_t seen_ = 0;
  T empty_{};
};

template <typename T, std::size_t N>
class RecordChannel {
 public:
  static constexpr std::size_t kCapacity = N;
  // Writer side: false (and counted in dropped()) when the reader has fallen N records behind.
  bool publish(const T& record) { return queue_.try_push(record); }
  // Reader side: oldest first.
  bool pop(T& out) { return queue_.try_pop(out); }
  std::uint64_t dropped() const { return queue_.dropped(); }

 private:
  SpscQueue<T, N> queue_;
};

}  // namespace slipnav
