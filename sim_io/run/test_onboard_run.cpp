#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "components/flight/FlightSystem.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "sim_io/run/OnboardRun.hpp"

namespace slipnav::run {

namespace {

std::string temp_dir() {
  char tmpl[] = "/tmp/slipnav-run-XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d == nullptr ? std::string("/tmp") : std::string(d);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count_lines(const std::string& text) {
  std::size_t n = 0;
  for (char ch : text) n += ch == '\n' ? 1 : 0;
  return n;
}

config::RoverConfig test_config(const std::string& out_dir) {
  config::RoverConfig c;
  c.record.out_dir = out_dir;
  c.record.run_name = "t";
  c.realtime.fifo_priority = 0;
  c.realtime.lock_memory = false;
  c.arena_bytes = 1 << 20;
  return c;
}

// A program that counts its hooks, to check the run's sequence.
struct Hooks {
  int builds = 0, starts = 0, periods = 0, stops = 0;
};
Hooks g_hooks;

class CountingProgram final : public FlightProgram {
 public:
  CountingProgram(const config::RoverConfig& config, Clock& clock, bool fail_init)
      : inner_(make_reference_program(config, clock)), fail_init_(fail_init) {}
  const char* name() const override { return "counting"; }
  Topology& topology() override { return inner_->topology(); }
  Scheduler& scheduler() override { return inner_->scheduler(); }
  EventLog& events() override { return inner_->events(); }
  TelemetryTable& telemetry() override { return inner_->telemetry(); }
  bool init(const OnboardContext& ctx, std::string& why) override {
    ++g_hooks.builds;
    if (fail_init_) {
      why = "no CAN interface";
      return false;
    }
    return inner_->init(ctx, why);
  }
  bool start(const OnboardContext&, std::string&) override {
    ++g_hooks.starts;
    return true;
  }
  void on_period(const OnboardContext&) override { ++g_hooks.periods; }
  void on_stop(const OnboardContext&) override { ++g_hooks.stops; }

 private:
  std::unique_ptr<FlightProgram> inner_;
  bool fail_init_;
};

std::unique_ptr<FlightProgram> make_counting(const config::RoverConfig& config, Clock& clock) {
  return std::make_unique<CountingProgram>(config, clock, false);
}
std::unique_ptr<FlightProgram> make_failing(const config::RoverConfig& config, Clock& clock) {
  return std::make_unique<CountingProgram>(config, clock, true);
}

}  // namespace

TEST(OnboardRun, SimClockRunExecutesEveryTickWithoutHeapAndWritesTheRecord) {
  ASSERT_TRUE(heap::counting_works());
  const std::string dir = temp_dir();
  config::RoverConfig c = test_config(dir);
  c.duration_s = 2.0;
  c.record.telemetry_period_s = 0.5;
  RunOptions o;
  o.use_sim_clock = true;
  o.apply_realtime = false;
  g_hooks = Hooks{};
  const RunResult r = run_onboard_ex(c, make_counting, o);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.ticks, 201u);  // 2 s at 100 Hz, both ends included
  EXPECT_EQ(r.deadline_overruns, 0u);
  EXPECT_EQ(r.heap_allocations_after_init, 0u);
  EXPECT_EQ(r.stop_signal, 0);
  EXPECT_EQ(g_hooks.builds, 1);
  EXPECT_EQ(g_hooks.starts, 1);
  EXPECT_EQ(g_hooks.periods, 4);  // every 50 ticks
  EXPECT_EQ(g_hooks.stops, 1);
  const std::string summary = read_file(dir + "/t/summary.json");
  EXPECT_NE(summary.find("\"cycles\": 201"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"stop_reason\": \"duration\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"heap_allocations_after_init\": 0"), std::string::npos) << summary;
  // Header + 4 periodic snapshots + the final one.
  EXPECT_EQ(count_lines(read_file(dir + "/t/telemetry.csv")), 6u);
}

TEST(OnboardRun, SigtermStopsTheMonotonicLoopCleanlyAndFlushesTheLogs) {
  const std::string dir = temp_dir();
  config::RoverConfig c = test_config(dir);
  c.duration_s = 0.0;  // until a signal
  RunOptions o;
  o.apply_realtime = false;
  std::thread killer([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    kill(getpid(), SIGTERM);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = run_onboard_ex(c, make_reference_program, o);
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  killer.join();
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.stop_signal, SIGTERM);
  EXPECT_GT(r.ticks, 5u);  // ~30 ticks in 300 ms on the monotonic clock
  EXPECT_LT(elapsed, std::chrono::seconds(20));
  EXPECT_EQ(r.heap_allocations_after_init, 0u);
  const std::string summary = read_file(dir + "/t/summary.json");
  EXPECT_NE(summary.find("\"stop_reason\": \"SIGTERM\""), std::string::npos) << summary;
  // Final snapshot written and flushed even though the run stopped between periods.
  EXPECT_GE(count_lines(read_file(dir + "/t/telemetry.csv")), 2u);
}

TEST(OnboardRun, FailedBuildStopsBeforeTheLoop) {
  const std::string dir = temp_dir();
  config::RoverConfig c = test_config(dir);
  c.duration_s = 1.0;
  RunOptions o;
  o.use_sim_clock = true;
  o.apply_realtime = false;
  g_hooks = Hooks{};
  const RunResult r = run_onboard_ex(c, make_failing, o);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.ticks, 0u);
  EXPECT_EQ(g_hooks.builds, 1);
  EXPECT_EQ(g_hooks.starts, 0);
}

