// Real-kernel SocketCAN tests of SocketCanBus, run inside user-mode-linux against vcan0
// (tests/socketcan/run-in-uml.sh; CTest label socketcan). On a machine without vcan0 every test skips.
//   SocketCan.*  the backend: frame kinds, kernel stamps, deadlines, kernel filters, error frames ->
//                state and events, ENOBUFS, interface down/up, removal and re-creation, no heap.
//   Interop.*    can-utils: candump -L captures what we send byte for byte as we would format it;
//                a log we recorded is played by canplayer and received by us unchanged.
//   RxBench.*    sustained reception at the classic-CAN ceiling (8,000 frames/s) without loss.
#include <gtest/gtest.h>
#include <dirent.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "platform/alloc/CountingAllocator.hpp"
#include "platform/can/CanLogRecorder.hpp"
#include "platform/can/CandumpLog.hpp"
#include "platform/can/SocketCanBus.hpp"

extern char** environ;

namespace slipnav {
namespace {

constexpr std::int64_t kMs = 1000000;

bool have_iface(const char* name) {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) return false;
  ::close(s);
  return ::if_nametoindex(name) != 0;
}

#define REQUIRE_VCAN()                                                                             \
  do {                                                                                             \
    if (!have_iface("vcan0")) GTEST_SKIP() << "no vcan0 here: these tests run inside user-mode-linux (ctest -L socketcan)"; \
  } while (0)

int sh(const std::string& cmd) { return std::system(cmd.c_str()); }

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string tmp(const std::string& name) { return "/tmp/slipnav_socketcan_" + std::to_string(::getpid()) + "_" + name; }

SocketCanConfig config(const char* iface = "vcan0") {
  SocketCanConfig c;
  c.iface = iface;
  c.reopen_interval_ns = 20 * kMs;
  c.rcvbuf_bytes = 4 << 20;
  return c;
}

std::vector<CanFrame> frame_set() {
  std::vector<CanFrame> frames;
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    CanFrame f;
    f.id = 0x100u + dlc;
    f.dlc = dlc;
    for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + 0x11 * i + dlc);
    frames.push_back(f);
    f.extended = true;
    f.id = 0x18DAF100u + dlc;
    frames.push_back(f);
  }
  CanFrame r;
  r.id = 0x7FF;
  r.remote = true;
  frames.push_back(r);
  r.dlc = 4;
  r.id = 0x123;
  frames.push_back(r);
  r.extended = true;
  r.id = 0x1FFFFFFF;
  r.dlc = 8;
  frames.push_back(r);
  return frames;
}

bool same_frame(const CanFrame& a, const CanFrame& b) {
  CanFrame x = a, y = b;
  x.stamp_ns = y.stamp_ns = 0;
  return x == y;
}

// Injects a controller error frame onto the bus as a driver would report it.
void inject_error(std::uint32_t cls, std::uint8_t ctrl) {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(s, 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex("vcan0"));
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  can_frame cf{};
  cf.can_id = CAN_ERR_FLAG | cls;
  cf.can_dlc = CAN_ERR_DLC;
  cf.data[1] = ctrl;
  ASSERT_EQ(::write(s, &cf, sizeof(cf)), static_cast<ssize_t>(sizeof(cf)));
  ::close(s);
}

