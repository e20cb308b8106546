#include "components/image_ring/ImageRing.hpp"

#include <cstring>

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {image_ring_event::kStaleLookup, Severity::Debug, "image_ring.stale_lookup", {"slot", "generation_asked", "generation_held"}},
    {image_ring_event::kRingBusy, Severity::Warning, "image_ring.busy", {"acquire_failures"}},
    {image_ring_event::kBadImage, Severity::Warning, "image_ring.bad_image", {"width", "height", "channels"}},
    {image_ring_event::kPairRejected, Severity::Warning, "image_ring.pair_rejected", {"stamp_ns", "status"}},
};
}  // namespace

EventTable ImageRing::event_table() const { return slipnav::event_table(kEvents); }

Status ImageRing::on_init(const InitContext& ctx) {
  if (config_.slots < 2 || config_.slots > kMaxSlots) return Status::InvalidArgument;
  if (config_.max_width <= 0 || config_.max_height <= 0 || config_.max_width > 8192 || config_.max_height > 8192) {
    return Status::InvalidArgument;
  }
  if (config_.max_channels != 1 && config_.max_channels != 3) return Status::InvalidArgument;
  slot_count_ = config_.slots;
  slots_ = ctx.arena->take<Slot>(slot_count_);
  const std::size_t stride = static_cast<std::size_t>(config_.max_width) * static_cast<std::size_t>(config_.max_channels);
  const std::size_t plane = stride * static_cast<std::size_t>(config_.max_height);
  pixels_ = ctx.arena->take<std::uint8_t>(plane * slot_count_);
  if (slots_ == nullptr || pixels_ == nullptr) return Status::CapacityExceeded;
  for (std::uint16_t i = 0; i < slot_count_; ++i) {
    ImageU8& im = slots_[i].image;
    im.data = pixels_ + plane * i;
    im.width = config_.max_width;
    im.height = config_.max_height;
    im.stride = static_cast<std::int32_t>(stride);
    im.channels = config_.max_channels;
  }
  ch_published_ = add_channel("images_published", "count");
  ch_stale_ = add_channel("stale_lookups", "count");
  ch_busy_ = add_channel("acquire_failures", "count");
  return Status::Ok;
}

void ImageRing::on_step(const CycleContext&) {
  const std::uint64_t failures = acquire_failures();
  if (failures != reported_failures_) {  // the I/O thread cannot emit: report its refusals here
    reported_failures_ = failures;
    emit(Severity::Warning, image_ring_event::kRingBusy, static_cast<std::int64_t>(failures));
  }
  Component::publish(ch_published_, static_cast<double>(images_published()));
  Component::publish(ch_stale_, static_cast<double>(stale_));
  Component::publish(ch_busy_, static_cast<double>(failures));
}

Status ImageRing::acquire(ImageWriteSlot& out) {
  out = ImageWriteSlot{};
  if (slots_ == nullptr) return Status::NotInitialized;
  // Oldest unpinned slot first; bounded: at most slot_count_ candidates, each tried once.
  std::uint32_t tried = 0;  // bit mask would need 64 bits: kMaxSlots = 64
  std::uint64_t tried_mask = 0;
  while (tried < slot_count_) {
    std::int32_t best = -1;
    std::uint64_t best_seq = 0;
    for (std::uint16_t i = 0; i < slot_count_; ++i) {
      if ((tried_mask >> i) & 1u) continue;
      if (slots_[i].state.load(std::memory_order_acquire) != 0) continue;
      const std::uint64_t seq = slots_[i].sequence.load(std::memory_order_relaxed);
      if (best < 0 || seq < best_seq) {
        best = i;
        best_seq = seq;
      }
    }
    if (best < 0) break;
    tried_mask |= (std::uint64_t{1} << best);
    ++tried;
    Slot& s = slots_[best];
    std::uint32_t expected = 0;
    if (s.state.compare_exchange_strong(expected, kWriting, std::memory_order_acq_rel)) {
      // Exclusive now: invalidate old handles before touching the pixels.
      s.published.store(false, std::memory_order_relaxed);
      std::uint32_t g = s.generation.load(std::memory_order_relaxed) + 1;
      if (g == 0) g = 1;  // 0 is never a valid generation
      s.generation.store(g, std::memory_order_release);
      out.slot = static_cast<std::uint16_t>(best);
      out.image = s.image;
      return Status::Ok;
    }
  }
  acquire_failures_.fetch_add(1, std::memory_order_relaxed);
  return Status::CapacityExceeded;
}

