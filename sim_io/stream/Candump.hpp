#pragma once
// candump -L log lines ("(seconds.micros) iface ID#DATA"), as written by `candump -L` and read by
// `canplayer`. Standard ids are 3 hex digits, extended 8; "ID#R" is a remote frame; error frames
// carry CAN_ERR_FLAG (0x20000000) in an 8-digit id. Ground side only; no allocation in either call.
// (Kept local to the stream library: the recorder and the simulator need a formatter whatever the
// CAN backends provide.)
#include <cstddef>

#include "components/framework/Status.hpp"
#include "platform/can/CanFrame.hpp"

namespace slipnav::stream {

constexpr std::size_t kCandumpLineMax = 64;

// Writes one line (no newline) into out; returns the length, 0 if it does not fit.
std::size_t format_candump_line(const CanFrame& frame, const char* iface, char* out, std::size_t cap);
// Parses one line (trailing whitespace/newline allowed). BadData on any malformed field; iface is
// skipped. Stamps are exact: seconds and microseconds are read as integers.
Status parse_candump_line(const char* line, CanFrame& out);

}  // namespace slipnav::stream
