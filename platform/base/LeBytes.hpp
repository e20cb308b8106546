#pragma once
// Explicit little-endian byte encoding for files the rover loads (both model formats: the LWPR
// slip model and the terrain model): every multi-byte
// value is written and read byte by byte, so the format is independent of the host byte order
// (tested on big-endian s390x). Doubles travel as their IEEE-754 bit pattern (std::memcpy to a
// uint64, then little-endian). CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, init and final
// xor 0xFFFFFFFF; "123456789" -> 0xCBF43926) protects whole files. No allocation: the writer and
// reader work on caller-owned buffers and report overflow instead of growing.
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace slipnav {

// Bitwise (no table: nothing to initialise, a few ns a byte, files are read at init only).
inline std::uint32_t crc32_ieee(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

class ByteWriter {
 public:
  ByteWriter(std::uint8_t* buffer, std::size_t capacity) : buf_(buffer), cap_(capacity) {}
  void u8(std::uint8_t v) {
    if (size_ + 1 > cap_) {
      overflow_ = true;
      return;
    }
    buf_[size_++] = v;
  }
  void u16(std::uint16_t v) {
    for (int i = 0; i < 2; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(float v) {
    std::uint32_t bits = 0;
    static_assert(sizeof(bits) == sizeof(v), "IEEE-754 float expected");
    std::memcpy(&bits, &v, sizeof(bits));
    u32(bits);
  }
  void f64(double v) {
    std::uint64_t bits = 0;
    static_assert(sizeof(bits) == sizeof(v), "IEEE-754 double expected");
    std::memcpy(&bits, &v, sizeof(bits));
    u64(bits);
  }
  void bytes(const void* p, std::size_t n) {
    if (n > cap_ - size_) {
      overflow_ = true;
      return;
    }
    std::memcpy(buf_ + size_, p, n);
    size_ += n;
  }
  // Overwrites 4 bytes at an earlier position (e.g. a length field written after the payload).
  void patch_u32(std::size_t at, std::uint32_t v) {
    if (at + 4 > size_) {
      overflow_ = true;
      return;
    }
    for (int i = 0; i < 4; ++i) buf_[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::size_t size() const { return size_; }
  bool overflow() const { return overflow_; }
  const std::uint8_t* data() const { return buf_; }

 private:
  std::uint8_t* buf_;
  std::size_t cap_;
  std::size_t size_ = 0;
  bool overflow_ = false;
};

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t n) : buf_(data), n_(n) {}
  std::uint8_t u8() {
    if (pos_ + 1 > n_) {
      underflow_ = true;
      return 0;
    }
    return buf_[pos_++];
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(u8()) << (8 * i);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8()) << (8 * i);
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64() {
    const std::uint64_t bits = u64();
    double v = 0;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
  }
  // Checked forms: false (nothing consumed) when fewer bytes remain than the value needs.
  bool u16(std::uint16_t& v) {
    if (remaining() < 2) return false;
    // Two statements: the operands of | are unsequenced, and GCC at -O1 (the ASan build) read the
    // high byte first, so every int16 came back byte-swapped.
    const std::uint16_t lo = u8();
    const std::uint16_t hi = u8();
    v = static_cast<std::uint16_t>(lo | (hi << 8));
    return true;
  }
  bool u32(std::uint32_t& v) {
    if (remaining() < 4) return false;
    v = u32();
    return true;
  }
  bool f32(float& v) {
    std::uint32_t bits = 0;
    if (!u32(bits)) return false;
    std::memcpy(&v, &bits, sizeof(v));
    return true;
  }
  bool skip(std::size_t n) {
    if (remaining() < n) return false;
    pos_ += n;
    return true;
  }
  const std::uint8_t* here() const { return buf_ + pos_; }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return n_ - pos_; }
  bool underflow() const { return underflow_; }

 private:
  const std::uint8_t* buf_;
  std::size_t n_;
  std::size_t pos_ = 0;
  bool underflow_ = false;
};

}  // namespace slipnav
