// The lowest layer's contracts: assertions print the values they were given (and only then are
// they evaluated), every Status has a name, the byte codec refuses to run past either end, the
// init arena refuses what does not fit and everything after seal(), the ring keeps the last N.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "platform/base/Assert.hpp"
#include "platform/base/InitArena.hpp"
#include "platform/base/LeBytes.hpp"
#include "platform/base/RingBuffer.hpp"
#include "platform/base/Status.hpp"
#include "platform/base/TextChecksum.hpp"

namespace slipnav {
namespace {

TEST(Assert, PassingChecksDoNotEvaluateTheirValues) {
  int evaluated = 0;
  auto count = [&evaluated]() { return ++evaluated; };
  SLIPNAV_ASSERT(1 + 1 == 2, count());
  SLIPNAV_ASSERT(true, count(), count());
  EXPECT_EQ(evaluated, 0);
  EXPECT_EQ(count(), 1);  // the values were there to be evaluated
}

// One death statement a test: under qemu-user (the cross builds' tests) a second EXPECT_DEATH in
// the same test crashed its child with SIGSEGV instead of running the statement.
TEST(AssertDeathTest, PrintsSignedAndUnsignedIntegers) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const int index = -7;
  const std::size_t bound = 5;
  EXPECT_DEATH(SLIPNAV_ASSERT(index >= 0, index, bound),
               "assertion failed: index >= 0 \\[index = -7, bound = 5\\] at .*test_base.cpp:[0-9]+");
}

TEST(AssertDeathTest, PrintsFloatingPointValues) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const double pitch_rad = 0.25;
  EXPECT_DEATH(SLIPNAV_ASSERT(pitch_rad < 0.1, pitch_rad), "pitch_rad < 0.1 \\[pitch_rad = 0.25\\]");
}

TEST(AssertDeathTest, PrintsBooleansAndSmallIntegers) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const bool valid = false;
  const std::uint8_t mode = 3;
  EXPECT_DEATH(SLIPNAV_ASSERT(valid, valid, mode), "\\[valid = false, mode = 3\\]");
}

TEST(AssertDeathTest, PrintsPointers) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const int* missing = nullptr;
  EXPECT_DEATH(SLIPNAV_ASSERT(missing != nullptr, missing), "\\[missing = ");
}

TEST(AssertDeathTest, PrintsTheConditionAloneWithoutValues) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::size_t bound = 5;
  EXPECT_DEATH(SLIPNAV_ASSERT(bound == 0), "assertion failed: bound == 0 at ");
}

TEST(Status, EveryCodeHasItsOwnName) {
  std::string seen;
  for (int code = 0; code <= static_cast<int>(Status::Unsupported); ++code) {
    const std::string name = to_string(static_cast<Status>(code));
    EXPECT_NE(name, "unknown") << "code " << code;
    EXPECT_EQ(seen.find("|" + name + "|"), std::string::npos) << name << " named twice";
    seen += "|" + name + "|";
  }
  EXPECT_TRUE(ok(Status::Ok));
  EXPECT_FALSE(ok(Status::BadData));
  EXPECT_STREQ(to_string(static_cast<Status>(200)), "unknown");
}

TEST(Crc32, MatchesTheStandardCheckValueAndChains) {
  const char* text = "123456789";
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(text);
  EXPECT_EQ(crc32_ieee(bytes, 9), 0xCBF43926u);
  EXPECT_EQ(crc32_ieee(bytes + 4, 5, crc32_ieee(bytes, 4)), 0xCBF43926u);
  EXPECT_EQ(crc32_ieee(bytes, 0), 0u);
}

