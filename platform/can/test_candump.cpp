// candump -L parser and formatter: canonical lines round-trip byte-identically, every frame kind,
// malformed lines rejected with the right reason, the reader counts and reports them by line number.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "platform/can/CandumpLog.hpp"

namespace slipnav {
namespace {

using candump::CandumpError;
using candump::LineKind;

candump::Record parse_ok(const std::string& line) {
  candump::Record r;
  CandumpError err = CandumpError::None;
  EXPECT_EQ(candump::parse_line(line.data(), line.size(), r, &err), LineKind::Frame) << line;
  EXPECT_EQ(err, CandumpError::None);
  return r;
}

std::string format(const CanFrame& f, const char* iface) {
  char buf[candump::kMaxLineChars];
  const std::size_t n = candump::format_line(f, iface, buf, sizeof(buf));
  return std::string(buf, n);
}

CandumpError parse_error(const std::string& line) {
  candump::Record r;
  CandumpError err = CandumpError::None;
  EXPECT_EQ(candump::parse_line(line.data(), line.size(), r, &err), LineKind::Malformed) << line;
  return err;
}

TEST(Candump, StandardFrame) {
  const candump::Record r = parse_ok("(1436509052.249713) can0 123#DEADBEEF");
  EXPECT_EQ(r.frame.id, 0x123u);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_FALSE(r.frame.remote);
  EXPECT_FALSE(r.frame.error);
  ASSERT_EQ(r.frame.dlc, 4);
  EXPECT_EQ(r.frame.data[0], 0xDE);
  EXPECT_EQ(r.frame.data[3], 0xEF);
  EXPECT_EQ(r.frame.data[4], 0);
  EXPECT_EQ(r.frame.stamp_ns, 1436509052249713000LL);
  EXPECT_STREQ(r.iface, "can0");
  EXPECT_EQ(r.iface_len, 4);
}

TEST(Candump, ExtendedIdsAreEightDigitsEvenWhenSmall) {
  const candump::Record r = parse_ok("(1587955771.851058) vcan0 00000285#1DB01DB000000000");
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x285u);
  EXPECT_EQ(r.frame.dlc, 8);
  EXPECT_EQ(format(r.frame, r.iface), "(1587955771.851058) vcan0 00000285#1DB01DB000000000\n");
  const candump::Record big = parse_ok("(0000000001.000001) can1 1FFFFFFF#");
  EXPECT_EQ(big.frame.id, 0x1FFFFFFFu);
  EXPECT_EQ(big.frame.dlc, 0);
}

TEST(Candump, RemoteFramesWithAndWithoutDlc) {
  candump::Record r = parse_ok("(1.000000) can0 7FF#R");
  EXPECT_TRUE(r.frame.remote);
  EXPECT_EQ(r.frame.dlc, 0);
  EXPECT_EQ(format(r.frame, "can0"), "(0000000001.000000) can0 7FF#R\n");
  r = parse_ok("(1.000000) can0 12345678#R8");
  EXPECT_TRUE(r.frame.remote);
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.dlc, 8);
  EXPECT_EQ(format(r.frame, "can0"), "(0000000001.000000) can0 12345678#R8\n");
  EXPECT_EQ(parse_error("(1.000000) can0 123#R9"), CandumpError::BadRemote);
  EXPECT_EQ(parse_error("(1.000000) can0 123#R11"), CandumpError::BadRemote);
}

TEST(Candump, ErrorFramesCarryTheErrFlag) {
  const candump::Record r = parse_ok("(1.000000) can0 20000040#0000000000000000");
  EXPECT_TRUE(r.frame.error);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x40u);  // CAN_ERR_BUSOFF
  EXPECT_EQ(format(r.frame, "can0"), "(0000000001.000000) can0 20000040#0000000000000000\n");
  EXPECT_EQ(parse_error("(1.000000) can0 20000040#R"), CandumpError::BadRemote);
  EXPECT_EQ(parse_error("(1.000000) can0 60000040#00"), CandumpError::BadId);
}

TEST(Candump, CanFdAndRawDlcAreUnsupportedNotMalformed) {
  candump::Record r;
  const std::string fd = "(1.000000) can0 123##1DEADBEEF";
  EXPECT_EQ(candump::parse_line(fd.data(), fd.size(), r), LineKind::Unsupported);
  const std::string raw = "(1.000000) can0 123#1122334455667788_C";
  EXPECT_EQ(candump::parse_line(raw.data(), raw.size(), r), LineKind::Unsupported);
}

