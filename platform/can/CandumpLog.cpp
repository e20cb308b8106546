#include "platform/can/CandumpLog.hpp"

#include <cstring>

namespace slipnav::candump {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }
// Interface names: printable ASCII without blanks (what the kernel accepts and a log line can hold).
bool is_name_char(char c) { return c > ' ' && c < 0x7F; }

LineKind malformed(CandumpError e, CandumpError* error) {
  if (error != nullptr) *error = e;
  return LineKind::Malformed;
}

constexpr std::uint64_t kMaxSeconds = 9223372035ull;  // keeps sec * 1e9 + frac inside int64

}  // namespace

const char* to_string(CandumpError e) {
  switch (e) {
    case CandumpError::None: return "none";
    case CandumpError::LineTooLong: return "line too long";
    case CandumpError::NoTimestamp: return "no timestamp";
    case CandumpError::BadTimestamp: return "bad timestamp";
    case CandumpError::BadInterface: return "bad interface";
    case CandumpError::BadId: return "bad identifier";
    case CandumpError::BadData: return "bad data";
    case CandumpError::OddDataDigits: return "odd number of data digits";
    case CandumpError::TooManyBytes: return "more than 8 data bytes";
    case CandumpError::BadRemote: return "bad remote frame";
    case CandumpError::TrailingGarbage: return "trailing characters";
  }
  return "unknown";
}

namespace {

// "(seconds.fraction)" from line[i] on (i just after the '('): at most 10 digits of seconds (at
// most kMaxSeconds), 1 to 9 of fraction. True with i just after the ')' and stamp_ns set.
bool parse_stamp(const char* line, std::size_t len, std::size_t& i, std::int64_t& stamp_ns) {
  std::uint64_t sec = 0;
  std::size_t digits = 0;
  while (i < len && line[i] >= '0' && line[i] <= '9') {
    if (++digits > 10) return false;
    sec = sec * 10 + static_cast<std::uint64_t>(line[i] - '0');
    ++i;
  }
  if (digits == 0 || sec > kMaxSeconds || i >= len || line[i] != '.') return false;
  ++i;
  std::int64_t frac_ns = 0;
  std::int64_t scale = 100000000;
  digits = 0;
  while (i < len && line[i] >= '0' && line[i] <= '9') {
    if (++digits > 9) return false;
    frac_ns += static_cast<std::int64_t>(line[i] - '0') * scale;
    scale /= 10;
    ++i;
  }
  if (digits == 0 || i >= len || line[i] != ')') return false;
  ++i;
  stamp_ns = static_cast<std::int64_t>(sec) * 1000000000LL + frac_ns;
  return true;
}

// The frame's payload from line[i] on (just after the identifier's '#'): "R[dlc]" for a remote
// frame, else hex bytes (optionally '.'-separated) and a raw "_X" DLC. Frame (f filled, i at the
// end of what was read), Unsupported, or Malformed with *error set.
LineKind parse_payload(const char* line, std::size_t len, std::size_t& i, CanFrame& f, CandumpError* error) {
  if (i < len && (line[i] == 'R' || line[i] == 'r')) {
    if (f.error) return malformed(CandumpError::BadRemote, error);
    f.remote = true;
    ++i;
    if (i < len) {
      const int v = hex_value(line[i]);
      if (v < 0 || v > 8 || i + 1 != len) return malformed(CandumpError::BadRemote, error);
      f.dlc = static_cast<std::uint8_t>(v);
      i = len;
    }
  } else {
    std::uint8_t n = 0;
    while (i < len) {
      if (line[i] == '.') {
        ++i;
        continue;
      }
      if (line[i] == '_') break;  // raw DLC of an 8-byte frame
      const int hi = hex_value(line[i]);
      if (hi < 0) return malformed(CandumpError::BadData, error);
      if (i + 1 >= len) return malformed(CandumpError::OddDataDigits, error);
      const int lo = hex_value(line[i + 1]);
      if (lo < 0) {
        return malformed(line[i + 1] == '.' || line[i + 1] == '_' ? CandumpError::OddDataDigits
                                                                   : CandumpError::BadData,
                         error);
      }
      if (n == 8) return malformed(CandumpError::TooManyBytes, error);
      f.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
      i += 2;
    }
    f.dlc = n;
    if (i < len && line[i] == '_') {
      // "_X": classic frame of 8 bytes with a raw DLC 9..F. Valid candump, unsupported here.
      if (n == 8 && i + 2 == len && hex_value(line[i + 1]) > 8) return LineKind::Unsupported;
      return malformed(CandumpError::TrailingGarbage, error);
    }
  }
  return LineKind::Frame;
}

}  // namespace