TEST(LeBytes, RoundTripsEveryTypeLittleEndian) {
  std::uint8_t buf[64] = {};
  ByteWriter w(buf, sizeof(buf));
  w.u8(0xAB);
  w.u16(0x1234);
  w.u32(0xDEADBEEFu);
  w.u64(0x0102030405060708ull);
  w.i32(-2);
  w.f32(-1.5f);
  w.f64(std::numeric_limits<double>::denorm_min());
  const char tag[3] = {'S', 'N', 'X'};
  w.bytes(tag, 3);
  ASSERT_FALSE(w.overflow());
  EXPECT_EQ(w.size(), 1u + 2 + 4 + 8 + 4 + 4 + 8 + 3);
  EXPECT_EQ(buf[1], 0x34);  // low byte first
  EXPECT_EQ(buf[3], 0xEF);

  ByteReader r(w.data(), w.size());
  EXPECT_EQ(r.u8(), 0xAB);
  std::uint16_t v16 = 0;
  ASSERT_TRUE(r.u16(v16));
  EXPECT_EQ(v16, 0x1234);
  EXPECT_EQ(r.u32(), 0xDEADBEEFu);
  EXPECT_EQ(r.u64(), 0x0102030405060708ull);
  EXPECT_EQ(r.i32(), -2);
  float f = 0;
  ASSERT_TRUE(r.f32(f));
  EXPECT_EQ(f, -1.5f);
  EXPECT_EQ(r.f64(), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(std::memcmp(r.here(), tag, 3), 0);
  ASSERT_TRUE(r.skip(3));
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_FALSE(r.underflow());
}

TEST(LeBytes, WriterRefusesToGrowAndReaderToRunPastTheEnd) {
  std::uint8_t buf[6] = {};
  ByteWriter w(buf, sizeof(buf));
  w.u32(1);
  w.patch_u32(0, 0x11223344u);
  EXPECT_FALSE(w.overflow());
  EXPECT_EQ(buf[0], 0x44);
  w.patch_u32(2, 0);  // bytes 4 and 5 are not written yet
  EXPECT_TRUE(w.overflow());

  ByteWriter full(buf, sizeof(buf));
  full.bytes("abcdef", 6);
  EXPECT_FALSE(full.overflow());
  full.u8(1);
  EXPECT_TRUE(full.overflow());
  ByteWriter big(buf, sizeof(buf));
  big.bytes("abcdefg", 7);
  EXPECT_TRUE(big.overflow());
  EXPECT_EQ(big.size(), 0u);

  ByteReader r(buf, 3);
  std::uint32_t v32 = 7;
  EXPECT_FALSE(r.u32(v32));  // checked form: nothing consumed
  EXPECT_EQ(v32, 7u);
  EXPECT_EQ(r.position(), 0u);
  float f = 0;
  EXPECT_FALSE(r.f32(f));
  EXPECT_FALSE(r.skip(4));
  std::uint16_t v16 = 0;
  EXPECT_TRUE(r.u16(v16));
  EXPECT_FALSE(r.u16(v16));
  EXPECT_FALSE(r.underflow());
  EXPECT_EQ(r.u32(), static_cast<std::uint32_t>(buf[2]));  // unchecked: short, flagged, zeros
  EXPECT_TRUE(r.underflow());
  EXPECT_EQ(r.u64(), 0u);
}

TEST(InitArena, TakesAlignedZeroedBlocksUntilFullAndCountsRefusals) {
  InitArena arena;
  EXPECT_EQ(arena.take<int>(1), nullptr);  // nothing reserved
  EXPECT_FALSE(arena.reserve(0));
  ASSERT_TRUE(arena.reserve(200));
  EXPECT_FALSE(arena.reserve(100));  // once
  EXPECT_EQ(arena.capacity_bytes(), 200u);
  double* a = arena.take<double>(4);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a) % 64, 0u);
  EXPECT_EQ(a[3], 0.0);
  std::uint8_t* b = arena.take<std::uint8_t>(100);  // starts at 64: 164 <= 200
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(arena.used_bytes(), 164u);
  EXPECT_EQ(arena.take<std::uint8_t>(9), nullptr);  // the next start is 192: 8 bytes left
  EXPECT_EQ(arena.failed_takes(), 1u);
  EXPECT_NE(arena.take<std::uint8_t>(8), nullptr);
  EXPECT_EQ(arena.used_bytes(), 200u);
  EXPECT_EQ(arena.take<std::uint8_t>(1000), nullptr);
  EXPECT_EQ(arena.failed_takes(), 2u);
  arena.seal();
  EXPECT_TRUE(arena.sealed());
}

TEST(InitArenaDeathTest, TakingAfterSealIsAFault) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  InitArena arena;
  ASSERT_TRUE(arena.reserve(64));
  arena.seal();
  EXPECT_DEATH(static_cast<void>(arena.take<int>(1)), "assertion failed: !sealed_");
}

TEST(RingBuffer, KeepsTheLastNAndCountsWhatItOverwrote) {
  RingBuffer<int, 3> ring;
  EXPECT_TRUE(ring.empty());
  int out = 0;
  EXPECT_FALSE(ring.pop(out));
  for (int i = 1; i <= 5; ++i) ring.push(i);
  EXPECT_TRUE(ring.full());
  EXPECT_EQ(ring.overwritten(), 2u);
  EXPECT_EQ(ring[0], 3);
  EXPECT_EQ(ring[2], 5);
  EXPECT_EQ(ring.newest(), 5);
  ASSERT_TRUE(ring.pop(out));
  EXPECT_EQ(out, 3);
  EXPECT_EQ(ring.size(), 2u);
  ring.clear();
  EXPECT_TRUE(ring.empty());
  constexpr std::size_t kCapacity = RingBuffer<int, 3>::capacity();
  EXPECT_EQ(kCapacity, 3u);
}