TEST(SocketCan, SendsAndReceivesEveryFrameKindWithKernelStamps) {
  REQUIRE_VCAN();
  MonotonicClock clock;
  SocketCanBus tx(clock), rx(clock), rx_kernel(clock);
  ASSERT_EQ(tx.open(config()), Status::Ok);
  ASSERT_EQ(rx.open(config()), Status::Ok);
  SocketCanConfig kc = config();
  kc.stamps = StampSource::Kernel;
  ASSERT_EQ(rx_kernel.open(kc), Status::Ok);
  EXPECT_EQ(rx.state(), CanBusState::ErrorActive);
  const std::vector<CanFrame> frames = frame_set();
  for (const CanFrame& f : frames) ASSERT_EQ(tx.send(f), Status::Ok);
  std::int64_t last = 0;
  for (const CanFrame& f : frames) {
    CanFrame out;
    ASSERT_EQ(rx.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
    EXPECT_TRUE(same_frame(out, f)) << std::hex << out.id;
    EXPECT_LE(out.stamp_ns, clock.now_ns());
    EXPECT_GT(out.stamp_ns, clock.now_ns() - 2000 * kMs);
    EXPECT_GE(out.stamp_ns, last - kMs);
    last = out.stamp_ns;
    ASSERT_EQ(rx_kernel.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
    timespec now{};
    ::clock_gettime(CLOCK_REALTIME, &now);
    const std::int64_t real_ns = static_cast<std::int64_t>(now.tv_sec) * 1000000000LL + now.tv_nsec;
    EXPECT_LE(out.stamp_ns, real_ns);
    EXPECT_GT(out.stamp_ns, real_ns - 2000 * kMs);  // a kernel CLOCK_REALTIME stamp
  }
  CanFrame out;
  EXPECT_EQ(rx.receive(out, clock.now_ns()), Status::Empty);
  EXPECT_EQ(tx.stats().tx_frames, frames.size());
  EXPECT_EQ(rx.stats().rx_frames, frames.size());
  EXPECT_EQ(rx.stats().rx_dropped, 0u);
  CanFrame bad;
  bad.id = 0x800;
  EXPECT_EQ(tx.send(bad), Status::InvalidArgument);
  EXPECT_EQ(tx.open(config()), Status::AlreadyInitialized);
  tx.close();
  EXPECT_FALSE(tx.is_open());
  EXPECT_EQ(tx.send(frames[0]), Status::NotInitialized);
  ASSERT_EQ(tx.open(config()), Status::Ok);  // open again after close
  ASSERT_EQ(tx.send(frames[0]), Status::Ok);
  ASSERT_EQ(rx.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
  EXPECT_TRUE(same_frame(out, frames[0]));
}

TEST(SocketCan, StampsOnTheBusClockNeverGoBackwards) {
  REQUIRE_VCAN();
  MonotonicClock real;
  SimClock clock(5000 * kMs);
  SocketCanBus tx(real), rx(clock);
  ASSERT_EQ(tx.open(config()), Status::Ok);
  SocketCanConfig c = config();
  c.stamps = StampSource::Clock;
  ASSERT_EQ(rx.open(c), Status::Ok);
  const std::vector<CanFrame> frames = frame_set();
  CanFrame out;
  ASSERT_EQ(tx.send(frames[0]), Status::Ok);
  ASSERT_EQ(rx.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
  EXPECT_EQ(out.stamp_ns, 5000 * kMs);
  clock.set_ns(4000 * kMs);  // the clock steps back between two batches
  ASSERT_EQ(tx.send(frames[1]), Status::Ok);
  ASSERT_EQ(rx.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
  EXPECT_EQ(out.stamp_ns, 5000 * kMs);
  EXPECT_EQ(rx.socket_stats().stamps_clamped, 1u);
  clock.set_ns(6000 * kMs);
  ASSERT_EQ(tx.send(frames[2]), Status::Ok);
  ASSERT_EQ(rx.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
  EXPECT_EQ(out.stamp_ns, 6000 * kMs);
  EXPECT_EQ(rx.socket_stats().stamps_clamped, 1u);
}

TEST(SocketCan, ReceiveWaitsForTheDeadlineAndWakesOnAFrame) {
  REQUIRE_VCAN();
  MonotonicClock clock;
  SocketCanBus tx(clock), rx(clock);
  ASSERT_EQ(tx.open(config()), Status::Ok);
  ASSERT_EQ(rx.open(config()), Status::Ok);
  CanFrame out;
  std::int64_t t0 = clock.now_ns();
  EXPECT_EQ(rx.receive(out, t0 + 50 * kMs), Status::Empty);
  std::int64_t waited = clock.now_ns() - t0;
  EXPECT_GE(waited, 50 * kMs);
  EXPECT_LT(waited, 1000 * kMs);
  EXPECT_GT(rx.socket_stats().polls, 0u);
  std::thread sender([&] {
    ::usleep(30000);
    CanFrame f;
    f.id = 0x42;
    (void)tx.send(f);
  });
  t0 = clock.now_ns();
  ASSERT_EQ(rx.receive(out, t0 + 2000 * kMs), Status::Ok);
  waited = clock.now_ns() - t0;
  sender.join();
  EXPECT_EQ(out.id, 0x42u);
  EXPECT_GE(waited, 20 * kMs);
  EXPECT_LT(waited, 1500 * kMs);
  EXPECT_EQ(rx.receive(out, clock.now_ns() - 1), Status::Empty);  // a past deadline never blocks
}

TEST(SocketCan, KernelAcceptanceFilters) {
  REQUIRE_VCAN();
  MonotonicClock clock;
  SocketCanBus tx(clock), rx(clock);
  ASSERT_EQ(tx.open(config()), Status::Ok);
  ASSERT_EQ(rx.open(config()), Status::Ok);
  CanFilter filters[2];
  filters[0].id = 0x100;
  filters[0].mask = 0x7F0;
  filters[1].id = 0x18DAF100;
  filters[1].mask = 0x1FFFFF00;
  filters[1].extended = true;
  ASSERT_EQ(rx.set_filters(filters, 2), Status::Ok);
  const std::uint32_t std_ids[] = {0x0FF, 0x100, 0x10F, 0x110, 0x105};
  for (std::uint32_t id : std_ids) {
    CanFrame f;
    f.id = id;
    ASSERT_EQ(tx.send(f), Status::Ok);
  }
  CanFrame e;
  e.extended = true;
  e.id = 0x105;  // standard-range ID in extended format: no filter matches
  ASSERT_EQ(tx.send(e), Status::Ok);
  e.id = 0x18DAF1AB;
  ASSERT_EQ(tx.send(e), Status::Ok);
  std::vector<std::uint32_t> got;
  CanFrame out;
  while (rx.receive(out, clock.now_ns() + 100 * kMs) == Status::Ok) got.push_back(out.id);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], 0x100u);
  EXPECT_EQ(got[1], 0x10Fu);
  EXPECT_EQ(got[2], 0x105u);
  EXPECT_EQ(got[3], 0x18DAF1ABu);
  EXPECT_EQ(rx.set_filters(filters, CanBus::kMaxFilters + 1), Status::InvalidArgument);
}

TEST(SocketCan, ErrorFramesDriveTheStateAndRaiseEvents) {
  REQUIRE_VCAN();
  MonotonicClock clock;
  SocketCanBus rx(clock), deaf(clock);
  SocketCanConfig c = config();
  ASSERT_EQ(rx.open(c), Status::Ok);
  c.error_mask = 0;  // CAN_RAW_ERR_FILTER empty: this one never hears about errors
  ASSERT_EQ(deaf.open(c), Status::Ok);
  inject_error(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  CanFrame out;
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 100 * kMs), Status::Empty);  // consumed, not delivered
  EXPECT_EQ(rx.state(), CanBusState::ErrorPassive);
  inject_error(CAN_ERR_BUSOFF, 0);
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 100 * kMs), Status::Empty);
  EXPECT_EQ(rx.state(), CanBusState::BusOff);
  EXPECT_EQ(rx.stats().bus_off_events, 1u);
  inject_error(CAN_ERR_RESTARTED, 0);
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 100 * kMs), Status::Empty);
  EXPECT_EQ(rx.state(), CanBusState::ErrorActive);
  EXPECT_EQ(rx.stats().error_frames, 3u);
  CanBusEventKind expected[] = {CanBusEventKind::ErrorFrame, CanBusEventKind::StateChanged, CanBusEventKind::ErrorFrame,
                                CanBusEventKind::StateChanged, CanBusEventKind::ErrorFrame, CanBusEventKind::Restarted,
                                CanBusEventKind::StateChanged};
  for (CanBusEventKind k : expected) {
    CanBusEvent ev;
    ASSERT_TRUE(rx.poll_event(ev));
    EXPECT_EQ(ev.kind, k) << to_string(ev.kind);
  }
  EXPECT_EQ(deaf.receive(out, clock.now_ns() + 20 * kMs), Status::Empty);
  EXPECT_EQ(deaf.stats().error_frames, 0u);
  EXPECT_EQ(deaf.state(), CanBusState::ErrorActive);

  // Asked for, error frames are delivered too.
  SocketCanBus all(clock);
  c = config();
  c.deliver_error_frames = true;
  ASSERT_EQ(all.open(c), Status::Ok);
  inject_error(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW);
  ASSERT_EQ(all.receive(out, clock.now_ns() + 100 * kMs), Status::Ok);
  EXPECT_TRUE(out.error);
  EXPECT_EQ(out.id, static_cast<std::uint32_t>(CAN_ERR_CRTL));
  EXPECT_EQ(all.stats().rx_dropped, 1u);  // the controller lost a frame
}