LineKind parse_line(const char* line, std::size_t len, Record& out, CandumpError* error) {
  if (error != nullptr) *error = CandumpError::None;
  if (line == nullptr) len = 0;
  if (len > kMaxLineChars) return malformed(CandumpError::LineTooLong, error);
  while (len > 0 && (is_blank(line[len - 1]) || line[len - 1] == '\r')) --len;
  std::size_t i = 0;
  while (i < len && is_blank(line[i])) ++i;
  if (i == len || line[i] == '#') return LineKind::Blank;
  if (i != 0 || line[0] != '(') return malformed(CandumpError::NoTimestamp, error);
  i = 1;

  // (seconds.fraction)
  std::int64_t stamp_ns = 0;
  if (!parse_stamp(line, len, i, stamp_ns)) return malformed(CandumpError::BadTimestamp, error);
  if (i >= len || line[i] != ' ') return malformed(CandumpError::BadInterface, error);
  ++i;

  // interface
  const std::size_t iface_start = i;
  while (i < len && !is_blank(line[i])) {
    if (!is_name_char(line[i])) return malformed(CandumpError::BadInterface, error);
    ++i;
  }
  const std::size_t iface_len = i - iface_start;
  if (iface_len == 0 || iface_len >= kIfaceCapacity || i >= len || line[i] != ' ') {
    return malformed(CandumpError::BadInterface, error);
  }
  ++i;

  // identifier
  const std::size_t id_start = i;
  std::uint32_t id = 0;
  while (i < len && line[i] != '#') {
    const int v = hex_value(line[i]);
    if (v < 0 || i - id_start >= 8) return malformed(CandumpError::BadId, error);
    id = (id << 4) | static_cast<std::uint32_t>(v);
    ++i;
  }
  const std::size_t id_digits = i - id_start;
  if (i >= len || (id_digits != 3 && id_digits != 8)) return malformed(CandumpError::BadId, error);
  ++i;  // '#'

  CanFrame f;
  if (id_digits == 3) {
    if (id > 0x7FFu) return malformed(CandumpError::BadId, error);
    f.id = id;
  } else if ((id & kErrFlag) != 0) {
    if ((id & 0xC0000000u) != 0) return malformed(CandumpError::BadId, error);
    f.error = true;
    f.id = id & 0x1FFFFFFFu;
  } else {
    if (id > 0x1FFFFFFFu) return malformed(CandumpError::BadId, error);
    f.extended = true;
    f.id = id;
  }

  if (i < len && line[i] == '#') {
    // CAN FD: "##<flags><data>"; recognised, not supported by a classic-CAN bus.
    return LineKind::Unsupported;
  }
  const LineKind payload = parse_payload(line, len, i, f, error);
  if (payload != LineKind::Frame) return payload;
  if (i != len) return malformed(CandumpError::TrailingGarbage, error);

  f.stamp_ns = stamp_ns;
  out.frame = f;
  std::memcpy(out.iface, line + iface_start, iface_len);
  out.iface[iface_len] = '\0';
  out.iface_len = static_cast<std::uint8_t>(iface_len);
  return LineKind::Frame;
}