void ImageRing::abandon(const ImageWriteSlot& slot) {
  if (slots_ == nullptr || slot.slot >= slot_count_) return;
  Slot& s = slots_[slot.slot];
  if (s.state.load(std::memory_order_relaxed) != kWriting) return;
  s.state.store(0, std::memory_order_release);  // stays unpublished: old handles remain stale
}

Status ImageRing::publish(const ImageWriteSlot& slot, const ImageMeta& meta, std::int32_t width,
                          std::int32_t height, std::int32_t channels, ImageHandle* published) {
  if (slots_ == nullptr) return Status::NotInitialized;
  if (slot.slot >= slot_count_) return Status::InvalidArgument;
  Slot& s = slots_[slot.slot];
  if (s.state.load(std::memory_order_relaxed) != kWriting) return Status::InvalidArgument;
  if (width <= 0 || height <= 0 || width > config_.max_width || height > config_.max_height ||
      (channels != 1 && channels != 3) || channels > config_.max_channels) {
    bad_images_.fetch_add(1, std::memory_order_relaxed);
    abandon(slot);
    return Status::BadData;
  }
  s.meta = meta;
  s.image.width = width;
  s.image.height = height;
  s.image.channels = channels;
  const std::uint64_t seq = next_sequence_.fetch_add(1, std::memory_order_relaxed) + 1;
  s.sequence.store(seq, std::memory_order_relaxed);
  s.published.store(true, std::memory_order_relaxed);
  ImageHandle h;
  h.slot = slot.slot;
  h.generation = s.generation.load(std::memory_order_relaxed);
  s.state.store(0, std::memory_order_release);  // readable from here
  published_.fetch_add(1, std::memory_order_relaxed);
  if (published != nullptr) *published = h;
  return queue_.try_push(h) ? Status::Ok : Status::CapacityExceeded;
}

Status ImageRing::write(const ConstImageU8& src, const ImageMeta& meta, ImageHandle* published) {
  if (!src.valid() || src.width > config_.max_width || src.height > config_.max_height ||
      (src.channels != 1 && src.channels != 3) || src.channels > config_.max_channels) {
    bad_images_.fetch_add(1, std::memory_order_relaxed);
    return Status::BadData;
  }
  ImageWriteSlot w;
  const Status a = acquire(w);
  if (!ok(a)) return a;
  const std::size_t row_bytes = static_cast<std::size_t>(src.width) * static_cast<std::size_t>(src.channels);
  for (std::int32_t y = 0; y < src.height; ++y) std::memcpy(w.image.row(y), src.row(y), row_bytes);
  return publish(w, meta, src.width, src.height, src.channels, published);
}