TEST(SocketCan, EnobufsIsACountedDrop) {
  REQUIRE_VCAN();
  // A queueing discipline that holds nothing: every transmit is refused with ENOBUFS.
  if (sh("tc qdisc replace dev vcan0 root pfifo limit 0 2>/dev/null") != 0) {
    GTEST_SKIP() << "tc qdisc not available in this kernel";
  }
  MonotonicClock clock;
  SocketCanBus tx(clock);
  ASSERT_EQ(tx.open(config()), Status::Ok);
  CanFrame f;
  f.id = 0x55;
  f.dlc = 1;
  int refused = 0;
  for (int i = 0; i < 10; ++i) refused += tx.send(f) == Status::CapacityExceeded;
  sh("tc qdisc del dev vcan0 root 2>/dev/null");
  EXPECT_EQ(refused, 10);
  EXPECT_EQ(tx.stats().tx_dropped, 10u);
  EXPECT_EQ(tx.state(), CanBusState::ErrorActive);
  CanBusEvent ev;
  ASSERT_TRUE(tx.poll_event(ev));
  EXPECT_EQ(ev.kind, CanBusEventKind::TxDropped);
  EXPECT_EQ(tx.send(f), Status::Ok);  // queue back to normal
}

// Receives until the bus is up again (bounded), sending probes from tx.
bool wait_until_up(SocketCanBus& rx, MonotonicClock& clock) {
  CanFrame out;
  for (int i = 0; i < 100 && rx.state() == CanBusState::Down; ++i) (void)rx.receive(out, clock.now_ns() + 20 * kMs);
  return rx.state() != CanBusState::Down;
}