std::size_t format_line(const CanFrame& frame, const char* iface, char* buf, std::size_t cap) {
  if (buf == nullptr || iface == nullptr || frame.stamp_ns < 0 || frame.dlc > 8) return 0;
  std::size_t iface_len = 0;
  while (iface_len < kIfaceCapacity && iface[iface_len] != '\0') {
    if (!is_name_char(iface[iface_len])) return 0;
    ++iface_len;
  }
  if (iface_len == 0 || iface_len >= kIfaceCapacity) return 0;
  if (frame.error) {
    if (frame.id > 0x1FFFFFFFu || frame.remote) return 0;
  } else if (frame.extended) {
    if (frame.id > 0x1FFFFFFFu) return 0;
  } else if (frame.id > 0x7FFu) {
    return 0;
  }

  char tmp[kMaxLineChars];
  std::size_t n = 0;
  tmp[n++] = '(';
  std::uint64_t sec = static_cast<std::uint64_t>(frame.stamp_ns / 1000000000LL);
  std::uint64_t usec = static_cast<std::uint64_t>((frame.stamp_ns % 1000000000LL) / 1000);
  char digits[20];
  std::size_t nd = 0;
  do {
    digits[nd++] = static_cast<char>('0' + sec % 10);
    sec /= 10;
  } while (sec != 0 && nd < sizeof(digits));
  for (std::size_t k = nd; k < 10; ++k) tmp[n++] = '0';
  while (nd > 0) tmp[n++] = digits[--nd];
  tmp[n++] = '.';
  for (int k = 5; k >= 0; --k) {
    tmp[n + static_cast<std::size_t>(k)] = static_cast<char>('0' + usec % 10);
    usec /= 10;
  }
  n += 6;
  tmp[n++] = ')';
  tmp[n++] = ' ';
  std::memcpy(tmp + n, iface, iface_len);
  n += iface_len;
  tmp[n++] = ' ';
  if (frame.error || frame.extended) {
    const std::uint32_t id = frame.error ? (frame.id | kErrFlag) : frame.id;
    for (int k = 7; k >= 0; --k) tmp[n++] = kHex[(id >> (4 * k)) & 0xF];
  } else {
    for (int k = 2; k >= 0; --k) tmp[n++] = kHex[(frame.id >> (4 * k)) & 0xF];
  }
  tmp[n++] = '#';
  if (frame.remote) {
    tmp[n++] = 'R';
    if (frame.dlc > 0) tmp[n++] = kHex[frame.dlc];
  } else {
    for (std::uint8_t k = 0; k < frame.dlc; ++k) {
      tmp[n++] = kHex[frame.data[k] >> 4];
      tmp[n++] = kHex[frame.data[k] & 0xF];
    }
  }
  tmp[n++] = '\n';
  if (n > cap) return 0;
  std::memcpy(buf, tmp, n);
  return n;
}

void CandumpReader::reset(const char* data, std::size_t size) {
  data_ = data;
  size_ = data == nullptr ? 0 : size;
  pos_ = 0;
  line_ = 0;
  last_stamp_ns_ = 0;
  have_stamp_ = false;
  stats_ = ReaderStats{};
}

Status CandumpReader::next(Record& out, CanBusEventQueue* events, std::size_t max_lines) {
  for (std::size_t examined = 0; examined < max_lines; ++examined) {
    if (pos_ >= size_) return Status::Empty;
    const char* start = data_ + pos_;
    const std::size_t remaining = size_ - pos_;
    const void* nl = std::memchr(start, '\n', remaining);
    const std::size_t len = nl == nullptr ? remaining : static_cast<std::size_t>(static_cast<const char*>(nl) - start);
    pos_ += nl == nullptr ? len : len + 1;
    ++line_;
    ++stats_.lines;
    CandumpError err = CandumpError::None;
    const LineKind kind = parse_line(start, len, out, &err);
    switch (kind) {
      case LineKind::Frame: {
        ++stats_.frames;
        if (have_stamp_ && out.frame.stamp_ns < last_stamp_ns_) {
          ++stats_.time_backwards;
          if (events != nullptr) {
            events->push(out.frame.stamp_ns, CanBusEventKind::LogTimeBackwards, static_cast<std::int64_t>(line_),
                         last_stamp_ns_ - out.frame.stamp_ns);
          }
        }
        last_stamp_ns_ = out.frame.stamp_ns;
        have_stamp_ = true;
        return Status::Ok;
      }
      case LineKind::Blank:
        ++stats_.blank;
        break;
      case LineKind::Unsupported:
        ++stats_.unsupported;
        if (events != nullptr) {
          events->push(last_stamp_ns_, CanBusEventKind::LogUnsupported, static_cast<std::int64_t>(line_));
        }
        break;
      case LineKind::Malformed:
        ++stats_.malformed;
        if (stats_.first_error_line == 0) stats_.first_error_line = line_;
        stats_.last_error_line = line_;
        stats_.last_error = err;
        if (events != nullptr) {
          events->push(last_stamp_ns_, CanBusEventKind::LogMalformedLine, static_cast<std::int64_t>(line_),
                       static_cast<std::int64_t>(err));
        }
        break;
    }
  }
  return Status::Timeout;
}

}  // namespace slipnav::candump
