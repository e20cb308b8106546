#pragma once
// candump -L log lines for the stream format: thin wrappers over platform/can/CandumpLog.hpp (the
// canonical formatter and parser of the CAN backends), so can.log is byte-for-byte what
// `candump -L` and CanLogReplayBus read and write. No allocation in either call.
#include <cstddef>

#include "platform/base/Status.hpp"
#include "platform/can/CanFrame.hpp"

namespace slipnav::stream {

constexpr std::size_t kCandumpLineMax = 160;

// Writes one line (no newline, NUL-terminated) into out; returns the length, 0 if it does not fit
// or the frame is invalid.
std::size_t format_candump_line(const CanFrame& frame, const char* iface, char* out, std::size_t cap);
// Parses one line. Ok: a classic frame. Empty: blank or comment line. Unsupported: CAN FD.
// BadData: malformed; *why (if given) names the problem.
Status parse_candump_line(const char* line, CanFrame& out, const char** why = nullptr);

}  // namespace slipnav::stream