TEST(SocketCan, InterfaceDownUpAndRecreatedWithoutRestart) {
  REQUIRE_VCAN();
  MonotonicClock clock;
  SocketCanBus tx(clock), rx(clock);
  ASSERT_EQ(tx.open(config()), Status::Ok);
  ASSERT_EQ(rx.open(config()), Status::Ok);
  CanFilter f0;
  f0.id = 0x321;
  f0.mask = 0x7FF;
  ASSERT_EQ(rx.set_filters(&f0, 1), Status::Ok);
  CanFrame f;
  f.id = 0x321;
  f.dlc = 1;
  CanFrame out;

  ASSERT_EQ(sh("ip link set vcan0 down"), 0);
  EXPECT_EQ(tx.send(f), Status::IoError);
  EXPECT_EQ(tx.state(), CanBusState::Down);
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 50 * kMs), Status::IoError);  // ENETDOWN reported
  EXPECT_EQ(rx.state(), CanBusState::Down);
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 50 * kMs), Status::Empty);
  ASSERT_EQ(sh("ip link set vcan0 up"), 0);
  ASSERT_TRUE(wait_until_up(rx, clock));
  ASSERT_TRUE(wait_until_up(tx, clock) || tx.send(f) == Status::Ok);
  f.data[0] = 1;
  ASSERT_EQ(tx.send(f), Status::Ok);
  ASSERT_EQ(rx.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
  EXPECT_EQ(out.data[0], 1);
  EXPECT_EQ(rx.socket_stats().reopens, 0u);  // the same socket resumed
  EXPECT_EQ(rx.socket_stats().down_events, 1u);
  EXPECT_EQ(rx.socket_stats().up_events, 1u);

  // Removed and created again: a new socket, bound to the new interface, filters restored.
  ASSERT_EQ(sh("ip link del vcan0"), 0);
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 50 * kMs), Status::IoError);  // ENODEV
  EXPECT_EQ(rx.state(), CanBusState::Down);
  EXPECT_FALSE(rx.is_open());
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 50 * kMs), Status::Empty);  // absent: keeps trying
  ASSERT_EQ(sh("ip link add dev vcan0 type vcan && ip link set up vcan0"), 0);
  ASSERT_TRUE(wait_until_up(rx, clock));
  EXPECT_EQ(rx.socket_stats().reopens, 1u);
  // tx learns about the removal on its next send and reopens on a later one.
  for (int i = 0; i < 50 && tx.send(f) != Status::Ok; ++i) ::usleep(25000);
  f.data[0] = 2;
  ASSERT_EQ(tx.send(f), Status::Ok);
  CanFrame other;
  other.id = 0x322;  // filtered out: the filter survived the reopen
  ASSERT_EQ(tx.send(other), Status::Ok);
  ASSERT_EQ(rx.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
  if (out.data[0] == 1) {
    ASSERT_EQ(rx.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);  // tx's retry
  }
  EXPECT_EQ(out.data[0], 2);
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 50 * kMs), Status::Empty);
  int downs = 0, ups = 0;
  CanBusEvent ev;
  while (rx.poll_event(ev)) {
    downs += ev.kind == CanBusEventKind::InterfaceDown;
    ups += ev.kind == CanBusEventKind::InterfaceUp;
  }
  EXPECT_EQ(downs, 2);
  EXPECT_EQ(ups, 2);
}

