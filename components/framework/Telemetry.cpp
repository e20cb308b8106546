#include "components/framework/Telemetry.hpp"

#include <cstring>

namespace slipnav {

namespace {
void copy_bounded(char* dst, std::size_t cap, const char* src) {
  std::size_t i = 0;
  for (; i + 1 < cap && src[i] != '\0'; ++i) dst[i] = src[i];
  dst[i] = '\0';
}
}  // namespace

ChannelId TelemetryTable::register_channel(const char* name, const char* units) {
  if (name == nullptr || name[0] == '\0' || count_ == kCapacity) return kInvalidChannel;
  if (find(name) != kInvalidChannel) return kInvalidChannel;
  Channel& c = channels_[count_];
  copy_bounded(c.name, kNameLength, name);
  copy_bounded(c.units, sizeof(c.units), units == nullptr ? "" : units);
  return static_cast<ChannelId>(count_++);
}

ChannelId TelemetryTable::find(const char* name) const {
  for (std::size_t i = 0; i < count_; ++i) {
    if (std::strncmp(channels_[i].name, name, kNameLength) == 0) return static_cast<ChannelId>(i);
  }
  return kInvalidChannel;
}

}  // namespace slipnav
