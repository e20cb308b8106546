#include "platform/can/CanLogReplayBus.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace slipnav {
namespace {

bool file_size(const char* path, std::size_t& size) {
  struct stat st;
  if (path == nullptr || ::stat(path, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size < 0) return false;
  size = static_cast<std::size_t>(st.st_size);
  return true;
}

}  // namespace

Status CanLogReplayBus::read_file(const char* path, char* buffer, std::size_t capacity, std::size_t& size) {
  size = 0;
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::IoError;
  Status status = Status::Ok;
  for (;;) {
    if (size == capacity) {
      char extra = 0;
      const ssize_t n = ::read(fd, &extra, 1);
      if (n > 0) status = Status::CapacityExceeded;
      break;
    }
    const ssize_t n = ::read(fd, buffer + size, capacity - size);
    if (n < 0) {
      if (errno == EINTR) continue;
      status = Status::IoError;
      break;
    }
    if (n == 0) break;
    size += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return status;
}

Status CanLogReplayBus::open(const char* path, InitArena& arena, const CanLogReplayConfig& config) {
  if (is_open()) return Status::AlreadyInitialized;
  std::size_t bytes = 0;
  if (!file_size(path, bytes)) return Status::IoError;
  if (config.max_bytes != 0 && bytes > config.max_bytes) return Status::CapacityExceeded;
  char* buffer = arena.take<char>(bytes == 0 ? 1 : bytes);
  if (buffer == nullptr) return Status::CapacityExceeded;
  return open(path, buffer, bytes, config);
}

Status CanLogReplayBus::open(const char* path, char* buffer, std::size_t capacity, const CanLogReplayConfig& config) {
  if (is_open()) return Status::AlreadyInitialized;
  if (path == nullptr || (buffer == nullptr && capacity > 0)) return Status::InvalidArgument;
  if (config.max_bytes != 0 && capacity > config.max_bytes) capacity = config.max_bytes;
  std::size_t size = 0;
  const Status s = read_file(path, buffer, capacity, size);
  if (s != Status::Ok) return s;
  return open_memory(buffer == nullptr ? "" : buffer, size, config);
}

Status CanLogReplayBus::open_memory(const char* data, std::size_t size, const CanLogReplayConfig& config) {
  if (is_open()) return Status::AlreadyInitialized;
  if (data == nullptr) return Status::InvalidArgument;
  data_ = data;
  size_ = size;
  return start(config);
}

Status CanLogReplayBus::start(const CanLogReplayConfig& config) {
  filter_iface_ = config.iface != nullptr;
  if (filter_iface_) {
    const std::size_t n = std::strlen(config.iface);
    if (n == 0 || n >= candump::kIfaceCapacity) {
      data_ = nullptr;
      return Status::InvalidArgument;
    }
    std::memcpy(iface_, config.iface, n + 1);
  }
  deliver_errors_ = config.deliver_error_frames;
  offset_ns_ = config.time_offset_ns;
  if (config.align_first_frame) {
    // Find the first frame (of the selected interface) without disturbing the real reader.
    candump::CandumpReader probe;
    probe.reset(data_, size_);
    candump::Record r;
    offset_ns_ = 0;
    for (;;) {
      const Status s = probe.next(r, nullptr, size_ + 1);
      if (s != Status::Ok) break;
      if (filter_iface_ && std::strcmp(r.iface, iface_) != 0) continue;
      offset_ns_ = config.first_frame_ns - r.frame.stamp_ns;
      break;
    }
  }
  reader_.reset(data_, size_);
  have_pending_ = false;
  seen_malformed_ = 0;
  seen_unsupported_ = 0;
  return Status::Ok;
}

void CanLogReplayBus::sync_stats() {
  stats_.rx_errors += reader_.stats().malformed - seen_malformed_;
  seen_malformed_ = reader_.stats().malformed;
  // CAN FD lines cannot be delivered on a classic bus: lost on reception.
  stats_.rx_dropped += reader_.stats().unsupported - seen_unsupported_;
  seen_unsupported_ = reader_.stats().unsupported;
}

bool CanLogReplayBus::fill_pending() {
  if (have_pending_) return true;
  if (data_ == nullptr) return false;
  const Status s = reader_.next(pending_, &events_, kMaxLinesPerCall);
  sync_stats();
  if (s != Status::Ok) return false;
  pending_.frame.stamp_ns += offset_ns_;
  have_pending_ = true;
  return true;
}

bool CanLogReplayBus::next_stamp_ns(std::int64_t& stamp_ns) {
  for (std::size_t i = 0; i < kMaxLinesPerCall; ++i) {
    if (!fill_pending()) return false;
    if (filter_iface_ && std::strcmp(pending_.iface, iface_) != 0) {
      have_pending_ = false;
      ++other_iface_;
      continue;
    }
    stamp_ns = pending_.frame.stamp_ns;
    return true;
  }
  return false;
}

Status CanLogReplayBus::send(const CanFrame& frame) {
  if (data_ == nullptr) return Status::NotInitialized;
  if (frame.dlc > 8) {
    ++stats_.tx_errors;
    return Status::InvalidArgument;
  }
  ++stats_.tx_frames;
  return Status::Ok;
}

Status CanLogReplayBus::receive(CanFrame& out, std::int64_t deadline_ns) {
  if (data_ == nullptr) return Status::NotInitialized;
  for (std::size_t i = 0; i < kMaxLinesPerCall; ++i) {
    if (!fill_pending()) return Status::Empty;
    if (filter_iface_ && std::strcmp(pending_.iface, iface_) != 0) {
      have_pending_ = false;
      ++other_iface_;
      continue;
    }
    if (pending_.frame.stamp_ns > deadline_ns) return Status::Empty;
    have_pending_ = false;
    const CanFrame& f = pending_.frame;
    if (f.error) {
      tracker_.on_error_frame(f, stats_, events_);
      if (!deliver_errors_) continue;
    } else if (!filters_.accepts(f)) {
      ++stats_.filtered;
      continue;
    }
    out = f;
    ++stats_.rx_frames;
    return Status::Ok;
  }
  return Status::Empty;
}

}  // namespace slipnav
