#include "platform/can/SocketCanBus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

namespace slipnav {

static_assert(can_err::kTxTimeout == CAN_ERR_TX_TIMEOUT && can_err::kLostArbitration == CAN_ERR_LOSTARB &&
                  can_err::kController == CAN_ERR_CRTL && can_err::kProtocol == CAN_ERR_PROT &&
                  can_err::kTransceiver == CAN_ERR_TRX && can_err::kNoAck == CAN_ERR_ACK &&
                  can_err::kBusOff == CAN_ERR_BUSOFF && can_err::kBusError == CAN_ERR_BUSERROR &&
                  can_err::kRestarted == CAN_ERR_RESTARTED && can_err::kAllClasses == CAN_ERR_MASK,
              "error classes follow linux/can/error.h");
static_assert(can_err::kCtrlRxOverflow == CAN_ERR_CRTL_RX_OVERFLOW && can_err::kCtrlTxOverflow == CAN_ERR_CRTL_TX_OVERFLOW &&
                  can_err::kCtrlRxWarning == CAN_ERR_CRTL_RX_WARNING && can_err::kCtrlTxWarning == CAN_ERR_CRTL_TX_WARNING &&
                  can_err::kCtrlRxPassive == CAN_ERR_CRTL_RX_PASSIVE && can_err::kCtrlTxPassive == CAN_ERR_CRTL_TX_PASSIVE,
              "controller status bits follow linux/can/error.h");

namespace {

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

bool errno_means_gone(int e) { return e == ENODEV || e == ENXIO || e == EBADFD; }

void to_can_frame(const CanFrame& f, can_frame& cf) {
  std::memset(&cf, 0, sizeof(cf));
  cf.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.remote) cf.can_id |= CAN_RTR_FLAG;
  cf.can_dlc = f.dlc;
  std::memcpy(cf.data, f.data, 8);
}

void from_can_frame(const can_frame& cf, CanFrame& f) {
  f = CanFrame{};
  if ((cf.can_id & CAN_ERR_FLAG) != 0) {
    f.error = true;
    f.id = cf.can_id & CAN_ERR_MASK;
  } else if ((cf.can_id & CAN_EFF_FLAG) != 0) {
    f.extended = true;
    f.id = cf.can_id & CAN_EFF_MASK;
  } else {
    f.id = cf.can_id & CAN_SFF_MASK;
  }
  f.remote = (cf.can_id & CAN_RTR_FLAG) != 0 && !f.error;
  f.dlc = cf.can_dlc > 8 ? 8 : cf.can_dlc;
  if (!f.remote) std::memcpy(f.data, cf.data, f.dlc);
}

}  // namespace

Status SocketCanBus::open(const SocketCanConfig& config) {
  if (configured_) return Status::AlreadyInitialized;
  if (config.iface == nullptr) return Status::InvalidArgument;
  const std::size_t n = std::strlen(config.iface);
  if (n == 0 || n >= sizeof(iface_) || n >= IFNAMSIZ) return Status::InvalidArgument;
  std::memcpy(iface_, config.iface, n + 1);
  config_ = config;
  config_.iface = iface_;
  configured_ = true;
  const Status s = open_socket();
  if (s != Status::Ok) {
    // Absent interface, or a kernel without SocketCAN yet (no can module; Unsupported is returned
    // so the caller can say which): Down, retried from send()/receive().
    tracker_.set_state(CanBusState::Down, clock_.now_ns(), stats_, events_);
    next_check_ns_ = clock_.now_ns() + config_.reopen_interval_ns;
    return s;
  }
  if (!link_is_up()) {
    tracker_.set_state(CanBusState::Down, clock_.now_ns(), stats_, events_);
    next_check_ns_ = clock_.now_ns() + config_.reopen_interval_ns;
  }
  return Status::Ok;
}

void SocketCanBus::close_socket() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void SocketCanBus::close() {
  close_socket();
  configured_ = false;
  rx_count_ = 0;
  rx_pos_ = 0;
}

