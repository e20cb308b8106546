#pragma once
// Shared pieces of the libFuzzer targets (tests/fuzz/README.md). Each target keeps no state from
// one input to the next; the only thing shared is a scratch folder whose files every input
// rewrites or removes before use.
#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "platform/base/LeBytes.hpp"

namespace slipnav::fuzz {

// A violated property is a crash, so libFuzzer keeps the input.
inline void check(bool ok) {
  if (!ok) __builtin_trap();
}

inline void put_u32_le(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// "Fix the header" of a model file laid out as magic, version, u32 payload bytes, u32 CRC-32 of
// the payload (16 bytes): writes the true payload size and CRC so mutations reach the field checks.
inline void fix_model_header(std::uint8_t* p, std::size_t n) {
  if (n < 16) return;
  put_u32_le(p + 8, static_cast<std::uint32_t>(n - 16));
  put_u32_le(p + 12, crc32_ieee(p + 16, n - 16));
}

// This process's scratch folder (created once; its contents are per input).
inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/slipnav-fuzz-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    check(d != nullptr);
    return std::string(d);
  }();
  return dir;
}

// Writes bytes to path (truncating). False when the file cannot be written.
inline bool write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = size == 0 || std::fwrite(data, 1, size, f) == size;
  return std::fclose(f) == 0 && ok;
}

// Splits an input into up to max_parts sections at each "\n====\n" (the seeds use it between files);
// missing sections are empty (nullptr, 0) and mean "file absent".
struct Section {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  bool present = false;
};
inline std::vector<Section> split_sections(const std::uint8_t* data, std::size_t size, std::size_t max_parts) {
  static constexpr char kSep[] = "\n====\n";
  constexpr std::size_t kSepLen = sizeof(kSep) - 1;
  std::vector<Section> out(max_parts);
  std::size_t part = 0, begin = 0;
  for (std::size_t i = 0; i + kSepLen <= size && part + 1 < max_parts; ++i) {
    if (std::memcmp(data + i, kSep, kSepLen) == 0) {
      out[part] = Section{data + begin, i - begin, true};
      ++part;
      begin = i + kSepLen;
      i = begin - 1;
    }
  }
  if (begin <= size) out[part] = Section{data + begin, size - begin, true};
  return out;
}

}  // namespace slipnav::fuzz
