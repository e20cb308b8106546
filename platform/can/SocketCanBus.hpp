#pragma once
// SocketCanBus: the Linux SocketCAN backend (PF_CAN, SOCK_RAW, CAN_RAW), non-blocking.
//   - receive(out, deadline_ns): frames are read in batches of up to kRxBatch with one
//     recvmmsg(MSG_DONTWAIT) and handed out one per call; when nothing is queued, ppoll() until the
//     deadline (absolute, on the bus's Clock). Batching matters: a 100 Hz reader of a busy bus
//     makes a few system calls per cycle instead of one per frame. Kernel receive stamps (SO_TIMESTAMPNS, CLOCK_REALTIME)
//     are either kept as they are (StampSource::Kernel, what candump logs) or moved onto the bus's
//     clock preserving the frame's age (StampSource::KernelOnClock, the default for flight code);
//     StampSource::Clock stamps with the clock at reception. The kernel's drop counter
//     (SO_RXQ_OVFL) feeds rx_dropped.
//   - Acceptance filters go to the kernel (CAN_RAW_FILTER) and are checked again in user space.
//   - Controller error frames (CAN_RAW_ERR_FILTER, mask configurable) drive the state: bus-off,
//     error-passive, restart, controller overflow; each is queued as a CanBusEvent (poll_event(), or
//     CanBusMonitor turns them into framework events). They reach receive() only if asked.
//   - send_batch(): up to kTxBatch frames with one sendmmsg().
//   - send(): ENOBUFS/EAGAIN (transmit queue full) -> CapacityExceeded, counted in tx_dropped, event.
//   - Interface down (ENETDOWN) -> state Down, event; the socket is kept and the link is checked
//     every reopen_interval_ns (SIOCGIFFLAGS); when it is up again the bus resumes. Interface removed
//     (ENODEV/ENXIO, or absent at open()) -> socket closed and reopened (bind, filters, options
//     restored) once the interface exists again. The program never needs restarting.
// All memory is inline; after open() no heap is used (socket calls only).
#include <cstddef>
#include <cstdint>

#include "platform/can/CanBus.hpp"
#include "platform/can/CanBusCommon.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav {

enum class StampSource : std::uint8_t { KernelOnClock = 0, Kernel, Clock };

struct SocketCanConfig {
  const char* iface = "can0";
  std::uint32_t error_mask = can_err::kAllClasses;  // CAN_RAW_ERR_FILTER classes reported
  bool deliver_error_frames = false;               // error frames also returned by receive()
  bool receive_own_messages = false;               // CAN_RAW_RECV_OWN_MSGS
  bool local_loopback = true;                      // CAN_RAW_LOOPBACK: other local sockets see ours
  int rcvbuf_bytes = 0;                            // > 0: SO_RCVBUFFORCE (root) or SO_RCVBUF
  StampSource stamps = StampSource::KernelOnClock;
  std::int64_t reopen_interval_ns = 100000000;  // how often a down/absent interface is re-checked
};

struct SocketCanStats {
  std::uint64_t reopens = 0;         // sockets (re)created after the interface came back
  std::uint64_t down_events = 0;
  std::uint64_t up_events = 0;
  std::uint64_t polls = 0;
  std::uint64_t kernel_drops = 0;    // SO_RXQ_OVFL total
  // Stamps on the bus's clock (KernelOnClock, Clock) never go backwards: frames come off one socket
  // in kernel order, so a stamp before the previous one (the realtime clock stepped between two
  // batches) is raised to the previous stamp and counted here.
  std::uint64_t stamps_clamped = 0;
};

class SocketCanBus final : public CanBus {
 public:
  static constexpr std::size_t kRxBatch = 64;
  static constexpr std::size_t kTxBatch = 64;
  explicit SocketCanBus(Clock& clock) : clock_(clock) {}
  ~SocketCanBus() override { close(); }
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  // Opens and binds the socket. IoError when the interface does not exist, Unsupported when the
  // kernel has no PF_CAN (yet: the can module may be loaded later): in both cases the bus stays
  // Down and keeps trying to reopen it. InvalidArgument for a bad name.
  Status open(const SocketCanConfig& config);
  // Closes the socket and forgets the configuration (open() may be called again).
  void close();
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const SocketCanStats& socket_stats() const { return sstats_; }
  std::uint64_t events_overwritten() const { return events_.overwritten(); }
  // Re-checks the interface now (normally done by send/receive every reopen_interval_ns).
  void check_interface();

  Status send(const CanFrame& frame) override;
  // Sends frames[0..count) (count <= kTxBatch) with one system call; sent says how many left.
  // Same statuses as send(); on CapacityExceeded the frames not sent are counted in tx_dropped.
  Status send_batch(const CanFrame* frames, std::size_t count, std::size_t& sent);
  Status receive(CanFrame& out, std::int64_t deadline_ns) override;
  Status set_filters(const CanFilter* filters, std::size_t count) override;
  CanBusState state() const override { return tracker_.state(); }
  const CanBusStats& stats() const override { return stats_; }
  bool poll_event(CanBusEvent& out) override { return events_.pop(out); }

 private:
  Status open_socket();  // creates, configures and binds fd_ for iface_
  void close_socket();
  Status apply_filters();
  void mark_down(int err, bool gone);
  void mark_up(bool reopened);
  void maybe_recover(bool force);
  bool link_is_up();
  int fill_batch();  // frames read (> 0), or -errno
  Status tx_error(int err);

  Clock& clock_;
  SocketCanConfig config_;
  char iface_[16] = {};
  bool configured_ = false;
  int fd_ = -1;
  int ifindex_ = 0;
  std::int64_t next_check_ns_ = 0;
  std::uint32_t last_ovfl_ = 0;
  std::int64_t last_rx_stamp_ns_ = 0;
  CanFilterSet filters_;
  CanStateTracker tracker_;
  CanBusStats stats_;
  SocketCanStats sstats_;
  CanBusEventQueue events_;
  // Receive batch: raw frames, their control messages and the converted frames not yet handed out.
  struct RawFrame {
    std::uint32_t can_id;
    std::uint8_t len;
    std::uint8_t pad[3];
    std::uint8_t data[8];
  };
  static constexpr std::size_t kCmsgBytes = 96;
  RawFrame rx_raw_[kRxBatch] = {};
  alignas(8) unsigned char rx_cmsg_[kRxBatch][kCmsgBytes] = {};
  CanFrame rx_frames_[kRxBatch];
  bool rx_valid_[kRxBatch] = {};
  std::size_t rx_count_ = 0;
  std::size_t rx_pos_ = 0;
  RawFrame tx_raw_[kTxBatch] = {};
};

}  // namespace slipnav
