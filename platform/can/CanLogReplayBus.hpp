#pragma once
// CanLogReplayBus: replays a candump -L log as a CanBus, deterministically on the simulated clock.
// The whole log is read at init into memory taken then (from the InitArena, sized from the file,
// bounded by a configured maximum, or into a caller's buffer); frames are parsed lazily, one line
// at a time. receive(out, deadline_ns) returns the next frame whose simulated stamp
// (log stamp + time offset) is <= deadline_ns, never a later one, and stamps it with that simulated
// time. Error frames in the log drive the bus state (as on SocketCAN) and are delivered only if
// asked. Malformed lines count as rx_errors, CAN FD lines as rx_dropped; both are reported as
// CanBusEvents with their line numbers (poll_event), as is time going backwards. send() accepts
// and counts frames (a log has no listener). No heap after open().
#include <cstddef>
#include <cstdint>

#include "platform/base/InitArena.hpp"
#include "platform/can/CanBus.hpp"
#include "platform/can/CanBusCommon.hpp"
#include "platform/can/CandumpLog.hpp"

namespace slipnav {

struct CanLogReplayConfig {
  std::int64_t time_offset_ns = 0;    // simulated time = log stamp + offset
  bool align_first_frame = false;     // instead: offset chosen so the first frame is at first_frame_ns
  std::int64_t first_frame_ns = 0;
  std::size_t max_bytes = 0;          // 0: the file's size; a larger file is refused (CapacityExceeded)
  const char* iface = nullptr;        // replay only this interface's frames (nullptr: every frame)
  bool deliver_error_frames = false;  // error frames also returned by receive()
};

class CanLogReplayBus final : public CanBus {
 public:
  static constexpr std::size_t kMaxLinesPerCall = 1024;  // bounds one receive() call's work

  // Reads path into memory taken from arena (during init).
  Status open(const char* path, InitArena& arena, const CanLogReplayConfig& config = {});
  // Reads path into buffer (capacity bytes, the caller's memory that outlives the bus).
  Status open(const char* path, char* buffer, std::size_t capacity, const CanLogReplayConfig& config = {});
  // Replays a log already in memory (not copied).
  Status open_memory(const char* data, std::size_t size, const CanLogReplayConfig& config = {});

  bool is_open() const { return data_ != nullptr; }
  // Every line consumed and no frame pending.
  bool finished() const { return !have_pending_ && reader_.at_end(); }
  std::int64_t time_offset_ns() const { return offset_ns_; }
  // Simulated time of the next frame to deliver (false when none is left). Parses ahead if needed.
  bool next_stamp_ns(std::int64_t& stamp_ns);
  std::size_t log_bytes() const { return size_; }
  const candump::ReaderStats& log_stats() const { return reader_.stats(); }
  std::uint64_t other_iface_frames() const { return other_iface_; }

  Status send(const CanFrame& frame) override;
  Status receive(CanFrame& out, std::int64_t deadline_ns) override;
  Status set_filters(const CanFilter* filters, std::size_t count) override { return filters_.set(filters, count); }
  CanBusState state() const override { return tracker_.state(); }
  const CanBusStats& stats() const override { return stats_; }
  bool poll_event(CanBusEvent& out) override { return events_.pop(out); }

 private:
  Status read_file(const char* path, char* buffer, std::size_t capacity, std::size_t& size);
  Status start(const CanLogReplayConfig& config);
  bool fill_pending();  // false when the log is exhausted or the line budget ran out
  void sync_stats();

  const char* data_ = nullptr;
  std::size_t size_ = 0;
  char iface_[candump::kIfaceCapacity] = {};
  bool filter_iface_ = false;
  bool deliver_errors_ = false;
  std::int64_t offset_ns_ = 0;
  candump::CandumpReader reader_;
  candump::Record pending_;
  bool have_pending_ = false;
  std::uint64_t other_iface_ = 0;
  std::uint64_t seen_malformed_ = 0;
  std::uint64_t seen_unsupported_ = 0;
  CanFilterSet filters_;
  CanStateTracker tracker_;
  CanBusStats stats_;
  CanBusEventQueue events_;
};

}  // namespace slipnav
