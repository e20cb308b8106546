#pragma once
// The signal table of the rover CAN interface: every message and signal of docs/can/rover.dbc as
// the C++ codec uses it (start bit, length, byte order, sign, factor, offset, range, unit). The
// codec's hand-written decoders read their constants from these specs; test_rover_can parses the
// DBC and compares it with this table, so the document and the code cannot drift.
//
// Bit numbering is DBC's: bit b is bit (b % 8) of payload byte (b / 8). Intel (@1) signals give
// their least significant bit as start bit; Motorola (@0) signals their most significant bit
// ("sawtooth" numbering). Helpers below build 64-bit words from the bytes explicitly (host byte
// order never matters) and extract or insert raw fields with shifts.
#include <cstddef>
#include <cstdint>

namespace slipnav::rover_can {

enum class ByteOrder : std::uint8_t { Motorola = 0, Intel = 1 };  // DBC "@0" / "@1"

struct SignalSpec {
  const char* name;
  std::uint8_t start_bit;
  std::uint8_t length;
  ByteOrder order;
  bool is_signed;
  double factor;
  double offset;
  double min;
  double max;
  const char* unit;
};

struct MessageSpec {
  const char* name;
  std::uint32_t id;
  std::uint8_t dlc;
  const char* transmitter;
  std::uint16_t period_ms;   // nominal transmit period
  const SignalSpec* signals;
  std::uint8_t signal_count;
};

// All messages of rover.dbc in id order.
const MessageSpec* message_table();
std::size_t message_count();
const MessageSpec* find_message(std::uint32_t id);                       // nullptr when unknown
const SignalSpec* find_signal(const MessageSpec& msg, const char* name);  // nullptr when absent

// ---- bit helpers --------------------------------------------------------------------------------
struct FrameWords {
  std::uint64_t le = 0;  // byte i at bits [8i, 8i+8): Intel signals are contiguous here
  std::uint64_t be = 0;  // byte i at bits [56-8i, 64-8i): Motorola signals are contiguous here
};

inline FrameWords load_words(const std::uint8_t* data) {
  FrameWords w;
  for (int i = 0; i < 8; ++i) {
    w.le |= static_cast<std::uint64_t>(data[i]) << (8 * i);
    w.be = (w.be << 8) | static_cast<std::uint64_t>(data[i]);
  }
  return w;
}

inline void store_words(const FrameWords& w, std::uint8_t* data) {
  for (int i = 0; i < 8; ++i) {
    const std::uint64_t a = (w.le >> (8 * i)) & 0xFFu;
    const std::uint64_t b = (w.be >> (56 - 8 * i)) & 0xFFu;
    data[i] = static_cast<std::uint8_t>(a | b);
  }
}

constexpr std::uint64_t field_mask(std::uint8_t length) {
  return length >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << length) - 1u);
}

// Position of the signal's least significant bit in the word of its byte order.
constexpr int lsb_position(const SignalSpec& s) {
  return s.order == ByteOrder::Intel ? s.start_bit
                                     : (7 - s.start_bit / 8) * 8 + (s.start_bit % 8) - (s.length - 1);
}

inline std::uint64_t get_raw(const FrameWords& w, const SignalSpec& s) {
  const std::uint64_t word = s.order == ByteOrder::Intel ? w.le : w.be;
  return (word >> lsb_position(s)) & field_mask(s.length);
}

inline std::int64_t sign_extend(std::uint64_t raw, std::uint8_t length) {
  if (length >= 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = std::uint64_t{1} << (length - 1);
  return raw & sign ? static_cast<std::int64_t>(raw | ~field_mask(length)) : static_cast<std::int64_t>(raw);
}

inline void put_raw(FrameWords& w, const SignalSpec& s, std::uint64_t raw) {
  std::uint64_t& word = s.order == ByteOrder::Intel ? w.le : w.be;
  const int pos = lsb_position(s);
  word &= ~(field_mask(s.length) << pos);
  word |= (raw & field_mask(s.length)) << pos;
}

// Physical value of a signal (raw * factor + offset) and the inverse with range checks.
inline double get_phys(const FrameWords& w, const SignalSpec& s) {
  const std::uint64_t raw = get_raw(w, s);
  const double r = s.is_signed ? static_cast<double>(sign_extend(raw, s.length)) : static_cast<double>(raw);
  return r * s.factor + s.offset;
}

// True when v lies in [min, max] (within a thousandth of a step for rounding); false for NaN.
inline bool in_range(const SignalSpec& s, double v) {
  const double tol = s.factor * 1e-3;
  return v >= s.min - tol && v <= s.max + tol;
}

// Encodes a physical value; false when outside [min, max] or the raw field.
bool put_phys(FrameWords& w, const SignalSpec& s, double value);

}  // namespace slipnav::rover_can