TEST(OnboardRun, TooSmallArenaIsReportedAsInitFailure) {
  const std::string dir = temp_dir();
  config::RoverConfig c = test_config(dir);
  c.arena_bytes = 4096;  // the reference workload needs 80 000 bytes
  c.duration_s = 1.0;
  RunOptions o;
  o.use_sim_clock = true;
  o.apply_realtime = false;
  const RunResult r = run_onboard_ex(c, make_reference_program, o);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.ticks, 0u);
}

TEST(OnboardRun, UncreatableRecordDirIsRefused) {
  config::RoverConfig c = test_config("/proc/slipnav-cannot-be-here");
  c.duration_s = 1.0;
  RunOptions o;
  o.use_sim_clock = true;
  o.apply_realtime = false;
  const RunResult r = run_onboard_ex(c, make_reference_program, o);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.ticks, 0u);
}

}  // namespace slipnav::run

namespace slipnav::run {
namespace {

// rover.yaml's navigation defaults are the flight topology's own (a file without the keys flies as sitl).
TEST(FlightProgram, NavigationKeysDefaultToTheFlightDefaults) {
  const config::NavigationKeys keys;
  EXPECT_FALSE(keys.enabled);
  EXPECT_FALSE(keys.has_goal());
  EXPECT_EQ(keys.max_speed_mps, PathFollowerConfig{}.max_speed_mps);
  EXPECT_EQ(keys.slip_check_pct, SlipCheckConfig{}.limit_pct);
  EXPECT_FALSE(FlightConfig{}.navigation.enabled);
}

// The flight program refuses what it cannot fly before it opens anything, naming the key; the run
// then exits 2 (a refused configuration) and never reaches the loop.
TEST(FlightProgram, RefusesWhatItCannotFlyNamingTheKey) {
  const std::string dir = temp_dir();
  struct Case {
    const char* key;
    void (*edit)(config::RoverConfig&);
  } cases[] = {
      {"key 'tick_hz'", [](config::RoverConfig& c) { c.tick_hz = 50; }},
      {"key 'can.backend'", [](config::RoverConfig& c) { c.can.backend = "loopback"; }},
      {"key 'camera.source'", [](config::RoverConfig& c) { c.camera.source = "v4l2"; }},
      {"key 'navigation.enabled'", [](config::RoverConfig& c) {
         c.navigation.enabled = true;  // with camera.source none: nothing to plan over
         c.navigation.goal_x_m = 5.0;
         c.navigation.goal_y_m = 0.0;
       }},
      {"key 'models.terrain'", [](config::RoverConfig&) {}},
      {"key 'models.terrain'", [](config::RoverConfig& c) {
         c.models.terrain = "/nonexistent/terrain.model";
         c.models.stereo_calibration = "/nonexistent/cal.yaml";
       }},
  };
  for (const Case& k : cases) {
    config::RoverConfig cfg = test_config(dir);
    cfg.arena_bytes = 64u << 20;
    k.edit(cfg);
    SimClock clock(0);
    std::unique_ptr<FlightProgram> p = make_flight_program(cfg, clock);
    ASSERT_TRUE(p);
    EXPECT_STREQ(p->name(), "flight");
    std::string why;
    const OnboardContext ctx{cfg, clock, ""};
    EXPECT_FALSE(p->init(ctx, why));
    EXPECT_EQ(why.rfind(k.key, 0), 0u) << why;

    std::FILE* log = std::tmpfile();
    ASSERT_NE(log, nullptr);
    RunOptions options;
    options.use_sim_clock = true;
    options.apply_realtime = false;
    options.log = log;
    cfg.duration_s = 0.1;
    const RunResult r = run_onboard_ex(cfg, make_flight_program, options);
    EXPECT_EQ(r.exit_code, 2) << k.key;
    EXPECT_EQ(r.ticks, 0u);
    std::fclose(log);
  }
}

}  // namespace
}  // namespace slipnav::run