TEST(SocketCan, AbsentInterfaceIsOpenedWhenItAppears) {
  REQUIRE_VCAN();
  sh("ip link del vcan7 2>/dev/null");
  MonotonicClock clock;
  SocketCanBus rx(clock);
  EXPECT_EQ(rx.open(config("vcan7")), Status::IoError);
  EXPECT_EQ(rx.state(), CanBusState::Down);
  CanFrame out;
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 30 * kMs), Status::Empty);
  ASSERT_EQ(sh("ip link add dev vcan7 type vcan && ip link set up vcan7"), 0);
  ASSERT_TRUE(wait_until_up(rx, clock));
  SocketCanBus tx(clock);
  ASSERT_EQ(tx.open(config("vcan7")), Status::Ok);
  CanFrame f;
  f.id = 0x77;
  ASSERT_EQ(tx.send(f), Status::Ok);
  ASSERT_EQ(rx.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
  EXPECT_EQ(out.id, 0x77u);
  sh("ip link del vcan7");
  SocketCanBus bad(clock);
  EXPECT_EQ(bad.open(config("a_name_longer_than_ifnamsiz")), Status::InvalidArgument);
}

TEST(SocketCan, NoHeapOnSendAndReceive) {
  REQUIRE_VCAN();
  ASSERT_TRUE(heap::counting_works());
  MonotonicClock clock;
  SocketCanBus tx(clock), rx(clock);
  ASSERT_EQ(tx.open(config()), Status::Ok);
  ASSERT_EQ(rx.open(config()), Status::Ok);
  std::uint64_t received = 0;
  {
    heap::ScopedCount count;
    CanFrame f;
    f.dlc = 8;
    CanFrame out;
    for (int i = 0; i < 200; ++i) {
      f.id = static_cast<std::uint32_t>(i & 0x7FF);
      (void)tx.send(f);
      if (rx.receive(out, clock.now_ns() + 100 * kMs) == Status::Ok) ++received;
    }
    (void)rx.receive(out, clock.now_ns() + kMs);  // the timeout path (ppoll)
    CanBusEvent ev;
    while (rx.poll_event(ev)) {
    }
    rx.check_interface();
    EXPECT_EQ(count.allocations(), 0u);
  }
  EXPECT_EQ(received, 200u);
}

// ---- interop with can-utils ------------------------------------------------------------------

