#pragma once
// Return codes for everything that can fail. No exceptions cross component boundaries; every
// caller checks the Status (the type is [[nodiscard]]).
#include <cstdint>

namespace slipnav {

enum class [[nodiscard]] Status : std::uint8_t {
  Ok = 0,
  InvalidArgument,   // a parameter or configuration value is out of range
  CapacityExceeded,  // a fixed-capacity container or pool is full
  NotInitialized,    // used before init() completed
  AlreadyInitialized,
  Empty,             // nothing to read
  Timeout,           // a deadline passed
  IoError,           // an OS call failed
  BadData,           // malformed input: frame, file, line, image
  ChecksumMismatch,  // a file or frame failed its integrity check
  VersionMismatch,   // a file of an unsupported version
  Stale,             // data older than its validity window
  Unsupported,
};

inline bool ok(Status s) { return s == Status::Ok; }

inline const char* to_string(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::InvalidArgument: return "invalid argument";
    case Status::CapacityExceeded: return "capacity exceeded";
    case Status::NotInitialized: return "not initialized";
    case Status::AlreadyInitialized: return "already initialized";
    case Status::Empty: return "empty";
    case Status::Timeout: return "timeout";
    case Status::IoError: return "I/O error";
    case Status::BadData: return "bad data";
    case Status::ChecksumMismatch: return "checksum mismatch";
    case Status::VersionMismatch: return "version mismatch";
    case Status::Stale: return "stale";
    case Status::Unsupported: return "unsupported";
  }
  return "unknown";
}

}  // namespace slipnav
