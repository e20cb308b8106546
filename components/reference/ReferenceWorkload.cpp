#include "components/reference/ReferenceWorkload.hpp"

namespace slipnav {

Status ReferenceWorkload::on_init(const InitContext& ctx) {
  if (samples_ < 3) return Status::InvalidArgument;
  buffer_ = ctx.arena->take<float>(samples_);
  if (buffer_ == nullptr) return Status::CapacityExceeded;
  // Deterministic content: a small linear congruential sequence.
  std::uint32_t state = 12345u;
  for (std::uint32_t i = 0; i < samples_; ++i) {
    state = state * 1664525u + 1013904223u;
    buffer_[i] = static_cast<float>(state >> 8) / 16777216.0f;
  }
  checksum_channel_ = add_channel("checksum", "");
  passes_channel_ = add_channel("passes", "count");
  return Status::Ok;
}

void ReferenceWorkload::on_step(const CycleContext& ctx) {
  WorkBudget& budget = *ctx.budget;
  // Bounded: at most samples_ iterations per run, fewer if the budget runs out.
  for (std::uint32_t n = 0; n < samples_ && budget.take(1); ++n) {
    const std::uint32_t i = position_;
    const std::uint32_t prev = i == 0 ? 0 : i - 1;
    const std::uint32_t next = i + 1 == samples_ ? i : i + 1;
    buffer_[i] = 0.25f * buffer_[prev] + 0.5f * buffer_[i] + 0.25f * buffer_[next];
    running_sum_ += buffer_[i];
    ++position_;
    if (position_ == samples_) {
      position_ = 0;
      ++passes_;
      last_checksum_ = running_sum_;
      running_sum_ = 0.0;
      publish(checksum_channel_, last_checksum_);
      publish(passes_channel_, static_cast<double>(passes_));
    }
  }
}

}  // namespace slipnav