TEST(RingBufferDeathTest, ReadingPastTheKeptValuesIsAFault) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  RingBuffer<int, 2> ring;
  ring.push(1);
  EXPECT_DEATH(static_cast<void>(ring[1]), "i < size_ \\[i = 1, size_ = 1\\]");
}

TEST(RingBufferDeathTest, NewestOfAnEmptyRingIsAFault) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  RingBuffer<int, 2> ring;
  EXPECT_DEATH(static_cast<void>(ring.newest()), "size_ > 0");
}

// The checksum line: found only as the last line, exactly "# crc32: " + 8 lowercase hex digits, with
// or without a final newline or CR; the CRC covers every byte before the line.
TEST(TextChecksum, TheLastLineCarriesTheCrcOfEverythingBeforeIt) {
  const std::string content = "a: 1\nb: 2\n";
  char line[kTextCrcLineChars + 1];
  const std::uint32_t crc = crc32_ieee(reinterpret_cast<const std::uint8_t*>(content.data()), content.size());
  ASSERT_EQ(text_crc_line(crc, line, sizeof line), kTextCrcLineChars);
  const std::string file = content + line;
  TextCrc r = text_crc(file.data(), file.size());
  EXPECT_TRUE(r.present);
  EXPECT_TRUE(r.matches()) << std::hex << r.stored << " " << r.content;
  EXPECT_EQ(r.content_size, content.size());
  const std::string no_newline = file.substr(0, file.size() - 1);
  EXPECT_TRUE(text_crc(no_newline.data(), no_newline.size()).matches());
  const std::string crlf = no_newline + "\r\n";
  EXPECT_TRUE(text_crc(crlf.data(), crlf.size()).matches());
  std::string changed = file;
  changed[3] = '7';
  r = text_crc(changed.data(), changed.size());
  EXPECT_TRUE(r.present);
  EXPECT_FALSE(r.matches());
  std::string upper = file;
  for (std::size_t i = content.size() + 9; i < upper.size(); ++i) upper[i] = static_cast<char>(std::toupper(upper[i]));
  EXPECT_EQ(upper == file, std::string(line).find_first_of("abcdef") == std::string::npos);
  if (upper != file) {
    EXPECT_FALSE(text_crc(upper.data(), upper.size()).present) << upper;
  }
  const std::string after = file + "c: 3\n";  // not the last line: not a checksum line
  r = text_crc(after.data(), after.size());
  EXPECT_FALSE(r.present);
  EXPECT_EQ(r.content_size, after.size());
  EXPECT_FALSE(text_crc("", 0).present);
  EXPECT_FALSE(text_crc(line, kTextCrcLineChars - 2).present);  // a digit short
  EXPECT_EQ(text_crc_line(crc, line, kTextCrcLineChars), 0u);   // no room for the NUL
}

// stamp_text: the same stamped text whatever the old line said; content gains a final newline;
// a buffer without room refuses (0) rather than writing part of a line.
TEST(TextChecksum, StampingReplacesTheOldLineAndIsIdempotent) {
  char buf[64] = "a: 1\nb: 2";
  const std::size_t content = std::strlen(buf);
  const std::size_t n = stamp_text(buf, content, sizeof buf);
  ASSERT_EQ(n, content + 1 + kTextCrcLineChars);
  const std::string once(buf, n);
  EXPECT_EQ(once.substr(0, content + 1), "a: 1\nb: 2\n");
  EXPECT_TRUE(text_crc(once.data(), once.size()).matches()) << once;
  EXPECT_EQ(stamp_text(buf, n, sizeof buf), n);
  EXPECT_EQ(std::string(buf, n), once);
  buf[n - 2] = buf[n - 2] == '0' ? '1' : '0';  // a stale line is replaced, not kept
  ASSERT_FALSE(text_crc(buf, n).matches());
  EXPECT_EQ(stamp_text(buf, n, sizeof buf), n);
  EXPECT_EQ(std::string(buf, n), once);
  char empty[kTextCrcLineChars + 1];
  EXPECT_EQ(stamp_text(empty, 0, sizeof empty), kTextCrcLineChars);
  EXPECT_TRUE(text_crc(empty, kTextCrcLineChars).matches());
  char tight[16] = "a: 1";
  EXPECT_EQ(stamp_text(tight, 4, sizeof tight), 0u);
}

}  // namespace
}  // namespace slipnav
