#pragma once
// Event codes of the rover CAN drivers (subsystem 0x11; the bus backends use 0x10).
#include <cstdint>

#include "components/framework/Events.hpp"

namespace slipnav::driver_event {
// CanRouter
constexpr std::uint16_t kUnknownId = 0x1101;       // args: first unknown id this cycle, unknown this cycle, total
constexpr std::uint16_t kMalformed = 0x1102;       // args: id, status, dlc, total malformed
constexpr std::uint16_t kRejected = 0x1103;        // args: id, status, total rejected (repeat, time backwards, ...)
constexpr std::uint16_t kFrameBudget = 0x1104;     // args: tick, frames this cycle (the per-cycle budget was reached)
constexpr std::uint16_t kBusReceiveError = 0x1105;  // args: status
constexpr std::uint16_t kHeartbeatLost = 0x1106;   // args: node, silence_ns
constexpr std::uint16_t kHeartbeatBack = 0x1107;   // args: node
constexpr std::uint16_t kNodeState = 0x1108;       // args: node, state (NodeState) when it changes
// Frame-level checks shared by the drivers
constexpr std::uint16_t kCounterJump = 0x1110;     // args: id, expected counter, received counter, frames lost
constexpr std::uint16_t kCounterRepeat = 0x1111;   // args: id, counter (frame discarded)
constexpr std::uint16_t kStale = 0x1112;           // args: id, age_ns (data flagged invalid)
constexpr std::uint16_t kRecovered = 0x1113;       // args: id, outage_ns
constexpr std::uint16_t kDeviceStatus = 0x1114;    // args: id, new status, old status
constexpr std::uint16_t kTickJump = 0x1115;        // args: id, tick delta, dt_ns (implausible, re-baselined)
constexpr std::uint16_t kTimeBackwards = 0x1116;   // args: id, stamp_ns, previous stamp_ns
constexpr std::uint16_t kImuImplausible = 0x1117;  // args: counter, |gravity| * 1e6
constexpr std::uint16_t kImuIncomplete = 0x1118;   // args: counter of the sample that never completed
// DriveCommandPublisher
constexpr std::uint16_t kSendFailed = 0x1120;      // args: id, status, total failures
constexpr std::uint16_t kCommandTimeout = 0x1121;  // args: age_ns (rover commanded to stop)
constexpr std::uint16_t kCommandRejected = 0x1122;  // args: status (set_command with out-of-range values)

// Names for events.log (init only; harmless to call more than once).
inline void name_codes(EventLog& log) {
  (void)log.name_code(kUnknownId, "can.unknown_id");
  (void)log.name_code(kMalformed, "can.malformed_frame");
  (void)log.name_code(kRejected, "can.rejected_frame");
  (void)log.name_code(kFrameBudget, "can.frame_budget_exhausted");
  (void)log.name_code(kBusReceiveError, "can.receive_error");
  (void)log.name_code(kHeartbeatLost, "can.heartbeat_lost");
  (void)log.name_code(kHeartbeatBack, "can.heartbeat_recovered");
  (void)log.name_code(kNodeState, "can.node_state");
  (void)log.name_code(kCounterJump, "driver.counter_jump");
  (void)log.name_code(kCounterRepeat, "driver.counter_repeat");
  (void)log.name_code(kStale, "driver.stale");
  (void)log.name_code(kRecovered, "driver.recovered");
  (void)log.name_code(kDeviceStatus, "driver.device_status");
  (void)log.name_code(kTickJump, "driver.tick_jump");
  (void)log.name_code(kTimeBackwards, "driver.time_backwards");
  (void)log.name_code(kImuImplausible, "imu.implausible_gravity");
  (void)log.name_code(kImuIncomplete, "imu.incomplete_sample");
  (void)log.name_code(kSendFailed, "drive.send_failed");
  (void)log.name_code(kCommandTimeout, "drive.command_timeout");
  (void)log.name_code(kCommandRejected, "drive.command_rejected");
}

}  // namespace slipnav::driver_event
