#include "sim_io/stream/Candump.hpp"

#include <cstring>

#include "platform/can/CandumpLog.hpp"

namespace slipnav::stream {

std::size_t format_candump_line(const CanFrame& f, const char* iface, char* out, std::size_t cap) {
  if (out == nullptr || cap < 2) return 0;
  std::size_t n = candump::format_line(f, iface != nullptr ? iface : "can0", out, cap - 1);
  if (n == 0) return 0;
  if (out[n - 1] == '\n') --n;
  out[n] = '\0';
  return n;
}

Status parse_candump_line(const char* line, CanFrame& out, const char** why) {
  if (line == nullptr) return Status::InvalidArgument;
  std::size_t len = std::strlen(line);
  while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r')) --len;
  candump::Record rec;
  candump::CandumpError err = candump::CandumpError::None;
  switch (candump::parse_line(line, len, rec, &err)) {
    case candump::LineKind::Frame:
      out = rec.frame;
      return Status::Ok;
    case candump::LineKind::Blank:
      return Status::Empty;
    case candump::LineKind::Unsupported:
      if (why != nullptr) *why = "CAN FD / oversized DLC frames are not supported";
      return Status::Unsupported;
    case candump::LineKind::Malformed:
      break;
  }
  if (why != nullptr) *why = candump::to_string(err);
  return Status::BadData;
}

}  // namespace slipnav::stream
