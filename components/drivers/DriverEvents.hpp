#pragma once
// Events of the rover CAN drivers: local ids, one table shared by the four driver components.
#include <cstdint>

#include "components/framework/Events.hpp"

namespace slipnav::driver_event {
// CanRouter
constexpr std::uint8_t kUnknownId = 0x01;       // args: first unknown id this cycle, unknown this cycle, total
constexpr std::uint8_t kMalformed = 0x02;       // args: id, status, dlc, total malformed
constexpr std::uint8_t kRejected = 0x03;        // args: id, status, total rejected (repeat, time backwards, ...)
constexpr std::uint8_t kFrameBudget = 0x04;     // args: tick, frames this cycle (the per-cycle budget was reached)
constexpr std::uint8_t kBusReceiveError = 0x05;  // args: status
constexpr std::uint8_t kHeartbeatLost = 0x06;   // args: node, silence_ns
constexpr std::uint8_t kHeartbeatBack = 0x07;   // args: node
constexpr std::uint8_t kNodeState = 0x08;       // args: node, state (NodeState) when it changes
// Frame-level checks shared by the drivers
constexpr std::uint8_t kCounterJump = 0x10;     // args: id, expected counter, received counter, frames lost
constexpr std::uint8_t kCounterRepeat = 0x11;   // args: id, counter (frame discarded)
constexpr std::uint8_t kStale = 0x12;           // args: id, age_ns (data flagged invalid)
constexpr std::uint8_t kRecovered = 0x13;       // args: id, outage_ns
constexpr std::uint8_t kDeviceStatus = 0x14;    // args: id, new status, old status
constexpr std::uint8_t kTickJump = 0x15;        // args: id, tick delta, dt_ns (implausible, re-baselined)
constexpr std::uint8_t kTimeBackwards = 0x16;   // args: id, stamp_ns, previous stamp_ns
constexpr std::uint8_t kImuImplausible = 0x17;  // args: counter, |gravity| * 1e6
constexpr std::uint8_t kImuIncomplete = 0x18;   // args: counter of the sample that never completed
// DriveCommandPublisher
constexpr std::uint8_t kSendFailed = 0x20;      // args: id, status, total failures
constexpr std::uint8_t kCommandTimeout = 0x21;  // args: age_ns (rover commanded to stop)
constexpr std::uint8_t kCommandRejected = 0x22;  // args: status (set_command with out-of-range values)

// The drivers' event table (each driver component registers it under its own base and raises
// the subset that concerns it).
EventTable events();

}  // namespace slipnav::driver_event