TEST(Candump, AcceptsSeparatorsLowerCaseCrAndShortStamps) {
  const candump::Record r = parse_ok("(12.5) can0 0f7#01.fd.01\r");
  EXPECT_EQ(r.frame.id, 0xF7u);
  ASSERT_EQ(r.frame.dlc, 3);
  EXPECT_EQ(r.frame.data[1], 0xFD);
  EXPECT_EQ(r.frame.stamp_ns, 12500000000LL);
  // Canonical output: upper case, 10.6 digits, no separators.
  EXPECT_EQ(format(r.frame, r.iface), "(0000000012.500000) can0 0F7#01FD01\n");
  const candump::Record ns = parse_ok("(1.123456789) can0 001#");
  EXPECT_EQ(ns.frame.stamp_ns, 1123456789LL);
  EXPECT_EQ(format(ns.frame, "can0"), "(0000000001.123456) can0 001#\n");  // truncated to us
}

TEST(Candump, BlankAndCommentLines) {
  candump::Record r;
  for (const char* s : {"", "   ", "# a comment", "\r"}) {
    EXPECT_EQ(candump::parse_line(s, std::strlen(s), r), LineKind::Blank) << s;
  }
}

TEST(Candump, MalformedLinesSayWhy) {
  EXPECT_EQ(parse_error("1436509052.249713 can0 123#00"), CandumpError::NoTimestamp);
  EXPECT_EQ(parse_error("(1436509052.249713 can0 123#00"), CandumpError::BadTimestamp);
  EXPECT_EQ(parse_error("(.249713) can0 123#00"), CandumpError::BadTimestamp);
  EXPECT_EQ(parse_error("(1.) can0 123#00"), CandumpError::BadTimestamp);
  EXPECT_EQ(parse_error("(99999999999.0) can0 123#00"), CandumpError::BadTimestamp);
  EXPECT_EQ(parse_error("(9999999999.0) can0 123#00"), CandumpError::BadTimestamp);  // int64 ns overflow
  EXPECT_EQ(parse_error("(1.0)can0 123#00"), CandumpError::BadInterface);
  EXPECT_EQ(parse_error("(1.0) can0"), CandumpError::BadInterface);
  EXPECT_EQ(parse_error("(1.0) abcdefghijklmnop 123#00"), CandumpError::BadInterface);
  EXPECT_EQ(parse_error(std::string("(1.0) ca\0n 123#00", 16)), CandumpError::BadInterface);
  EXPECT_EQ(parse_error("(1.0) ca\x01n 123#00"), CandumpError::BadInterface);
  EXPECT_EQ(parse_error("(1.0) can0 12#00"), CandumpError::BadId);
  EXPECT_EQ(parse_error("(1.0) can0 1234#00"), CandumpError::BadId);
  EXPECT_EQ(parse_error("(1.0) can0 800#00"), CandumpError::BadId);
  EXPECT_EQ(parse_error("(1.0) can0 123456789#00"), CandumpError::BadId);
  EXPECT_EQ(parse_error("(1.0) can0 G23#00"), CandumpError::BadId);
  EXPECT_EQ(parse_error("(1.0) can0 123"), CandumpError::BadId);
  EXPECT_EQ(parse_error("(1.0) can0 123#0"), CandumpError::OddDataDigits);
  EXPECT_EQ(parse_error("(1.0) can0 123#0G"), CandumpError::BadData);
  EXPECT_EQ(parse_error("(1.0) can0 123#001122334455667788"), CandumpError::TooManyBytes);
  EXPECT_EQ(parse_error("(1.0) can0 123#00 extra"), CandumpError::BadData);
  EXPECT_EQ(parse_error("(1.0) can0 123#R x"), CandumpError::BadRemote);
  EXPECT_EQ(parse_error("(1.0) can0 123#00_5"), CandumpError::TrailingGarbage);
  EXPECT_EQ(parse_error(std::string(200, 'x')), CandumpError::LineTooLong);
  candump::Record r;
  EXPECT_EQ(candump::parse_line(nullptr, 10, r), LineKind::Blank);
}

TEST(Candump, FormatRejectsWhatItCannotRepresent) {
  char buf[candump::kMaxLineChars];
  CanFrame f;
  f.id = 0x800;
  EXPECT_EQ(candump::format_line(f, "can0", buf, sizeof(buf)), 0u);
  f.id = 0x123;
  f.dlc = 9;
  EXPECT_EQ(candump::format_line(f, "can0", buf, sizeof(buf)), 0u);
  f.dlc = 1;
  EXPECT_EQ(candump::format_line(f, "", buf, sizeof(buf)), 0u);
  EXPECT_EQ(candump::format_line(f, "can 0", buf, sizeof(buf)), 0u);
  EXPECT_EQ(candump::format_line(f, "abcdefghijklmnop", buf, sizeof(buf)), 0u);
  EXPECT_EQ(candump::format_line(f, "can0", buf, 10), 0u);
  f.stamp_ns = -1;
  EXPECT_EQ(candump::format_line(f, "can0", buf, sizeof(buf)), 0u);
  f.stamp_ns = 0;
  f.extended = true;
  f.id = 0x20000000;
  EXPECT_EQ(candump::format_line(f, "can0", buf, sizeof(buf)), 0u);
}

