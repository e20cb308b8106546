#pragma once
// CanLogRecorder writes frames as a candump -L log through a fixed buffer (taken at init): record()
// formats a line into the buffer and writes the buffer out (write(2), no stdio, no heap) only when
// the next line would not fit; close() (and the destructor) flush the rest, so a clean shutdown
// never loses a frame. If the file cannot be written the bytes stay buffered (retried on the next
// flush) and only lines that no longer fit are counted as lost. A log it writes replays through
// CanLogReplayBus byte-identically (frames keep their microsecond stamps).
//
// RecordingCanBus wraps any CanBus: every frame received from it or sent through it is recorded
// (received frames under rx_iface, sent frames under tx_iface, sent frames stamped with the clock
// when one is given) and the wrapped bus behaves exactly as before.
#include <cstddef>
#include <cstdint>

#include "platform/base/InitArena.hpp"
#include "platform/can/CanBus.hpp"
#include "platform/can/CandumpLog.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav {

struct CanLogRecorderStats {
  std::uint64_t frames = 0;         // lines accepted into the buffer
  std::uint64_t bytes_written = 0;  // reached the file
  std::uint64_t flushes = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t frames_lost = 0;    // no room even after a flush (file not writable)
  std::uint64_t format_errors = 0;  // frame or interface name not representable
};

class CanLogRecorder {
 public:
  static constexpr std::size_t kDefaultBufferBytes = 64 * 1024;
  static constexpr std::size_t kMinBufferBytes = candump::kMaxLineChars;

  CanLogRecorder() = default;
  ~CanLogRecorder() { (void)close(); }
  CanLogRecorder(const CanLogRecorder&) = delete;
  CanLogRecorder& operator=(const CanLogRecorder&) = delete;

  // Creates/truncates path; the buffer comes from the arena or the caller (>= kMinBufferBytes).
  Status open(const char* path, InitArena& arena, std::size_t buffer_bytes = kDefaultBufferBytes);
  Status open(const char* path, char* buffer, std::size_t buffer_bytes);
  // Writes into an already open descriptor (owned from now on: closed by close()).
  Status open_fd(int fd, char* buffer, std::size_t buffer_bytes);

  Status record(const CanFrame& frame, const char* iface);
  Status flush();
  Status close();  // flush, fsync, close; safe to call twice
  bool is_open() const { return fd_ >= 0; }
  std::size_t buffered_bytes() const { return used_; }
  const CanLogRecorderStats& stats() const { return stats_; }

 private:
  int fd_ = -1;
  char* buffer_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  CanLogRecorderStats stats_;
};

class RecordingCanBus final : public CanBus {
 public:
  RecordingCanBus(CanBus& inner, CanLogRecorder& recorder, const char* rx_iface = "can0",
                  const char* tx_iface = nullptr, Clock* clock = nullptr)
      : inner_(inner), recorder_(recorder), rx_iface_(rx_iface), tx_iface_(tx_iface == nullptr ? rx_iface : tx_iface),
        clock_(clock) {}

  Status send(const CanFrame& frame) override;
  Status receive(CanFrame& out, std::int64_t deadline_ns) override;
  Status set_filters(const CanFilter* filters, std::size_t count) override { return inner_.set_filters(filters, count); }
  CanBusState state() const override { return inner_.state(); }
  const CanBusStats& stats() const override { return inner_.stats(); }
  bool poll_event(CanBusEvent& out) override { return inner_.poll_event(out); }
  std::uint64_t record_failures() const { return record_failures_; }

 private:
  CanBus& inner_;
  CanLogRecorder& recorder_;
  const char* rx_iface_;
  const char* tx_iface_;
  Clock* clock_;
  std::uint64_t record_failures_ = 0;
};

}  // namespace slipnav
