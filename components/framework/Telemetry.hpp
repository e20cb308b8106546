#pragma once
// TelemetryTable: a fixed table of telemetry channels, each holding its latest value and time
// stamp. Channels are registered at init (name, units) and set on the periodic path by id: O(1),
// no allocation. Ground code snapshots the table into CSV.
#include <cstddef>
#include <cstdint>

namespace slipnav {

using ChannelId = std::uint16_t;
constexpr ChannelId kInvalidChannel = 0xFFFF;

class TelemetryTable {
 public:
  static constexpr std::size_t kCapacity = 256;
  static constexpr std::size_t kNameLength = 48;

  struct Channel {
    char name[kNameLength] = {};
    char units[16] = {};
    double value = 0.0;
    std::int64_t stamp_ns = -1;  // -1: never set
    std::uint64_t updates = 0;
  };

  // Init only. Returns kInvalidChannel when the table is full or the name is empty/duplicate.
  ChannelId register_channel(const char* name, const char* units);
  void set(ChannelId id, double value, std::int64_t stamp_ns) {
    if (id >= count_ || id >= kCapacity) return;
    channels_[id].value = value;
    channels_[id].stamp_ns = stamp_ns;
    ++channels_[id].updates;
  }
  ChannelId find(const char* name) const;
  std::size_t size() const { return count_; }
  const Channel& channel(std::size_t i) const { return channels_[i]; }

 private:
  Channel channels_[kCapacity];
  std::size_t count_ = 0;
};

}  // namespace slipnav