pid_t spawn(const std::vector<std::string>& args, const std::string& out_path) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  if (posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

// True once the process holds a socket (candump has bound its CAN socket right after creating it).
bool wait_for_socket(pid_t pid) {
  const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
  for (int i = 0; i < 300; ++i) {
    if (DIR* d = ::opendir(dir.c_str())) {
      bool found = false;
      while (dirent* e = ::readdir(d)) {
        char target[64] = {};
        const std::string link = dir + "/" + e->d_name;
        if (::readlink(link.c_str(), target, sizeof(target) - 1) > 0 && std::strncmp(target, "socket:", 7) == 0) found = true;
      }
      ::closedir(d);
      if (found) {
        ::usleep(100000);  // bind() follows socket() immediately
        return true;
      }
    }
    ::usleep(10000);
  }
  return false;
}

int wait_exit(pid_t pid, int seconds) {
  for (int i = 0; i < seconds * 100; ++i) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    ::usleep(10000);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  return -2;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}

std::string after_stamp(const std::string& line) {
  const std::size_t p = line.find(") ");
  return p == std::string::npos ? line : line.substr(p + 2);
}

TEST(Interop, CandumpCapturesOurFramesExactlyAsWeFormatThem) {
  REQUIRE_VCAN();
  const std::vector<CanFrame> frames = frame_set();
  const std::string cap = tmp("candump.log");
  // Filter 0:0 plus error mask #FFFFFFFF: every frame and error frames; -n: exit after ours.
  const pid_t pid = spawn({"candump", "-L", "-n", std::to_string(frames.size() + 1), "vcan0,0:0,#FFFFFFFF"}, cap);
  ASSERT_GT(pid, 0) << "candump not found (package can-utils)";
  ASSERT_TRUE(wait_for_socket(pid));
  MonotonicClock clock;
  SocketCanBus tx(clock);
  ASSERT_EQ(tx.open(config()), Status::Ok);
  for (const CanFrame& f : frames) ASSERT_EQ(tx.send(f), Status::Ok);
  inject_error(CAN_ERR_BUSOFF | CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  ASSERT_EQ(wait_exit(pid, 10), 0);
  const std::string text = read_all(cap);
  const std::vector<std::string> lines = lines_of(text);
  ASSERT_EQ(lines.size(), frames.size() + 1) << text;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    candump::Record r;
    ASSERT_EQ(candump::parse_line(lines[i].data(), lines[i].size(), r), candump::LineKind::Frame) << lines[i];
    if (i < frames.size()) {
      EXPECT_TRUE(same_frame(r.frame, frames[i])) << lines[i];
    } else {
      EXPECT_TRUE(r.frame.error);
      EXPECT_EQ(r.frame.id, static_cast<std::uint32_t>(CAN_ERR_BUSOFF | CAN_ERR_CRTL));
      EXPECT_EQ(r.frame.data[1], CAN_ERR_CRTL_TX_PASSIVE);
    }
    // Byte for byte what our formatter writes for the same frame and stamp.
    char buf[candump::kMaxLineChars];
    const std::size_t n = candump::format_line(r.frame, "vcan0", buf, sizeof(buf));
    EXPECT_EQ(std::string(buf, n), lines[i] + "\n");
  }
  std::remove(cap.c_str());
}

TEST(Interop, CanplayerPlaysOurRecordedLogAndWeReceiveItUnchanged) {
  REQUIRE_VCAN();
  MonotonicClock clock;
  const std::string log = tmp("recorded.log");
  const std::string log2 = tmp("replayed.log");
  std::vector<CanFrame> frames = frame_set();
  {
    // Record what our receiver sees (kernel stamps, like candump) while our sender transmits.
    SocketCanBus tx(clock), rx(clock);
    ASSERT_EQ(tx.open(config()), Status::Ok);
    SocketCanConfig c = config();
    c.stamps = StampSource::Kernel;
    ASSERT_EQ(rx.open(c), Status::Ok);
    char buffer[8192];
    CanLogRecorder recorder;
    ASSERT_EQ(recorder.open(log.c_str(), buffer, sizeof(buffer)), Status::Ok);
    RecordingCanBus rec(rx, recorder, "vcan0");
    for (const CanFrame& f : frames) {
      ASSERT_EQ(tx.send(f), Status::Ok);
      CanFrame out;
      ASSERT_EQ(rec.receive(out, clock.now_ns() + 500 * kMs), Status::Ok);
      ::usleep(2000);  // spread the stamps: canplayer reproduces the gaps
    }
    ASSERT_EQ(recorder.close(), Status::Ok);
  }
  const std::vector<std::string> recorded = lines_of(read_all(log));
  ASSERT_EQ(recorded.size(), frames.size());

  SocketCanBus rx(clock);
  SocketCanConfig c = config();
  c.stamps = StampSource::Kernel;
  ASSERT_EQ(rx.open(c), Status::Ok);
  char buffer[8192];
  CanLogRecorder recorder;
  ASSERT_EQ(recorder.open(log2.c_str(), buffer, sizeof(buffer)), Status::Ok);
  RecordingCanBus rec(rx, recorder, "vcan0");
  const std::int64_t t0 = clock.now_ns();
  ASSERT_EQ(sh("canplayer -I " + log), 0);  // plays to vcan0, the interface named in the log
  const std::int64_t played_ns = clock.now_ns() - t0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    CanFrame out;
    ASSERT_EQ(rec.receive(out, clock.now_ns() + 500 * kMs), Status::Ok) << i;
    EXPECT_TRUE(same_frame(out, frames[i])) << i;
  }
  CanFrame out;
  EXPECT_EQ(rx.receive(out, clock.now_ns() + 50 * kMs), Status::Empty);
  ASSERT_EQ(recorder.close(), Status::Ok);
  const std::vector<std::string> replayed = lines_of(read_all(log2));
  ASSERT_EQ(replayed.size(), recorded.size());
  for (std::size_t i = 0; i < recorded.size(); ++i) EXPECT_EQ(after_stamp(replayed[i]), after_stamp(recorded[i]));
  // canplayer honoured the recorded gaps (~2 ms each).
  candump::Record a, b;
  ASSERT_EQ(candump::parse_line(recorded.front().data(), recorded.front().size(), a), candump::LineKind::Frame);
  ASSERT_EQ(candump::parse_line(recorded.back().data(), recorded.back().size(), b), candump::LineKind::Frame);
  EXPECT_GE(played_ns, (b.frame.stamp_ns - a.frame.stamp_ns) / 2);
  std::remove(log.c_str());
  std::remove(log2.c_str());
}

