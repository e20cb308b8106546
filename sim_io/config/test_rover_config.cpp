#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "sim_io/config/RoverConfig.hpp"

namespace slipnav::config {

namespace {

// Parses `yaml`; expects a refusal naming `key` with a reason containing `reason_part`.
void expect_refused(const std::string& yaml, const std::string& key, const std::string& reason_part) {
  RoverConfig c;
  ConfigError e;
  EXPECT_FALSE(parse_rover_config(yaml, "test.yaml", c, e)) << yaml;
  EXPECT_EQ(e.key, key) << yaml << " -> " << e.message();
  EXPECT_NE(e.reason.find(reason_part), std::string::npos) << yaml << " -> " << e.message();
  EXPECT_NE(e.message().find("test.yaml"), std::string::npos);
  if (!key.empty()) {
    EXPECT_NE(e.message().find("'" + key + "'"), std::string::npos) << e.message();
  }
}

RoverConfig parse_ok(const std::string& yaml) {
  RoverConfig c;
  ConfigError e;
  EXPECT_TRUE(parse_rover_config(yaml, "test.yaml", c, e)) << e.message();
  return c;
}

std::string temp_dir() {
  char tmpl[] = "/tmp/slipnav-config-XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d == nullptr ? std::string("/tmp") : std::string(d);
}

}  // namespace

TEST(RoverConfig, MissingKeysTakeTheDocumentedDefaults) {
  const RoverConfig c = parse_ok("tick_hz: 50\n");
  const RoverConfig d;
  EXPECT_EQ(c.tick_hz, 50);
  EXPECT_EQ(c.can.interface, d.can.interface);
  EXPECT_EQ(c.can.backend, "socketcan");
  EXPECT_EQ(c.realtime.fifo_priority, 50);
  EXPECT_TRUE(c.realtime.lock_memory);
  EXPECT_EQ(c.realtime.cpu, -1);
  EXPECT_EQ(c.arena_bytes, 64ull << 20);
  EXPECT_DOUBLE_EQ(c.record.telemetry_period_s, 1.0);
  EXPECT_EQ(c.camera.source, "none");
}

TEST(RoverConfig, TrailingCommentsAreNotPartOfStrings) {
  const RoverConfig c = parse_ok("can:\n  interface: vcan0   # the test bus\n  backend: loopback # x\n");
  EXPECT_EQ(c.can.interface, "vcan0");
  EXPECT_EQ(c.can.backend, "loopback");
}

TEST(RoverConfig, ColonsInCommentsDoNotChangeValues) {
  const RoverConfig c = parse_ok(
      "# header: with a colon\ncan:\n  interface: vcan0   # bus: the test one\n"
      "camera:\n  sync: none  # playback: at start\n  image_dir: \"/tmp\"  # quoted: fine\n"
      "record:\n  run_name: \"a#b\"  # '#' inside quotes is kept\n");
  EXPECT_EQ(c.can.interface, "vcan0");
  EXPECT_EQ(c.camera.sync, "none");
  EXPECT_EQ(c.camera.image_dir, "/tmp");
  EXPECT_EQ(c.record.run_name, "a#b");
}

TEST(RoverConfig, ReadsTheRoverGeometryAndFlightKeys) {
  const RoverConfig c = parse_ok(
      "rover:\n  kind: differential_drive\n  wheel_count: 2\n  wheel_radius_m: 0.12\n  track_width_m: 0.55\n"
      "  wheelbase_m: 0.4\n  ticks_per_rev: 2048\n"
      "camera:\n  channels: 1\n  sync: none\nmodels:\n  learn_online: false\n");
  EXPECT_EQ(c.rover.kind, "differential_drive");
  EXPECT_EQ(c.rover.wheel_count, 2);
  EXPECT_DOUBLE_EQ(c.rover.wheel_radius_m, 0.12);
  EXPECT_DOUBLE_EQ(c.rover.track_width_m, 0.55);
  EXPECT_DOUBLE_EQ(c.rover.wheelbase_m, 0.4);
  EXPECT_EQ(c.rover.ticks_per_rev, 2048);
  EXPECT_EQ(c.camera.channels, 1);
  EXPECT_EQ(c.camera.sync, "none");
  EXPECT_FALSE(c.models.learn_online);
  const RoverConfig d = parse_ok("tick_hz: 100\n");
  EXPECT_EQ(d.rover.kind, "rocker_bogie6");
  EXPECT_EQ(d.rover.wheel_count, 6);
  EXPECT_EQ(d.camera.sync, "first_can_frame");
  EXPECT_TRUE(d.models.learn_online);
}

TEST(RoverConfig, ReadsEveryKindOfValue) {
  const RoverConfig c = parse_ok(
      "%YAML:1.0\n---\n"
      "tick_hz: 200\nduration_s: 2.5\narena_bytes: 1048576\n"
      "can:\n  backend: loopback\n  interface: vcan0\n"
      "realtime:\n  fifo_priority: 0\n  lock_memory: false\n  cpu: 1\n"
      "record:\n  enabled: 0\n  out_dir: /tmp/x\n  telemetry_period_s: 0.25\n");
  EXPECT_EQ(c.tick_hz, 200);
  EXPECT_DOUBLE_EQ(c.duration_s, 2.5);
  EXPECT_EQ(c.arena_bytes, 1048576u);
  EXPECT_EQ(c.can.backend, "loopback");
  EXPECT_EQ(c.can.interface, "vcan0");
  EXPECT_EQ(c.realtime.fifo_priority, 0);
  EXPECT_FALSE(c.realtime.lock_memory);
  EXPECT_EQ(c.realtime.cpu, 1);
  EXPECT_FALSE(c.record.enabled);
  EXPECT_DOUBLE_EQ(c.record.telemetry_period_s, 0.25);
}

TEST(RoverConfig, TheShippedDefaultFileIsValidAndEqualsTheBuiltInDefaults) {
  RoverConfig c;
  ConfigError e;
  ASSERT_TRUE(load_rover_config(SLIPNAV_DEFAULT_ROVER_YAML, c, e)) << e.message();
  const RoverConfig d;
  EXPECT_EQ(c.tick_hz, d.tick_hz);
  EXPECT_EQ(c.arena_bytes, d.arena_bytes);
  EXPECT_EQ(c.duration_s, d.duration_s);
  EXPECT_EQ(c.health_max_silence_s, d.health_max_silence_s);
  EXPECT_EQ(c.can.backend, d.can.backend);
  EXPECT_EQ(c.can.interface, d.can.interface);
  EXPECT_EQ(c.can.log_path, d.can.log_path);
  EXPECT_EQ(c.camera.source, d.camera.source);
  EXPECT_EQ(c.camera.device, d.camera.device);
  EXPECT_EQ(c.camera.rate_hz, d.camera.rate_hz);
  EXPECT_EQ(c.realtime.fifo_priority, d.realtime.fifo_priority);
  EXPECT_EQ(c.realtime.lock_memory, d.realtime.lock_memory);
  EXPECT_EQ(c.realtime.cpu, d.realtime.cpu);
  EXPECT_EQ(c.record.enabled, d.record.enabled);
  EXPECT_EQ(c.record.out_dir, d.record.out_dir);
  EXPECT_EQ(c.record.telemetry_period_s, d.record.telemetry_period_s);
  EXPECT_EQ(c.models.dir, d.models.dir);
  EXPECT_EQ(c.models.terrain, d.models.terrain);
  EXPECT_EQ(c.models.learn_online, d.models.learn_online);
  EXPECT_EQ(c.pose.source, d.pose.source);
  EXPECT_EQ(c.rover.kind, d.rover.kind);
  EXPECT_EQ(c.rover.wheel_count, d.rover.wheel_count);
  EXPECT_EQ(c.rover.wheel_radius_m, d.rover.wheel_radius_m);
  EXPECT_EQ(c.rover.track_width_m, d.rover.track_width_m);
  EXPECT_EQ(c.rover.wheelbase_m, d.rover.wheelbase_m);
  EXPECT_EQ(c.rover.ticks_per_rev, d.rover.ticks_per_rev);
  EXPECT_EQ(c.camera.channels, d.camera.channels);
  EXPECT_EQ(c.camera.sync, d.camera.sync);
  EXPECT_FALSE(c.navigation.enabled);
  EXPECT_FALSE(c.navigation.has_goal());
  EXPECT_EQ(c.navigation.max_speed_mps, d.navigation.max_speed_mps);
  EXPECT_EQ(c.navigation.slip_check_pct, d.navigation.slip_check_pct);
}

TEST(RoverConfig, ReadsTheNavigationKeys) {
  const RoverConfig off = parse_ok("tick_hz: 100\n");
  EXPECT_FALSE(off.navigation.enabled);
  EXPECT_FALSE(off.navigation.has_goal());
  EXPECT_DOUBLE_EQ(off.navigation.max_speed_mps, 0.2);
  EXPECT_DOUBLE_EQ(off.navigation.slip_check_pct, 40.0);
  const RoverConfig c = parse_ok(
      "navigation:\n  enabled: true\n  goal_x_m: 12.5\n  goal_y_m: -3\n  max_speed_mps: 0.15\n  slip_check_pct: 0\n");
  EXPECT_TRUE(c.navigation.enabled);
  ASSERT_TRUE(c.navigation.has_goal());
  EXPECT_DOUBLE_EQ(c.navigation.goal_x_m, 12.5);
  EXPECT_DOUBLE_EQ(c.navigation.goal_y_m, -3.0);
  EXPECT_DOUBLE_EQ(c.navigation.max_speed_mps, 0.15);
  EXPECT_DOUBLE_EQ(c.navigation.slip_check_pct, 0.0);
  // A goal without navigation is kept (and does nothing): switching navigation on is one key.
  const RoverConfig g = parse_ok("navigation:\n  goal_x_m: 1\n  goal_y_m: 2\n");
  EXPECT_FALSE(g.navigation.enabled);
  EXPECT_TRUE(g.navigation.has_goal());
}

TEST(RoverConfig, RefusesBadNavigationKeysNamingTheKey) {
  const std::string on = "navigation:\n  enabled: true\n";
  expect_refused(on, "navigation.goal_x_m", "required when navigation.enabled");
  expect_refused(on + "  goal_x_m: 3\n", "navigation.goal_y_m", "both goal_x_m and goal_y_m");
  expect_refused(on + "  goal_y_m: 3\n", "navigation.goal_x_m", "both goal_x_m and goal_y_m");
  expect_refused(on + "  goal_x_m: .nan\n  goal_y_m: 0\n", "navigation.goal_x_m", "must be in");
  expect_refused(on + "  goal_x_m: 0\n  goal_y_m: .inf\n", "navigation.goal_y_m", "must be in");
  expect_refused(on + "  goal_x_m: 2e6\n  goal_y_m: 0\n", "navigation.goal_x_m", "must be in");
  expect_refused(on + "  goal_x_m: east\n  goal_y_m: 0\n", "navigation.goal_x_m", "expects a number");
  expect_refused(on + "  goal_x_m: 1\n  goal_y_m: 0\n  max_speed_mps: -0.1\n", "navigation.max_speed_mps", "(0, 5]");
  expect_refused(on + "  goal_x_m: 1\n  goal_y_m: 0\n  max_speed_mps: 0\n", "navigation.max_speed_mps", "(0, 5]");
  expect_refused(on + "  goal_x_m: 1\n  goal_y_m: 0\n  slip_check_pct: -1\n", "navigation.slip_check_pct", "[0, 100]");
  expect_refused(on + "  goal_x_m: 1\n  goal_y_m: 0\n  slip_check_pct: 150\n", "navigation.slip_check_pct", "[0, 100]");
  expect_refused("navigation:\n  enabled: maybe\n", "navigation.enabled", "true/false");
  expect_refused("navigation:\n  goal: 1\n", "navigation.goal", "unknown key");
  expect_refused("navigation: on\n", "navigation", "expects a map");
  // A config filled in code (slipnav run --out re-validates) is held to the same rules.
  RoverConfig c;
  c.navigation.enabled = true;
  ConfigError e;
  EXPECT_FALSE(validate_rover_config(c, e));
  EXPECT_EQ(e.key, "navigation.goal_x_m");
  c.navigation.goal_x_m = 1.0;
  c.navigation.goal_y_m = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(validate_rover_config(c, e));
  EXPECT_EQ(e.key, "navigation.goal_y_m");
  c.navigation.goal_y_m = 0.0;
  EXPECT_TRUE(validate_rover_config(c, e)) << e.message();
}

TEST(RoverConfig, RefusesBadValuesNamingTheKey) {
  expect_refused("tick_hz: 0\n", "tick_hz", "[1, 1000]");
  expect_refused("tick_hz: 3\n", "tick_hz", "whole nanoseconds");
  expect_refused("tick_hz: fast\n", "tick_hz", "expects an integer");
  expect_refused("config_version: 2\n", "config_version", "[1, 1]");
  expect_refused("duration_s: -1\n", "duration_s", "must be in");
  expect_refused("arena_bytes: 10\n", "arena_bytes", "must be in");
  expect_refused("arena_bytes: 4096.5\n", "arena_bytes", "whole number");
  expect_refused("can:\n  backend: serial\n", "can.backend", "one of socketcan, log, loopback");
  expect_refused("can:\n  interface: \"\"\n", "can.interface", "SocketCAN interface");
  expect_refused("can:\n  interface: averyveryverylongname\n", "can.interface", "15 characters");
  expect_refused("can:\n  interface: 7\n", "can.interface", "expects a string");
  expect_refused("can:\n  backend: log\n", "can.log_path", "required");
  expect_refused("can:\n  backend: log\n  log_path: /no/such/can.log\n", "can.log_path", "cannot read");
  expect_refused("can: 3\n", "can", "expects a map");
  expect_refused("realtime:\n  fifo_priority: 100\n", "realtime.fifo_priority", "[0, 99]");
  expect_refused("realtime:\n  lock_memory: maybe\n", "realtime.lock_memory", "true/false");
  expect_refused("realtime:\n  lock_memory: 2\n", "realtime.lock_memory", "true/false");
  expect_refused("realtime:\n  cpu: -2\n", "realtime.cpu", "[-1, 1023]");
  expect_refused("camera:\n  source: image_dir\n", "camera.image_dir", "required");
  expect_refused("camera:\n  source: image_dir\n  image_dir: /no/such/dir\n", "camera.image_dir", "no such directory");
  expect_refused("camera:\n  rate_hz: 0\n", "camera.rate_hz", "(0, 100]");
  const std::string aravis = "camera:\n  source: aravis\n  channels: 1\n";
  expect_refused(aravis, "camera.left_id", "required");
  expect_refused(aravis + "  left_id: A\n", "camera.right_id", "required");
  expect_refused(aravis + "  left_id: A\n  right_id: A\n", "camera.right_id", "same camera");
  expect_refused("camera:\n  source: aravis\n  left_id: A\n  right_id: B\n", "camera.pixel_format", "Mono8 gives grey");
  expect_refused(aravis + "  left_id: A\n  right_id: B\n  pixel_format: Mono16\n", "camera.pixel_format",
                 "one of Mono8, BayerRG8, RGB8");
  expect_refused(aravis + "  left_id: A\n  right_id: B\n  frame_rate_hz: 0\n", "camera.frame_rate_hz", "(0, 100]");
  expect_refused(aravis + "  left_id: A\n  right_id: B\n  frame_rate_hz: 20\n  pair_tolerance_ms: 25\n",
                 "camera.pair_tolerance_ms", "half a frame period");
  expect_refused("camera:\n  source: usb\n", "camera.source", "one of none, image_dir, aravis, v4l2");
  expect_refused("record:\n  out_dir: \"\"\n", "record.out_dir", "required");
  expect_refused("record:\n  run_name: a/b\n", "record.run_name", "'/'");
  expect_refused("record:\n  telemetry_period_s: 0\n", "record.telemetry_period_s", "must be in");
  expect_refused("health_max_silence_s: 0.001\n", "health_max_silence_s", "two master ticks");
  expect_refused("rover:\n  kind: tank\n", "rover.kind", "one of rocker_bogie6, differential_drive");
  expect_refused("rover:\n  wheel_count: 4\n", "rover.wheel_count", "must be 6");
  expect_refused("rover:\n  kind: differential_drive\n  wheel_count: 6\n", "rover.wheel_count", "2 or 4");
  expect_refused("rover:\n  wheel_radius_m: 0\n", "rover.wheel_radius_m", "must be in");
  expect_refused("rover:\n  ticks_per_rev: 0\n", "rover.ticks_per_rev", "must be in");
  expect_refused("camera:\n  channels: 2\n", "camera.channels", "1 or 3");
  expect_refused("camera:\n  sync: gps\n", "camera.sync", "one of first_can_frame, none");
  expect_refused("models:\n  learn_online: sometimes\n", "models.learn_online", "true/false");
  expect_refused("pose:\n  source: gps\n", "pose.source", "vo");
  expect_refused("pose:\n  source: stream\n", "pose.source", "image_dir");
}

TEST(RoverConfig, RefusesUnknownAndDuplicatedKeys) {
  expect_refused("tick_hz: 100\ntickhz: 100\n", "tickhz", "unknown key");
  expect_refused("can:\n  interfce: can0\n", "can.interfce", "unknown key");
  expect_refused("tick_hz: 100\ntick_hz: 50\n", "tick_hz", "more than once");
}

TEST(RoverConfig, RefusesUnparsableFilesAndMissingFiles) {
  expect_refused("tick_hz: [1\n", "", "line 1: a value may not start with a YAML indicator");
  RoverConfig c;
  ConfigError e;
  EXPECT_FALSE(load_rover_config("/no/such/rover.yaml", c, e));
  EXPECT_NE(e.message().find("/no/such/rover.yaml"), std::string::npos);
  EXPECT_NE(e.reason.find("cannot open"), std::string::npos);
}

// OpenCV's YAML parser never sees a text of another shape: this one made it loop forever (found
// by fuzz_rover_config in CI); each refusal names the line.
TEST(RoverConfig, RefusesTextsOfAnotherShapeBeforeTheParserSeesThem) {
  expect_refused(" in:J\n\n1mo-use \ntt", "", "line 1: the first key is indented");
  expect_refused("can:\n  interface: vcan0\n1mo-use\n", "", "line 3: expected ':' after the key");
  expect_refused("tick_hz: 100\n  duration_s: 1\n", "", "line 2: indented more than the key above");
  expect_refused("can:\n    backend: loopback\n  interface: vcan0\n", "", "line 3: indentation matches no open map");
  expect_refused("can:\n\tbackend: loopback\n", "", "line 2: a tab");
  expect_refused("can:\n  backend:\tloopback\n", "", "line 2: a tab");
  expect_refused("can:\n  interface: v[0]\n", "", "line 2: lists and flow maps are not used here");
  expect_refused("tick_hz: 100\n---\n", "", "line 2: one document only");
  expect_refused("%YAML 1.2\ntick_hz: 100\n", "", "line 1: the only directive is %YAML:1.0");
  expect_refused("tick_hz: 100\n%YAML:1.0\n", "", "line 2: a '%' directive after the first line");
  expect_refused("tick_hz:100\n", "", "line 1: expected a blank after ':'");
  expect_refused("can:\n  interface: &a vcan0\n", "", "line 2: a value may not start with a YAML indicator");
  expect_refused("can:\n  interface: \"vcan0\n", "", "line 2: a quoted value must end with its quote");
  expect_refused("can:\n  interface: a: b\n", "", "line 2: a second ':'");
  expect_refused("a:\n b:\n  c:\n   d: 1\n", "", "line 4: maps nested deeper");
  expect_refused(std::string("tick_hz: 1\0000\n", 13), "", "line 1: a byte that is not printable ASCII");
  expect_refused("can:\n  interface: v\xc3\xa9\n", "", "line 2: a byte that is not printable ASCII");
  // Still read: CRLF line ends, a blank-only line, negative numbers,
  // quoted paths with ':' and ',' inside, the directive and document start.
  const RoverConfig c = parse_ok(
      "%YAML:1.0\r\n---\r\nrealtime:\r\n  cpu: -1\r\n   \r\n  fifo_priority:   0\r\n"
      "record:\n  out_dir: '/tmp/a:b,c'\n");
  EXPECT_EQ(c.realtime.cpu, -1);
  EXPECT_EQ(c.realtime.fifo_priority, 0);
  EXPECT_EQ(c.record.out_dir, "/tmp/a:b,c");
}

TEST(RoverConfig, LocatesModelFilesFromTheModelsDirAndRefusesMissingOnes) {
  const std::string dir = temp_dir();
  {
    std::ofstream(dir + "/terrain.model") << "model";
  }
  const RoverConfig c = parse_ok("models:\n  dir: " + dir + "\n  terrain: terrain.model\n");
  EXPECT_EQ(c.model_path(c.models.terrain), dir + "/terrain.model");
  EXPECT_EQ(c.model_path("/abs/slip.model"), "/abs/slip.model");
  EXPECT_EQ(c.model_path(""), "");
  expect_refused("models:\n  dir: " + dir + "\n  slip: slip.model\n", "models.slip", dir + "/slip.model");
  std::remove((dir + "/terrain.model").c_str());
  rmdir(dir.c_str());
}

// An empty file has no checksum line: refused (it may be a truncated one). A file whose content is
// empty and which carries its checksum line means all defaults.
TEST(RoverConfig, EmptyContentMeansDefaultsAnEmptyFileIsRefused) {
  const std::string dir = temp_dir();
  const std::string path = dir + "/empty.yaml";
  {
    std::ofstream(path) << "\n";
  }
  RoverConfig c;
  ConfigError e;
  EXPECT_FALSE(load_rover_config(path, c, e));
  EXPECT_NE(e.reason.find("the last line is not '# crc32:"), std::string::npos) << e.message();
  ASSERT_TRUE(stamp_rover_config(path, e)) << e.message();
  EXPECT_TRUE(load_rover_config(path, c, e)) << e.message();
  EXPECT_EQ(c.tick_hz, 100);
  std::remove(path.c_str());
  rmdir(dir.c_str());
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream all;
  all << in.rdbuf();
  return all.str();
}

// The checksum line: a value changed by hand is refused naming both checksums; --stamp's function
// makes the edit loadable and replaces (not adds) a line; a bad content stamped is still refused.
TEST(RoverConfig, AFileEditedSinceItsChecksumLineIsRefusedUntilStamped) {
  const std::string dir = temp_dir();
  const std::string path = dir + "/rover.yaml";
  {
    std::ofstream(path) << "config_version: 1\ntick_hz: 100\n";
  }
  ConfigError e;
  ASSERT_TRUE(stamp_rover_config(path, e)) << e.message();
  RoverConfig c;
  ASSERT_TRUE(load_rover_config(path, c, e)) << e.message();
  std::string text = file_text(path);
  text.replace(text.find("tick_hz: 100"), 12, "tick_hz: 200");
  {
    std::ofstream(path, std::ios::binary) << text;
  }
  EXPECT_FALSE(load_rover_config(path, c, e));
  EXPECT_NE(e.reason.find(" in the file, "), std::string::npos) << e.message();
  EXPECT_NE(e.reason.find("slipnav run --config FILE --stamp"), std::string::npos) << e.message();
  ASSERT_TRUE(stamp_rover_config(path, e)) << e.message();
  ASSERT_TRUE(load_rover_config(path, c, e)) << e.message();
  EXPECT_EQ(c.tick_hz, 200);
  const std::string stamped = file_text(path);
  ASSERT_TRUE(stamp_rover_config(path, e)) << e.message();
  EXPECT_EQ(file_text(path), stamped);
  {
    std::ofstream(path, std::ios::binary) << "tick_hz: -3";  // no final newline: the stamp adds one
  }
  ASSERT_TRUE(stamp_rover_config(path, e)) << e.message();
  EXPECT_EQ(file_text(path).rfind("tick_hz: -3\n# crc32: ", 0), 0u) << file_text(path);
  EXPECT_FALSE(load_rover_config(path, c, e));  // stamped, and still refused for its own reason
  EXPECT_EQ(e.key, "tick_hz") << e.message();
  std::remove(path.c_str());
  rmdir(dir.c_str());
}

}  // namespace slipnav::config