bool ImageRing::poll(ImageHandle& out) {
  ImageHandle h;
  for (std::size_t i = 0; i < kQueueDepth && queue_.try_pop(h); ++i) {
    ++polled_;
    const std::uint64_t seq = slots_[h.slot].sequence.load(std::memory_order_acquire);
    if (current(h) && seq > last_seen_sequence_) {
      last_seen_sequence_ = seq;
      out = h;
      return true;
    }
    if (seq <= last_seen_sequence_ && current(h)) continue;  // already handed out by the rescue scan
    ++stale_;  // overwritten before the flight side saw it
  }
  // Queue empty. If announcements were dropped (queue full), images may sit in the ring unseen:
  // hand out the oldest published slot newer than anything seen so far (bounded scan).
  const std::uint64_t drops = queue_.dropped();
  if (drops == drops_rescued_) return false;
  std::int32_t best = -1;
  std::uint64_t best_seq = 0;
  for (std::uint16_t i = 0; i < slot_count_; ++i) {
    const Slot& s = slots_[i];
    if ((s.state.load(std::memory_order_acquire) & kWriting) != 0 || !s.published.load(std::memory_order_acquire)) continue;
    const std::uint64_t seq = s.sequence.load(std::memory_order_acquire);
    if (seq > last_seen_sequence_ && (best < 0 || seq < best_seq)) {
      best = i;
      best_seq = seq;
    }
  }
  if (best < 0) {
    drops_rescued_ = drops;  // nothing unseen is left in the ring
    return false;
  }
  h.slot = static_cast<std::uint16_t>(best);
  h.generation = slots_[best].generation.load(std::memory_order_acquire);
  if (!current(h)) return false;  // rewritten right now: the next poll sees its announcement or rescans
  last_seen_sequence_ = best_seq;
  ++rescued_;
  out = h;
  return true;
}

bool ImageRing::current(const ImageHandle& handle) const {
  if (slots_ == nullptr || handle.slot >= slot_count_ || handle.generation == 0) return false;
  const Slot& s = slots_[handle.slot];
  return (s.state.load(std::memory_order_acquire) & kWriting) == 0 &&
         s.generation.load(std::memory_order_acquire) == handle.generation &&
         s.published.load(std::memory_order_acquire);
}

bool ImageRing::try_pin(Slot& s) {
  std::uint32_t cur = s.state.load(std::memory_order_acquire);
  for (int i = 0; i < 8; ++i) {  // bounded retries against concurrent pin/unpin of the same slot
    if ((cur & kWriting) != 0) return false;
    if (s.state.compare_exchange_weak(cur, cur + 1, std::memory_order_acq_rel)) return true;
  }
  return false;
}

Status ImageRing::pin(const ImageHandle& handle, ImageView& out) {
  out = ImageView{};
  if (slots_ == nullptr) return Status::NotInitialized;
  if (handle.slot >= slot_count_ || handle.generation == 0) return Status::InvalidArgument;
  Slot& s = slots_[handle.slot];
  if (s.generation.load(std::memory_order_acquire) != handle.generation) {
    ++stale_;
    emit(Severity::Debug, image_ring_event::kStaleLookup, handle.slot, handle.generation,
         s.generation.load(std::memory_order_relaxed));
    return Status::Stale;
  }
  if (!try_pin(s)) return Status::Timeout;  // being written: the handle is about to go stale
  // Pinned: the writer cannot start; re-check that the slot still holds this image.
  if (s.generation.load(std::memory_order_acquire) != handle.generation ||
      !s.published.load(std::memory_order_acquire)) {
    s.state.fetch_sub(1, std::memory_order_acq_rel);
    ++stale_;
    emit(Severity::Debug, image_ring_event::kStaleLookup, handle.slot, handle.generation,
         s.generation.load(std::memory_order_relaxed));
    return Status::Stale;
  }
  out.handle = handle;
  out.image = ConstImageU8(s.image);
  out.meta = &s.meta;
  return Status::Ok;
}

void ImageRing::unpin(const ImageHandle& handle) {
  if (slots_ == nullptr || handle.slot >= slot_count_) return;
  Slot& s = slots_[handle.slot];
  const std::uint32_t cur = s.state.load(std::memory_order_acquire);
  SLIPNAV_ASSERT((cur & ~kWriting) > 0, cur);  // unpin without pin is a fault
  s.state.fetch_sub(1, std::memory_order_acq_rel);
}

Status ImageRing::meta(const ImageHandle& handle, ImageMeta& out) {
  ImageView v;
  const Status st = pin(handle, v);
  if (!ok(st)) return st;
  out = *v.meta;
  unpin(handle);
  return Status::Ok;
}

std::uint32_t ImageRing::pin_count(std::uint16_t slot) const {
  if (slots_ == nullptr || slot >= slot_count_) return 0;
  return slots_[slot].state.load(std::memory_order_acquire) & ~kWriting;
}

}  // namespace slipnav
