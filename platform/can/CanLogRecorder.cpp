#include "platform/can/CanLogRecorder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

namespace slipnav {

Status CanLogRecorder::open(const char* path, InitArena& arena, std::size_t buffer_bytes) {
  if (is_open()) return Status::AlreadyInitialized;
  if (buffer_bytes < kMinBufferBytes) return Status::InvalidArgument;
  char* buffer = arena.take<char>(buffer_bytes);
  if (buffer == nullptr) return Status::CapacityExceeded;
  return open(path, buffer, buffer_bytes);
}

Status CanLogRecorder::open(const char* path, char* buffer, std::size_t buffer_bytes) {
  if (is_open()) return Status::AlreadyInitialized;
  if (path == nullptr || buffer == nullptr || buffer_bytes < kMinBufferBytes) return Status::InvalidArgument;
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::IoError;
  return open_fd(fd, buffer, buffer_bytes);
}

Status CanLogRecorder::open_fd(int fd, char* buffer, std::size_t buffer_bytes) {
  if (is_open()) return Status::AlreadyInitialized;
  if (fd < 0 || buffer == nullptr || buffer_bytes < kMinBufferBytes) return Status::InvalidArgument;
  fd_ = fd;
  buffer_ = buffer;
  capacity_ = buffer_bytes;
  used_ = 0;
  return Status::Ok;
}

Status CanLogRecorder::record(const CanFrame& frame, const char* iface) {
  if (!is_open()) return Status::NotInitialized;
  char line[candump::kMaxLineChars];
  const std::size_t n = candump::format_line(frame, iface, line, sizeof(line));
  if (n == 0) {
    ++stats_.format_errors;
    return Status::InvalidArgument;
  }
  if (capacity_ - used_ < n) {
    (void)flush();
    if (capacity_ - used_ < n) {
      ++stats_.frames_lost;
      return Status::IoError;
    }
  }
  for (std::size_t i = 0; i < n; ++i) buffer_[used_ + i] = line[i];
  used_ += n;
  ++stats_.frames;
  return Status::Ok;
}

Status CanLogRecorder::flush() {
  if (!is_open()) return Status::NotInitialized;
  std::size_t done = 0;
  Status status = Status::Ok;
  // Bounded: each pass writes at least one byte or gives up.
  for (std::size_t attempts = 0; done < used_ && attempts < 64; ++attempts) {
    const ssize_t n = ::write(fd_, buffer_ + done, used_ - done);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      ++stats_.write_errors;
      status = Status::IoError;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (done < used_ && status == Status::Ok) {
    ++stats_.write_errors;
    status = Status::IoError;
  }
  // Keep what was not written at the front of the buffer.
  for (std::size_t i = done; i < used_; ++i) buffer_[i - done] = buffer_[i];
  used_ -= done;
  stats_.bytes_written += done;
  if (done > 0) ++stats_.flushes;
  return status;
}

Status CanLogRecorder::close() {
  if (!is_open()) return Status::Ok;
  Status status = flush();
  if (::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) status = Status::IoError;
  if (::close(fd_) != 0 && status == Status::Ok) status = Status::IoError;
  fd_ = -1;
  if (used_ > 0) stats_.frames_lost += 1;  // bytes that never reached the file (a partial frame counts as one)
  used_ = 0;
  return status;
}

Status RecordingCanBus::send(const CanFrame& frame) {
  const Status s = inner_.send(frame);
  if (s != Status::Ok) return s;
  CanFrame f = frame;
  if (clock_ != nullptr) f.stamp_ns = clock_->now_ns();
  if (recorder_.record(f, tx_iface_) != Status::Ok) ++record_failures_;
  return s;
}

Status RecordingCanBus::receive(CanFrame& out, std::int64_t deadline_ns) {
  const Status s = inner_.receive(out, deadline_ns);
  if (s == Status::Ok && recorder_.record(out, rx_iface_) != Status::Ok) ++record_failures_;
  return s;
}

}  // namespace slipnav