// ---- sustained reception ---------------------------------------------------------------------

struct RxResult {
  std::uint64_t received = 0;
  std::uint64_t out_of_sequence = 0;
  double seconds = 0;        // from the call to the last frame
  double stamp_seconds = 0;  // first to last kernel receive stamp: the delivered rate
  std::uint64_t kernel_drops = 0;
  double rate() const { return stamp_seconds > 0 ? static_cast<double>(received - 1) / stamp_seconds : 0.0; }
};

// Receives `expected` frames of ID id whose payload is a little-endian sequence counter.
RxResult receive_sequence(SocketCanBus& rx, MonotonicClock& clock, std::uint64_t expected, std::uint32_t id,
                          std::uint64_t first_seq, std::int64_t max_ns) {
  RxResult r;
  const std::int64_t t0 = clock.now_ns();
  std::uint64_t next = first_seq;
  std::int64_t first_stamp = 0, last_stamp = 0;
  CanFrame out;
  // One deadline for the whole run: under UML reading the clock is a system call (no vDSO), and a
  // clock read per frame would cost more than the reception itself.
  const std::int64_t deadline = t0 + max_ns;
  while (r.received < expected && rx.receive(out, deadline) == Status::Ok) {
    if (out.id != id) continue;
    std::uint64_t seq = 0;
    for (int k = 7; k >= 0; --k) seq = (seq << 8) | out.data[k];
    if (seq != next) ++r.out_of_sequence;
    next = seq + 1;
    if (r.received == 0) first_stamp = out.stamp_ns;
    last_stamp = out.stamp_ns;
    ++r.received;
  }
  r.stamp_seconds = static_cast<double>(last_stamp - first_stamp) * 1e-9;
  r.seconds = static_cast<double>(clock.now_ns() - t0) * 1e-9;
  r.kernel_drops = rx.stats().rx_dropped;
  return r;
}

struct BenchAttempt {
  RxResult rx;
  std::uint64_t refused = 0;
  double send_rate = 0;  // what the sender achieved (frames/s over its own run)
};

// One run: a sender thread transmits kFrames in bursts of 64 frames every 8 ms (8,000 frames/s on
// average), one sendmmsg() each (under UML a system call costs a few hundred microseconds, one per
// frame could not keep up); the receiver counts, checks the sequence and the kernel drop counter.
BenchAttempt run_rx_bench(std::uint64_t frames) {
  BenchAttempt a;
  MonotonicClock clock;
  SocketCanBus rx(clock);
  if (rx.open(config()) != Status::Ok) return a;
  std::atomic<std::uint64_t> refused{0};
  std::atomic<std::int64_t> send_ns{0};
  std::thread sender([&] {
    MonotonicClock sclock;
    SocketCanBus tx(sclock);
    if (tx.open(config()) != Status::Ok) return;
    CanFrame burst[SocketCanBus::kTxBatch];
    const std::int64_t start = sclock.now_ns();
    std::int64_t due = start;
    for (std::uint64_t seq = 0, guard = 0; seq < frames && guard < 4 * frames; ++guard) {
      std::size_t n = 0;
      for (; n < SocketCanBus::kTxBatch && seq + n < frames; ++n) {
        CanFrame& f = burst[n];
        f.id = 0x2A0;
        f.dlc = 8;
        for (int k = 0; k < 8; ++k) f.data[k] = static_cast<std::uint8_t>((seq + n) >> (8 * k));
      }
      std::size_t sent = 0;
      if (tx.send_batch(burst, n, sent) != Status::Ok) refused += n - sent;
      seq += sent;
      due += static_cast<std::int64_t>(n) * 125000;  // 125 us per frame
      sclock.sleep_until_ns(due);
    }
    send_ns = sclock.now_ns() - start;
  });
  a.rx = receive_sequence(rx, clock, frames, 0x2A0, 0, 8000 * kMs);
  sender.join();
  a.refused = refused.load();
  a.send_rate = send_ns.load() > 0 ? static_cast<double>(frames) * 1e9 / static_cast<double>(send_ns.load()) : 0.0;
  return a;
}