Status SocketCanBus::open_socket() {
  close_socket();
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return (errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT) ? Status::Unsupported : Status::IoError;
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface_, std::strlen(iface_) + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    ::close(fd);
    return Status::IoError;
  }
  ifindex_ = ifr.ifr_ifindex;
  const int on = 1;
  const int loopback = config_.local_loopback ? 1 : 0;
  const int own = config_.receive_own_messages ? 1 : 0;
  const can_err_mask_t err_mask = config_.error_mask & CAN_ERR_MASK;
  bool ok = ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) == 0 &&
            ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loopback, sizeof(loopback)) == 0 &&
            ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof(own)) == 0 &&
            ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on)) == 0;
  (void)::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on));  // best effort: drop counter
  if (ok && config_.rcvbuf_bytes > 0) {
    if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &config_.rcvbuf_bytes, sizeof(int)) != 0) {
      ok = ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &config_.rcvbuf_bytes, sizeof(int)) == 0;
    }
  }
  fd_ = fd;
  if (ok) ok = apply_filters() == Status::Ok;
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex_;
  if (ok) ok = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  if (!ok) {
    close_socket();
    return Status::IoError;
  }
  last_ovfl_ = 0;
  return Status::Ok;
}

Status SocketCanBus::apply_filters() {
  if (fd_ < 0) return Status::Ok;  // applied when the socket is (re)opened
  can_filter kf[CanBus::kMaxFilters];
  std::size_t n = filters_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const CanFilter& f = filters_[i];
    kf[i].can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
    kf[i].can_mask = (f.extended ? (f.mask & CAN_EFF_MASK) : (f.mask & CAN_SFF_MASK)) | CAN_EFF_FLAG;
  }
  if (n == 0) {  // accept everything (an empty kernel filter list would accept nothing)
    kf[0].can_id = 0;
    kf[0].can_mask = 0;
    n = 1;
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kf, static_cast<socklen_t>(n * sizeof(can_filter))) != 0) {
    return Status::IoError;
  }
  return Status::Ok;
}

Status SocketCanBus::set_filters(const CanFilter* filters, std::size_t count) {
  const Status s = filters_.set(filters, count);
  if (s != Status::Ok) return s;
  return apply_filters();
}

bool SocketCanBus::link_is_up() {
  if (fd_ < 0) return false;
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface_, std::strlen(iface_) + 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) != 0 || ifr.ifr_ifindex != ifindex_) return false;  // gone or replaced
  if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) != 0) return false;
  return (ifr.ifr_flags & IFF_UP) != 0;
}

void SocketCanBus::mark_down(int err, bool gone) {
  if (gone) close_socket();
  if (tracker_.state() != CanBusState::Down) {
    ++sstats_.down_events;
    events_.push(clock_.now_ns(), CanBusEventKind::InterfaceDown, err);
    tracker_.set_state(CanBusState::Down, clock_.now_ns(), stats_, events_);
  }
  next_check_ns_ = clock_.now_ns() + config_.reopen_interval_ns;
}

void SocketCanBus::mark_up(bool reopened) {
  if (tracker_.state() != CanBusState::Down) return;
  ++sstats_.up_events;
  events_.push(clock_.now_ns(), CanBusEventKind::InterfaceUp, reopened ? 1 : 0);
  tracker_.set_state(CanBusState::ErrorActive, clock_.now_ns(), stats_, events_);
}

void SocketCanBus::maybe_recover(bool force) {
  if (!configured_ || tracker_.state() != CanBusState::Down) return;
  const std::int64_t now = clock_.now_ns();
  if (!force && now < next_check_ns_) return;
  next_check_ns_ = now + config_.reopen_interval_ns;
  check_interface();
}

void SocketCanBus::check_interface() {
  if (!configured_) return;
  bool reopened = false;
  if (fd_ >= 0 && !link_is_up()) {
    // Still down, or removed and perhaps re-created under a new index: start over with a new socket.
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, iface_, std::strlen(iface_) + 1);
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) != 0 || ifr.ifr_ifindex != ifindex_) close_socket();
  }
  if (fd_ < 0) {
    if (open_socket() != Status::Ok) {
      if (tracker_.state() != CanBusState::Down) mark_down(ENODEV, true);
      return;
    }
    ++sstats_.reopens;
    reopened = true;
  }
  if (link_is_up()) {
    mark_up(reopened);
  } else if (tracker_.state() != CanBusState::Down) {
    mark_down(ENETDOWN, false);
  }
}

static_assert(sizeof(can_frame) == 16 && offsetof(can_frame, data) == 8, "classic CAN frame layout");

