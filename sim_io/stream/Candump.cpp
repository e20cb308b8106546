#include "sim_io/stream/Candump.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstring>

namespace slipnav::stream {

namespace {
constexpr std::uint32_t kErrFlag = 0x20000000u;
constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;

int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
}  // namespace

std::size_t format_candump_line(const CanFrame& f, const char* iface, char* out, std::size_t cap) {
  if (out == nullptr || cap == 0 || f.dlc > 8) return 0;
  std::int64_t s = f.stamp_ns / 1000000000;
  std::int64_t us = (f.stamp_ns % 1000000000) / 1000;
  if (us < 0) {
    us += 1000000;
    s -= 1;
  }
  char id[16];
  if (f.error) {
    std::snprintf(id, sizeof id, "%08" PRIX32, static_cast<std::uint32_t>((f.id & kEffMask) | kErrFlag));
  } else if (f.extended) {
    std::snprintf(id, sizeof id, "%08" PRIX32, static_cast<std::uint32_t>(f.id & kEffMask));
  } else {
    std::snprintf(id, sizeof id, "%03" PRIX32, static_cast<std::uint32_t>(f.id & 0x7FFu));
  }
  char data[20];
  if (f.remote) {
    std::snprintf(data, sizeof data, "R");
  } else {
    static const char* kHex = "0123456789ABCDEF";
    for (int i = 0; i < f.dlc; ++i) {
      data[2 * i] = kHex[f.data[i] >> 4];
      data[2 * i + 1] = kHex[f.data[i] & 0xF];
    }
    data[2 * f.dlc] = '\0';
  }
  const int n = std::snprintf(out, cap, "(%010" PRId64 ".%06" PRId64 ") %s %s#%s", s, us,
                              iface != nullptr ? iface : "can0", id, data);
  if (n < 0 || static_cast<std::size_t>(n) >= cap) return 0;
  return static_cast<std::size_t>(n);
}

Status parse_candump_line(const char* line, CanFrame& out) {
  if (line == nullptr) return Status::InvalidArgument;
  const char* p = line;
  while (*p == ' ' || *p == '\t') ++p;
  if (*p != '(') return Status::BadData;
  ++p;
  std::int64_t sec = 0;
  int digits = 0;
  while (*p >= '0' && *p <= '9') {
    if (++digits > 12) return Status::BadData;
    sec = sec * 10 + (*p - '0');
    ++p;
  }
  if (digits == 0 || *p != '.') return Status::BadData;
  ++p;
  std::int64_t frac = 0;
  int fdigits = 0;
  while (*p >= '0' && *p <= '9') {
    if (fdigits < 9) {
      frac = frac * 10 + (*p - '0');
      ++fdigits;
    }
    ++p;
  }
  if (fdigits == 0 || *p != ')') return Status::BadData;
  for (int i = fdigits; i < 9; ++i) frac *= 10;
  ++p;
  if (*p != ' ') return Status::BadData;
  while (*p == ' ') ++p;
  // interface name
  const char* iface = p;
  while (*p != '\0' && *p != ' ' && *p != '\t') ++p;
  if (p == iface || *p == '\0') return Status::BadData;
  while (*p == ' ' || *p == '\t') ++p;
  // id
  std::uint32_t id = 0;
  int idlen = 0;
  while (hexval(*p) >= 0) {
    if (++idlen > 8) return Status::BadData;
    id = (id << 4) | static_cast<std::uint32_t>(hexval(*p));
    ++p;
  }
  if ((idlen != 3 && idlen != 8) || *p != '#') return Status::BadData;
  ++p;
  CanFrame f;
  f.stamp_ns = sec * 1000000000 + frac;
  if (idlen == 8) {
    if (id & kErrFlag) {
      f.error = true;
      f.extended = true;
      f.id = id & kEffMask & ~kErrFlag;
    } else {
      if (id > kEffMask) return Status::BadData;
      f.extended = true;
      f.id = id;
    }
  } else {
    if (id > 0x7FFu) return Status::BadData;
    f.id = id;
  }
  if (*p == 'R' || *p == 'r') {
    f.remote = true;
    ++p;
    if (*p >= '0' && *p <= '8') {
      f.dlc = static_cast<std::uint8_t>(*p - '0');
      ++p;
    }
  } else {
    int n = 0;
    while (hexval(p[0]) >= 0) {
      if (hexval(p[1]) < 0 || n >= 8) return Status::BadData;
      f.data[n++] = static_cast<std::uint8_t>((hexval(p[0]) << 4) | hexval(p[1]));
      p += 2;
    }
    f.dlc = static_cast<std::uint8_t>(n);
  }
  while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') ++p;
  if (*p != '\0') return Status::BadData;
  out = f;
  return Status::Ok;
}

}  // namespace slipnav::stream
