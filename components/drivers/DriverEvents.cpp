#include "components/drivers/DriverEvents.hpp"

namespace slipnav::driver_event {

namespace {
constexpr EventSpec kEvents[] = {
    {kUnknownId, Severity::Debug, "can.unknown_id", {"first_id", "unknown_this_cycle", "total"}},
    {kMalformed, Severity::Warning, "can.malformed_frame", {"id", "status", "dlc", "total"}},
    {kRejected, Severity::Info, "can.rejected_frame", {"id", "status", "total"}},
    {kFrameBudget, Severity::Debug, "can.frame_budget_exhausted", {"tick", "frames"}},
    {kBusReceiveError, Severity::Warning, "can.receive_error", {"status"}},
    {kHeartbeatLost, Severity::Warning, "can.heartbeat_lost", {"node", "silence_ns"}},
    {kHeartbeatBack, Severity::Info, "can.heartbeat_recovered", {"node"}},
    {kNodeState, Severity::Info, "can.node_state", {"node", "state"}},
    {kCounterJump, Severity::Warning, "driver.counter_jump", {"id", "expected", "received", "lost"}},
    {kCounterRepeat, Severity::Info, "driver.counter_repeat", {"id", "counter"}},
    {kStale, Severity::Warning, "driver.stale", {"id", "age_ns"}},
    {kRecovered, Severity::Info, "driver.recovered", {"id", "outage_ns"}},
    {kDeviceStatus, Severity::Warning, "driver.device_status", {"id", "status", "previous"}},
    {kTickJump, Severity::Warning, "driver.tick_jump", {"id", "tick_delta", "dt_ns"}},
    {kTimeBackwards, Severity::Warning, "driver.time_backwards", {"id", "stamp_ns", "previous_ns"}},
    {kImuImplausible, Severity::Warning, "imu.implausible_gravity", {"counter", "gravity_norm_e6"}},
    {kImuIncomplete, Severity::Info, "imu.incomplete_sample", {"counter"}},
    {kSendFailed, Severity::Warning, "drive.send_failed", {"id", "status", "total"}},
    {kCommandTimeout, Severity::Warning, "drive.command_timeout", {"age_ns"}},
    {kCommandRejected, Severity::Warning, "drive.command_rejected", {"status"}},
};
}  // namespace

EventTable events() { return event_table(kEvents); }

}  // namespace slipnav::driver_event
