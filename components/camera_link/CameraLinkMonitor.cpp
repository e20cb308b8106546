#include "components/camera_link/CameraLinkMonitor.hpp"

#include <algorithm>

namespace slipnav {

namespace {
constexpr std::int64_t kBinNs = 100000;                     // 0.1 ms
constexpr std::int64_t kCounterEventPeriodNs = 1000000000;  // counter events at most once a second
namespace ev = camera_event;
constexpr EventSpec kEvents[] = {
    {ev::kCameraLost, Severity::Warning, "camera.lost", {"side", "losses"}},
    {ev::kCameraStreaming, Severity::Info, "camera.streaming", {"side", "connects"}},
    {ev::kCameraIncomplete, Severity::Warning, "camera.incomplete_frames",
     {"side", "incomplete", "packets_missing", "packets_resent"}},
    {ev::kCameraUnpaired, Severity::Info, "camera.unpaired_frames", {"unpaired_left", "unpaired_right", "stamp_regressions"}},
    {ev::kCameraPairsDropped, Severity::Warning, "camera.pairs_dropped", {"dropped"}},
    {ev::kCameraPairsStale, Severity::Warning, "camera.pairs_stale", {"silence_ns", "left_state", "right_state"}},
    {ev::kCameraPairsRecovered, Severity::Info, "camera.pairs_recovered", {"outage_ns"}},
    {ev::kCameraFormat, Severity::Warning, "camera.wrong_format", {"side", "frames"}},
};
}  // namespace

EventTable CameraLinkMonitor::event_table() const { return slipnav::event_table(kEvents); }

Status CameraLinkMonitor::on_init(const InitContext&) {
  if (status_ == nullptr || stale_after_ns_ <= 0) return Status::InvalidArgument;
  ch_stale_ = add_channel("stale", "bool");
  ch_pairs_ = add_channel("pairs", "count");
  ch_latency_ = add_channel("latency_ms", "ms");
  return Status::Ok;
}

void CameraLinkMonitor::on_pair(std::int64_t stamp_ns, std::int64_t now_ns) {
  if (pairs_ > 0 && stamp_ns <= last_stamp_ns_) ++not_rising_;
  if (last_pair_now_ns_ >= 0 && now_ns - last_pair_now_ns_ > max_gap_ns_) max_gap_ns_ = now_ns - last_pair_now_ns_;
  if (stale_) {
    const std::int64_t outage = last_pair_now_ns_ >= 0 ? now_ns - last_pair_now_ns_ : now_ns - first_step_ns_;
    if (outage > longest_outage_ns_) longest_outage_ns_ = outage;
    stale_ = false;
    ++recoveries_;
    emit(Severity::Info, camera_event::kCameraPairsRecovered, outage);
  }
  last_stamp_ns_ = stamp_ns;
  last_pair_now_ns_ = now_ns;
  ++pairs_;
  const std::int64_t latency = now_ns - stamp_ns;
  last_latency_ns_ = latency;
  if (latency > latency_max_ns_) latency_max_ns_ = latency;
  latency_sum_ns_ += latency;
  std::int64_t bin = latency < 0 ? 0 : latency / kBinNs;
  if (bin >= kLatencyBins) bin = kLatencyBins - 1;
  ++latency_bins_[bin];
}

std::int64_t CameraLinkMonitor::latency_quantile_ns(double q) const {
  if (pairs_ == 0) return -1;
  const auto want = static_cast<std::uint64_t>(q * static_cast<double>(pairs_ - 1)) + 1;
  std::uint64_t seen = 0;
  for (int b = 0; b < kLatencyBins; ++b) {
    seen += latency_bins_[b];
    if (seen >= want) return (b + 1) * kBinNs;
  }
  return kLatencyBins * kBinNs;
}

bool CameraLinkMonitor::check_side(int side, bool counters_due) {
  const camera::SideStatus& s = status_->side[side];
  Seen& seen = seen_[side];
  const std::uint64_t losses = s.losses.load(std::memory_order_relaxed);
  const std::uint64_t connects = s.connects.load(std::memory_order_relaxed);
  if (losses != seen.losses) {
    seen.losses = losses;
    emit(Severity::Warning, camera_event::kCameraLost, side, static_cast<std::int64_t>(losses));
  }
  if (connects != seen.connects) {
    seen.connects = connects;
    emit(Severity::Info, camera_event::kCameraStreaming, side, static_cast<std::int64_t>(connects));
  }
  if (!counters_due) return false;
  bool emitted = false;
  const std::uint64_t incomplete = s.frames_incomplete.load(std::memory_order_relaxed);
  if (incomplete != seen.incomplete) {
    seen.incomplete = incomplete;
    emit(Severity::Warning, camera_event::kCameraIncomplete, side, static_cast<std::int64_t>(incomplete),
         static_cast<std::int64_t>(s.packets_missing.load(std::memory_order_relaxed)),
         static_cast<std::int64_t>(s.packets_resent.load(std::memory_order_relaxed)));
    emitted = true;
  }
  const std::uint64_t format = s.format_mismatches.load(std::memory_order_relaxed);
  if (format != seen.format) {
    seen.format = format;
    emit(Severity::Warning, camera_event::kCameraFormat, side, static_cast<std::int64_t>(format));
    emitted = true;
  }
  return emitted;
}

void CameraLinkMonitor::on_step(const CycleContext& ctx) {
  const std::int64_t now = ctx.now_ns;
  if (first_step_ns_ < 0) first_step_ns_ = now;
  const bool counters_due = now >= next_counter_event_ns_;
  bool emitted = check_side(0, counters_due);
  emitted = check_side(1, counters_due) || emitted;
  if (counters_due) {
    const std::uint64_t ul = status_->unpaired[0].load(std::memory_order_relaxed);
    const std::uint64_t ur = status_->unpaired[1].load(std::memory_order_relaxed);
    const std::uint64_t reg = status_->stamp_regressions[0].load(std::memory_order_relaxed) +
                              status_->stamp_regressions[1].load(std::memory_order_relaxed);
    const std::uint64_t dropped = status_->pairs_dropped.load(std::memory_order_relaxed);
    if (ul + ur + reg != seen_unpaired_) {
      seen_unpaired_ = ul + ur + reg;
      emit(Severity::Info, camera_event::kCameraUnpaired, static_cast<std::int64_t>(ul), static_cast<std::int64_t>(ur),
           static_cast<std::int64_t>(reg));
      emitted = true;
    }
    if (dropped != seen_dropped_) {
      seen_dropped_ = dropped;
      emit(Severity::Warning, camera_event::kCameraPairsDropped, static_cast<std::int64_t>(dropped));
      emitted = true;
    }
    // Rate limit: the next counter events a second later (state changes are never delayed).
    next_counter_event_ns_ = emitted ? now + kCounterEventPeriodNs : now;
  }
  const std::int64_t since = last_pair_now_ns_ >= 0 ? now - last_pair_now_ns_ : now - first_step_ns_;
  const std::int64_t limit = last_pair_now_ns_ >= 0 ? stale_after_ns_ : std::max(stale_after_ns_, kStartupGraceNs);
  if (!stale_ && since > limit) {
    stale_ = true;
    ++stale_events_;
    emit(Severity::Warning, camera_event::kCameraPairsStale, since,
         static_cast<std::int64_t>(status_->side[0].state.load(std::memory_order_relaxed)),
         static_cast<std::int64_t>(status_->side[1].state.load(std::memory_order_relaxed)));
  }
  publish(ch_stale_, stale_ ? 1.0 : 0.0);
  publish(ch_pairs_, static_cast<double>(pairs_));
  publish(ch_latency_, static_cast<double>(last_latency_ns_) * 1e-6);
}

}  // namespace slipnav