namespace {
bool frame_sendable(const CanFrame& frame) {
  return frame.dlc <= 8 && !frame.error && (frame.extended || frame.id <= CAN_SFF_MASK) && frame.id <= CAN_EFF_MASK;
}
}  // namespace

Status SocketCanBus::tx_error(int e) {
  ++stats_.tx_errors;
  if (e == ENETDOWN) {
    mark_down(e, false);
  } else if (errno_means_gone(e)) {
    mark_down(e, true);
  }
  return Status::IoError;
}

Status SocketCanBus::send(const CanFrame& frame) {
  std::size_t sent = 0;
  return send_batch(&frame, 1, sent);
}

Status SocketCanBus::send_batch(const CanFrame* frames, std::size_t count, std::size_t& sent) {
  sent = 0;
  if (!configured_) return Status::NotInitialized;
  if (count > kTxBatch || (frames == nullptr && count > 0)) return Status::InvalidArgument;
  for (std::size_t i = 0; i < count; ++i) {
    if (!frame_sendable(frames[i])) {
      ++stats_.tx_errors;
      return Status::InvalidArgument;
    }
  }
  if (count == 0) return Status::Ok;
  maybe_recover(false);
  if (fd_ < 0 || tracker_.state() == CanBusState::Down) {
    stats_.tx_errors += count;
    return Status::IoError;
  }
  mmsghdr msgs[kTxBatch];
  iovec iov[kTxBatch];
  for (std::size_t i = 0; i < count; ++i) {
    can_frame cf;
    to_can_frame(frames[i], cf);
    std::memcpy(&tx_raw_[i], &cf, sizeof(cf));
    iov[i].iov_base = &tx_raw_[i];
    iov[i].iov_len = sizeof(can_frame);
    std::memset(&msgs[i], 0, sizeof(mmsghdr));
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
  }
  // Bounded: each pass sends at least one frame or returns.
  for (std::size_t pass = 0; pass < count + 4 && sent < count; ++pass) {
    const int n = ::sendmmsg(fd_, msgs + sent, static_cast<unsigned>(count - sent), MSG_DONTWAIT);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      stats_.tx_frames += static_cast<std::uint64_t>(n);
      continue;
    }
    const int e = n < 0 ? errno : EIO;
    if (e == EINTR) continue;
    if (e == ENOBUFS || e == EAGAIN) {
      const std::size_t refused = count - sent;
      stats_.tx_dropped += refused;
      events_.push(clock_.now_ns(), CanBusEventKind::TxDropped, static_cast<std::int64_t>(refused),
                   static_cast<std::int64_t>(stats_.tx_dropped));
      return Status::CapacityExceeded;
    }
    return tx_error(e);
  }
  return sent == count ? Status::Ok : Status::IoError;
}

int SocketCanBus::fill_batch() {
  mmsghdr msgs[kRxBatch];
  iovec iov[kRxBatch];
  for (std::size_t i = 0; i < kRxBatch; ++i) {
    iov[i].iov_base = &rx_raw_[i];
    iov[i].iov_len = sizeof(can_frame);
    std::memset(&msgs[i], 0, sizeof(mmsghdr));
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
    msgs[i].msg_hdr.msg_control = rx_cmsg_[i];
    msgs[i].msg_hdr.msg_controllen = kCmsgBytes;
  }
  const int n = ::recvmmsg(fd_, msgs, static_cast<unsigned>(kRxBatch), MSG_DONTWAIT, nullptr);
  if (n <= 0) return n < 0 ? -errno : -EAGAIN;
  // One look at the clocks per batch (system calls are what a busy bus costs).
  std::int64_t clock_now = 0, real_now = 0;
  if (config_.stamps == StampSource::KernelOnClock) {
    clock_now = clock_.now_ns();
    real_now = realtime_ns();
  } else if (config_.stamps == StampSource::Clock) {
    clock_now = clock_.now_ns();
  }
  for (int i = 0; i < n; ++i) {
    rx_valid_[i] = msgs[i].msg_len == sizeof(can_frame);
    if (!rx_valid_[i]) {
      ++stats_.rx_errors;
      continue;
    }
    std::int64_t kernel_ns = -1;
    msghdr& msg = msgs[i].msg_hdr;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof(timespec))) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        kernel_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
      } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
        if (drops != last_ovfl_) {
          const std::uint32_t lost = drops - last_ovfl_;
          last_ovfl_ = drops;
          stats_.rx_dropped += lost;
          sstats_.kernel_drops += lost;
          events_.push(clock_.now_ns(), CanBusEventKind::RxOverflow, lost, static_cast<std::int64_t>(stats_.rx_dropped));
        }
      }
    }
    can_frame cf;
    std::memcpy(&cf, &rx_raw_[i], sizeof(cf));
    CanFrame& f = rx_frames_[i];
    from_can_frame(cf, f);
    switch (config_.stamps) {
      case StampSource::Kernel:
        f.stamp_ns = kernel_ns >= 0 ? kernel_ns : realtime_ns();
        break;
      case StampSource::KernelOnClock: {
        std::int64_t age = kernel_ns >= 0 ? real_now - kernel_ns : 0;
        if (age < 0) age = 0;
        f.stamp_ns = clock_now - age;
        break;
      }
      case StampSource::Clock:
        f.stamp_ns = clock_now;
        break;
    }
    if (config_.stamps != StampSource::Kernel) {
      if (f.stamp_ns < last_rx_stamp_ns_) {
        f.stamp_ns = last_rx_stamp_ns_;
        ++sstats_.stamps_clamped;
      }
      last_rx_stamp_ns_ = f.stamp_ns;
    }
  }
  rx_count_ = static_cast<std::size_t>(n);
  rx_pos_ = 0;
  return n;
}