TEST(Candump, EveryDlcRoundTrips) {
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    for (bool ext : {false, true}) {
      CanFrame f;
      f.extended = ext;
      f.id = ext ? 0x1ABCDE0u + dlc : 0x700u + dlc;
      f.dlc = dlc;
      for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(0x11 * i + dlc);
      f.stamp_ns = 1700000000123456000LL + dlc;  // sub-us part dropped by the format
      const std::string line = format(f, "vcan0");
      const candump::Record r = parse_ok(line.substr(0, line.size() - 1));
      CanFrame expect = f;
      expect.stamp_ns = f.stamp_ns / 1000 * 1000;
      EXPECT_EQ(r.frame, expect) << line;
      EXPECT_EQ(format(r.frame, r.iface), line);
    }
  }
}

TEST(CandumpReader, CountsAndReportsBadLinesWithLineNumbers) {
  const std::string log =
      "(1.000000) can0 100#01\n"           // 1
      "garbage\n"                           // 2 malformed
      "\n"                                  // 3 blank
      "(1.000100) can0 101##0AABB\n"        // 4 CAN FD
      "(1.000200) can0 102#0\n"             // 5 malformed (odd digits)
      "(0.999000) can0 103#03\n"            // 6 time backwards
      "(1.000300) can0 104#04";             // 7 no final newline
  candump::CandumpReader reader;
  reader.reset(log.data(), log.size());
  CanBusEventQueue events;
  candump::Record r;
  std::uint32_t ids[8] = {};
  std::uint64_t lines[8] = {};
  int n = 0;
  while (reader.next(r, &events) == Status::Ok) {
    ids[n] = r.frame.id;
    lines[n] = reader.line_number();
    ++n;
  }
  ASSERT_EQ(n, 3);
  EXPECT_EQ(ids[0], 0x100u);
  EXPECT_EQ(ids[1], 0x103u);
  EXPECT_EQ(ids[2], 0x104u);
  EXPECT_EQ(lines[1], 6u);
  EXPECT_EQ(lines[2], 7u);
  const candump::ReaderStats& s = reader.stats();
  EXPECT_EQ(s.lines, 7u);
  EXPECT_EQ(s.frames, 3u);
  EXPECT_EQ(s.malformed, 2u);
  EXPECT_EQ(s.blank, 1u);
  EXPECT_EQ(s.unsupported, 1u);
  EXPECT_EQ(s.time_backwards, 1u);
  EXPECT_EQ(s.first_error_line, 2u);
  EXPECT_EQ(s.last_error_line, 5u);
  EXPECT_EQ(s.last_error, CandumpError::OddDataDigits);
  CanBusEvent e;
  ASSERT_TRUE(events.pop(e));
  EXPECT_EQ(e.kind, CanBusEventKind::LogMalformedLine);
  EXPECT_EQ(e.a0, 2);
  EXPECT_EQ(e.a1, static_cast<std::int64_t>(CandumpError::NoTimestamp));
  ASSERT_TRUE(events.pop(e));
  EXPECT_EQ(e.kind, CanBusEventKind::LogUnsupported);
  EXPECT_EQ(e.a0, 4);
  ASSERT_TRUE(events.pop(e));
  EXPECT_EQ(e.kind, CanBusEventKind::LogMalformedLine);
  EXPECT_EQ(e.a0, 5);
  ASSERT_TRUE(events.pop(e));
  EXPECT_EQ(e.kind, CanBusEventKind::LogTimeBackwards);
  EXPECT_EQ(e.a0, 6);
  EXPECT_EQ(e.a1, 1000000);  // 1 ms back
  EXPECT_FALSE(events.pop(e));
  EXPECT_TRUE(reader.at_end());
}

TEST(CandumpReader, LineBudgetBoundsOneCall) {
  std::string log;
  for (int i = 0; i < 50; ++i) log += "bad line\n";
  log += "(1.0) can0 123#\n";
  candump::CandumpReader reader;
  reader.reset(log.data(), log.size());
  candump::Record r;
  EXPECT_EQ(reader.next(r, nullptr, 20), Status::Timeout);
  EXPECT_EQ(reader.next(r, nullptr, 20), Status::Timeout);
  EXPECT_EQ(reader.next(r, nullptr, 20), Status::Ok);
  EXPECT_EQ(reader.line_number(), 51u);
  EXPECT_EQ(reader.next(r, nullptr, 20), Status::Empty);
}

TEST(CandumpReader, BinaryGarbageNeverCrashes) {
  std::string junk;
  std::uint32_t x = 12345;
  for (int i = 0; i < 20000; ++i) {
    x = x * 1664525u + 1013904223u;
    junk.push_back(static_cast<char>(x >> 24));
  }
  candump::CandumpReader reader;
  reader.reset(junk.data(), junk.size());
  candump::Record r;
  int guard = 0;
  while (reader.next(r) != Status::Empty && ++guard < 100000) {
  }
  EXPECT_TRUE(reader.at_end());
  EXPECT_GT(reader.stats().malformed, 0u);
}

}  // namespace
}  // namespace slipnav
