#pragma once
// The candump -L log format (can-utils), one frame per line:
//   (1436509052.249713) can0 123#DEADBEEF        standard ID: 3 hex digits
//   (1436509052.249713) can0 12345678#00112233   extended ID: 8 hex digits (29 bits)
//   (1436509052.249713) can0 123#R               remote frame; "123#R4" carries DLC 4
//   (1436509052.249713) can0 20000004#0004...    error frame: CAN_ERR_FLAG (0x20000000) | class
//   (1436509052.249713) can0 123##1DEAD          CAN FD: recognised and counted as unsupported
// Data bytes may be separated by '.' on input (as candump accepts); output is always the canonical
// form candump writes (upper-case hex, 10.6-digit stamp), so a canonical log round-trips
// byte-identically through parse_line() and format_line(). Stamps are kept in ns; formatting
// truncates to microseconds. Nothing here allocates; every input yields a result, never a crash.
#include <cstddef>
#include <cstdint>

#include "platform/base/Status.hpp"
#include "platform/can/CanBusEvent.hpp"
#include "platform/can/CanFrame.hpp"

namespace slipnav::candump {

constexpr std::size_t kIfaceCapacity = 16;  // IFNAMSIZ: up to 15 characters + NUL
constexpr std::size_t kMaxLineChars = 160;  // longer lines are malformed (the longest valid is ~60)
constexpr std::uint32_t kErrFlag = 0x20000000u;

enum class LineKind : std::uint8_t { Frame = 0, Blank, Unsupported, Malformed };

enum class CandumpError : std::uint8_t {
  None = 0,
  LineTooLong,
  NoTimestamp,     // does not start with '('
  BadTimestamp,    // digits, '.', ')' or range
  BadInterface,    // missing, too long, bad separator
  BadId,           // not 3 or 8 hex digits, out of range, no '#'
  BadData,         // non-hex digit
  OddDataDigits,
  TooManyBytes,    // more than 8 data bytes
  BadRemote,       // "R" followed by something other than one DLC digit 0..8, or an error frame with R
  TrailingGarbage,
};
const char* to_string(CandumpError e);

struct Record {
  CanFrame frame;
  char iface[kIfaceCapacity] = {};
  std::uint8_t iface_len = 0;
};

// Parses one line (no '\n'; a trailing '\r' and trailing blanks are tolerated). Frame: out filled.
// Blank: empty or a '#' comment. Unsupported: a CAN FD line (or a classic frame with a raw DLC
// beyond 8, "_X"). Malformed: *error (if given) says why; out is unspecified.
LineKind parse_line(const char* line, std::size_t len, Record& out, CandumpError* error = nullptr);

// Writes the canonical candump -L line for frame, ending with '\n', into buf. Returns the number of
// characters written (no NUL is needed or written), or 0 when cap is too small, the stamp is
// negative, the interface name is empty/too long/contains a blank, or the frame is invalid
// (dlc > 8, standard ID > 0x7FF, extended ID > 29 bits).
std::size_t format_line(const CanFrame& frame, const char* iface, char* buf, std::size_t cap);

struct ReaderStats {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  std::uint64_t blank = 0;
  std::uint64_t malformed = 0;
  std::uint64_t unsupported = 0;
  std::uint64_t time_backwards = 0;
  std::uint64_t first_error_line = 0;  // 1-based line of the first malformed line, 0 if none
  std::uint64_t last_error_line = 0;
  CandumpError last_error = CandumpError::None;
};

// Iterates the frames of a log held in memory (not owned; it must outlive the reader). Malformed and
// unsupported lines are counted, reported as CanBusEvents (with their line numbers) when an event
// queue is given, and skipped; time going backwards is counted and reported, the frame still
// returned (in file order).
class CandumpReader {
 public:
  void reset(const char* data, std::size_t size);
  // Ok: out holds the next frame (line_number() is its line). Empty: end of data. Timeout: max_lines
  // lines were examined without finding a frame (call again: bounds the work of one call).
  Status next(Record& out, CanBusEventQueue* events = nullptr, std::size_t max_lines = 1024);
  bool at_end() const { return pos_ >= size_; }
  std::uint64_t line_number() const { return line_; }
  std::size_t offset() const { return pos_; }
  const ReaderStats& stats() const { return stats_; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t pos_ = 0;
  std::uint64_t line_ = 0;
  std::int64_t last_stamp_ns_ = 0;
  bool have_stamp_ = false;
  ReaderStats stats_;
};

}  // namespace slipnav::candump
