#pragma once
// ReferenceWorkload: a small, fully deterministic component used to calibrate the framework's
// timing and no-heap tests (and as the template of a sliceable component). Each run it smooths a
// buffer of `samples` floats (taken from the arena at init) with a 3-tap filter, in slices of at
// most the member's work budget, resuming where it stopped; a full pass publishes its checksum.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"

namespace slipnav {

class ReferenceWorkload final : public Component {
 public:
  explicit ReferenceWorkload(std::uint32_t samples) : Component("reference"), samples_(samples) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  std::uint64_t passes() const { return passes_; }
  double last_checksum() const { return last_checksum_; }
  std::uint32_t position() const { return position_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  std::uint32_t samples_;
  float* buffer_ = nullptr;
  std::uint32_t position_ = 0;
  std::uint64_t passes_ = 0;
  double running_sum_ = 0.0;
  double last_checksum_ = 0.0;
  ChannelId checksum_channel_ = kInvalidChannel;
  ChannelId passes_channel_ = kInvalidChannel;
};

}  // namespace slipnav
