#pragma once
// The checksum line of the rover's text files (calibration.yaml, rover.yaml): the file's last line
// is "# crc32: " and 8 lowercase hex digits, the CRC-32 (IEEE, as the binary model files) of every
// byte before that line. It is a YAML comment, so other readers (OpenCV, editors) still read the
// file. Why: a text file damaged in storage or upload can still parse, into wrong numbers.
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "platform/base/LeBytes.hpp"

namespace slipnav {

constexpr char kTextCrcPrefix[] = "# crc32: ";
constexpr std::size_t kTextCrcLineChars = sizeof kTextCrcPrefix - 1 + 8 + 1;  // with its '\n'

struct TextCrc {
  bool present = false;           // the last line is a checksum line
  std::uint32_t stored = 0;       // its value
  std::uint32_t content = 0;      // the CRC-32 of the bytes before it (of all bytes when absent)
  std::size_t content_size = 0;   // where the checksum line starts (size when absent)
  bool matches() const { return present && stored == content; }
};

namespace text_checksum_detail {
inline bool parse_line(const char* line, std::size_t len, std::uint32_t* value) {
  const std::size_t prefix = sizeof kTextCrcPrefix - 1;
  if (len != prefix + 8) return false;
  for (std::size_t i = 0; i < prefix; ++i) {
    if (line[i] != kTextCrcPrefix[i]) return false;
  }
  std::uint32_t v = 0;
  for (std::size_t i = prefix; i < len; ++i) {
    const char c = line[i];
    const int digit = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    if (digit < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(digit);
  }
  *value = v;
  return true;
}
}  // namespace text_checksum_detail

// Finds text's checksum line (its last line; a final '\n' and a "\r\n" are allowed) and computes
// the CRC of what comes before it. Bounded by size.
inline TextCrc text_crc(const char* text, std::size_t size) {
  TextCrc r;
  std::size_t end = size;
  if (end > 0 && text[end - 1] == '\n') --end;
  std::size_t begin = end;
  while (begin > 0 && text[begin - 1] != '\n') --begin;
  std::size_t len = end - begin;
  if (len > 0 && text[end - 1] == '\r') --len;
  r.present = text_checksum_detail::parse_line(text + begin, len, &r.stored);
  r.content_size = r.present ? begin : size;
  r.content = crc32_ieee(reinterpret_cast<const std::uint8_t*>(text), r.content_size);
  return r;
}

// The checksum line for content of that CRC, '\n'-terminated, into line[cap >= kTextCrcLineChars + 1].
// Returns its length, 0 when it does not fit.
inline std::size_t text_crc_line(std::uint32_t crc, char* line, std::size_t cap) {
  if (cap < kTextCrcLineChars + 1) return 0;
  const int n = std::snprintf(line, cap, "%s%08x\n", kTextCrcPrefix, static_cast<unsigned>(crc));
  return n == static_cast<int>(kTextCrcLineChars) ? kTextCrcLineChars : 0;
}

// Stamps text in place: drops an old checksum line, ends the content with '\n' and appends the
// line for it. text has room for cap bytes; returns the new size, 0 when it does not fit
// (content + 1 + kTextCrcLineChars + 1 for snprintf's terminator).
inline std::size_t stamp_text(char* text, std::size_t size, std::size_t cap) {
  std::size_t content = text_crc(text, size).content_size;
  if (content > 0 && text[content - 1] != '\n') {
    if (content + 1 > cap) return 0;
    text[content++] = '\n';
  }
  if (content + kTextCrcLineChars + 1 > cap) return 0;
  const std::uint32_t crc = crc32_ieee(reinterpret_cast<const std::uint8_t*>(text), content);
  const std::size_t n = text_crc_line(crc, text + content, cap - content);
  return n == 0 ? 0 : content + n;
}

}  // namespace slipnav