TEST(RxBench, Sustained8000FramesPerSecondWithoutLoss) {
  REQUIRE_VCAN();
  constexpr std::uint64_t kFrames = 16000;  // 2 s at 8,000 frames/s (1 Mbit/s classic-CAN ceiling)
  // Loss is a failure on every attempt. The rate depends on the sender getting the CPU: on a loaded
  // machine it can fall behind, so up to three attempts must show one at the ceiling.
  double best = 0;
  for (int attempt = 1; attempt <= 3 && best <= 7000.0; ++attempt) {
    const BenchAttempt a = run_rx_bench(kFrames);
    const RxResult& r = a.rx;
    std::printf("RxBench our sender, attempt %d: %llu/%llu frames received, %.0f frames/s between first and last "
                "stamp (sender achieved %.0f frames/s), out of sequence %llu, kernel drops %llu, refused sends %llu\n",
                attempt, static_cast<unsigned long long>(r.received), static_cast<unsigned long long>(kFrames),
                r.rate(), a.send_rate, static_cast<unsigned long long>(r.out_of_sequence),
                static_cast<unsigned long long>(r.kernel_drops), static_cast<unsigned long long>(a.refused));
    ASSERT_EQ(r.received, kFrames);
    ASSERT_EQ(r.out_of_sequence, 0u);
    ASSERT_EQ(r.kernel_drops, 0u);
    EXPECT_LT(r.rate(), 9000.0);
    if (r.rate() > best) best = r.rate();
  }
  EXPECT_GT(best, 7000.0) << "reception never reached the 8,000 frames/s ceiling";
}

// cangen writes one frame per system call, which UML cannot do 8,000 times a second: this checks
// reception from an independent sender without loss at 1,000 frames/s.
TEST(RxBench, CangenSenderWithoutLoss) {
  REQUIRE_VCAN();
  constexpr std::uint64_t kFrames = 1000;
  MonotonicClock clock;
  SocketCanBus rx(clock);
  ASSERT_EQ(rx.open(config()), Status::Ok);
  // cangen: ID 0x2A1, 8 bytes, payload an incrementing 64-bit counter, bursts of 10 every 10 ms.
  const std::string out = tmp("cangen.out");
  const pid_t pid = spawn({"cangen", "vcan0", "-I", "2A1", "-L", "8", "-D", "i", "-g", "10", "-c", "10", "-n",
                           std::to_string(kFrames)},
                          out);
  ASSERT_GT(pid, 0) << "cangen not found (package can-utils)";
  const RxResult r = receive_sequence(rx, clock, kFrames, 0x2A1, 1, 20000 * kMs);
  EXPECT_EQ(wait_exit(pid, 20), 0);
  std::printf("RxBench cangen: %llu/%llu frames, %.0f frames/s between first and last stamp, out of sequence %llu, "
              "kernel drops %llu\n",
              static_cast<unsigned long long>(r.received), static_cast<unsigned long long>(kFrames), r.rate(), static_cast<unsigned long long>(r.out_of_sequence),
              static_cast<unsigned long long>(r.kernel_drops));
  EXPECT_EQ(r.received, kFrames);
  EXPECT_LE(r.out_of_sequence, 1u);  // the first counter value cangen uses is version dependent
  EXPECT_EQ(r.kernel_drops, 0u);
  std::remove(out.c_str());
}

}  // namespace
}  // namespace slipnav