Status SocketCanBus::receive(CanFrame& out, std::int64_t deadline_ns) {
  if (!configured_) return Status::NotInitialized;
  // Bounded: each pass hands out or drops one batched frame, reads one batch, or waits once.
  for (int pass = 0; pass < 512; ++pass) {
    if (rx_pos_ < rx_count_) {
      const std::size_t i = rx_pos_++;
      if (!rx_valid_[i]) continue;
      if (tracker_.state() == CanBusState::Down) mark_up(false);  // frames flow again
      const CanFrame& f = rx_frames_[i];
      if (f.error) {
        tracker_.on_error_frame(f, stats_, events_);
        if (!config_.deliver_error_frames) continue;
      } else if (!filters_.accepts(f)) {
        ++stats_.filtered;
        continue;
      }
      out = f;
      ++stats_.rx_frames;
      return Status::Ok;
    }
    maybe_recover(false);
    if (fd_ < 0) {
      // No socket (interface absent): wait for the deadline or the next re-check, whichever is first.
      const std::int64_t now = clock_.now_ns();
      if (now >= deadline_ns) return Status::Empty;
      clock_.sleep_until_ns(next_check_ns_ < deadline_ns ? next_check_ns_ : deadline_ns);
      continue;
    }
    const int n = fill_batch();
    if (n > 0) continue;
    const int e = -n;
    if (e == EINTR) continue;
    if (e == EAGAIN || e == EWOULDBLOCK) {
      const std::int64_t now = clock_.now_ns();
      if (now >= deadline_ns) return Status::Empty;
      std::int64_t wait_ns = deadline_ns - now;
      const bool down = tracker_.state() == CanBusState::Down;
      if (down && next_check_ns_ - now < wait_ns) wait_ns = next_check_ns_ > now ? next_check_ns_ - now : 0;
      pollfd pfd{fd_, POLLIN, 0};
      timespec ts{static_cast<time_t>(wait_ns / 1000000000LL), static_cast<long>(wait_ns % 1000000000LL)};
      ++sstats_.polls;
      const int r = ::ppoll(&pfd, 1, &ts, nullptr);
      if (r < 0 && errno != EINTR) {
        ++stats_.rx_errors;
        return Status::IoError;
      }
      if (r == 0) {
        // Timed out. A simulated clock does not move while we wait: let it reach the deadline.
        clock_.sleep_until_ns(now + wait_ns);
        if (!down && wait_ns == deadline_ns - now) return Status::Empty;
      }
      continue;
    }
    if (e == ENETDOWN) {
      mark_down(e, false);
      return Status::IoError;
    }
    if (errno_means_gone(e)) {
      mark_down(e, true);
      return Status::IoError;
    }
    ++stats_.rx_errors;
    return Status::IoError;
  }
  return Status::Empty;
}

}  // namespace slipnav
