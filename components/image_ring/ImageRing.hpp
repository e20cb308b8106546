#pragma once
// ImageRing: the N most recent camera images with their poses, intrinsics and time stamps, in fixed
// slots taken from the InitArena (thesis 2.7: map cells point into a ring buffer of recent images).
//
// Handles: every write of a slot gets a new generation number; an ImageHandle is (slot,
//   generation). Once the slot is rewritten the handle is stale: pin()/meta() fail with
//   Status::Stale and the failure is counted (stale_lookups), so a map cell can never classify a
//   patch cut from a different image than the one it recorded.
// Threads: one I/O (producer) thread and the flight (consumer) thread.
//   I/O side:    acquire(slot) -> fill slot.image -> publish(slot, meta, w, h, c)
//                (or abandon(slot)). publish announces the handle through an SpscQueue.
//   Flight side: poll(handle) takes announced handles in order; pin(handle, view) ... unpin(handle)
//                around every read of the pixels.
// Reuse policy: acquire() takes the OLDEST UNPINNED slot (never-written slots first, then the
//   smallest publish sequence). A slot pinned by the flight thread is never handed to the writer,
//   and pinning refuses a slot that is being written, so the pixels a reader holds cannot change
//   under it. Pin for as long as the pixels are read (the patch index pins for one patch cut;
//   a sliced consumer such as stereo pins across its slices and unpins when the frame is done).
//   If every slot is pinned or being written, acquire() fails (CapacityExceeded, counted) and the
//   I/O side drops the frame. Slots announced but not yet polled may be reused when the ring is
//   full of newer images; their handles then poll as stale (counted), never as wrong pixels.
// Limits: slots <= kMaxSlots; images up to max_width x max_height x max_channels (1 or 3).
// Per frame (flight thread):
//   while (ring.poll(h)) { stereo/map use it (pin/unpin); index.add_view(h); }
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/framework/SpscQueue.hpp"
#include "components/interfaces/Image.hpp"
#include "components/interfaces/Pose.hpp"

namespace slipnav {

struct ImageMeta {
  std::int64_t stamp_ns = 0;
  Pose3 rover_pose;   // world <- rover at the exposure
  Pose3 camera_pose;  // world <- camera (OpenCV camera frame: x right, y down, z forward)
  PinholeCamera camera;  // intrinsics of this (rectified) image
  std::uint32_t camera_id = 0;  // e.g. 0 left, 1 right
};

struct ImageRingConfig {
  std::uint16_t slots = 16;
  std::int32_t max_width = 640;
  std::int32_t max_height = 480;
  std::int32_t max_channels = 3;
};

// What the writer fills.
struct ImageWriteSlot {
  std::uint16_t slot = ImageHandle::kNoSlot;
  ImageU8 image;  // max_width x max_height x max_channels, stride = max_width * max_channels
};

// What a reader gets while the slot is pinned.
struct ImageView {
  ImageHandle handle;
  ConstImageU8 image;
  const ImageMeta* meta = nullptr;
};

namespace image_ring_event {
constexpr std::uint8_t kStaleLookup = 0x01;   // args: slot, generation asked, generation held
constexpr std::uint8_t kRingBusy = 0x02;      // args: acquire failures so far
constexpr std::uint8_t kBadImage = 0x03;      // args: width, height, channels
constexpr std::uint8_t kPairRejected = 0x04;  // args: stamp_ns, status (a stereo pair the ring refused)
}  // namespace image_ring_event

class ImageRing final : public Component {
 public:
  static constexpr std::uint16_t kMaxSlots = 64;
  static constexpr std::size_t kQueueDepth = 64;

  explicit ImageRing(const ImageRingConfig& config = ImageRingConfig{}) : Component("image_ring"), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;
  const ImageRingConfig& config() const { return config_; }

  // ---- I/O (producer) side: one thread ----
  Status acquire(ImageWriteSlot& out);
  // width/height/channels of what was written (within the maxima). Announces the handle; if the
  // announcement queue is full the image is still in the ring but the flight side is not told
  // (counted as announce_drops, returns CapacityExceeded). *published receives the handle.
  Status publish(const ImageWriteSlot& slot, const ImageMeta& meta, std::int32_t width, std::int32_t height,
                 std::int32_t channels, ImageHandle* published = nullptr);
  void abandon(const ImageWriteSlot& slot);
  // Convenience for a single-threaded producer: acquire, copy src (rows), publish.
  Status write(const ConstImageU8& src, const ImageMeta& meta, ImageHandle* published = nullptr);

  // ---- flight (consumer) side ----
  // Next announced handle (oldest first); false when none. Handles already overwritten are
  // skipped and counted as stale. When announcements were dropped (queue full), poll() falls back
  // to scanning the slots for published images newer than the last one it handed out, so no image
  // still in the ring is missed (counted in images_rescued()). Each image is handed out once.
  bool poll(ImageHandle& out);
  // Pins the slot for reading (fails with Stale if the handle was overwritten, InvalidArgument on
  // a malformed handle, Timeout if the slot is being written right now: try later).
  Status pin(const ImageHandle& handle, ImageView& out);
  void unpin(const ImageHandle& handle);
  // True while the slot still holds this handle's image (no pin; the answer may change at once
  // on the producer side, so pin before reading pixels).
  bool current(const ImageHandle& handle) const;
  // Copy of the metadata (pins briefly).
  Status meta(const ImageHandle& handle, ImageMeta& out);

  std::uint16_t slots() const { return slot_count_; }
  std::uint32_t pin_count(std::uint16_t slot) const;

  // Counters (the I/O side's are atomic).
  std::uint64_t images_published() const { return published_.load(std::memory_order_relaxed); }
  std::uint64_t acquire_failures() const { return acquire_failures_.load(std::memory_order_relaxed); }
  std::uint64_t announce_drops() const { return queue_.dropped(); }
  std::uint64_t bad_images() const { return bad_images_.load(std::memory_order_relaxed); }
  std::uint64_t images_polled() const { return polled_; }
  std::uint64_t stale_lookups() const { return stale_; }
  // Images handed out by poll()'s rescue scan because their announcement was dropped.
  std::uint64_t images_rescued() const { return rescued_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  static constexpr std::uint32_t kWriting = 0x80000000u;
  struct Slot {
    std::atomic<std::uint32_t> state{0};       // kWriting | pin count
    std::atomic<std::uint32_t> generation{0};  // changes only while kWriting is held
    std::atomic<bool> published{false};
    std::atomic<std::uint64_t> sequence{0};    // publish order, 0 = never published
    ImageMeta meta;
    ImageU8 image;
  };
  bool try_pin(Slot& s);

  ImageRingConfig config_;
  std::uint16_t slot_count_ = 0;
  Slot* slots_ = nullptr;
  std::uint8_t* pixels_ = nullptr;
  SpscQueue<ImageHandle, kQueueDepth> queue_;
  std::atomic<std::uint64_t> next_sequence_{0};
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> acquire_failures_{0};
  std::atomic<std::uint64_t> bad_images_{0};
  std::uint64_t polled_ = 0;
  std::uint64_t stale_ = 0;
  std::uint64_t last_seen_sequence_ = 0;  // newest publish sequence handed out by poll()
  std::uint64_t drops_rescued_ = 0;       // announce drops already covered by a rescue scan
  std::uint64_t rescued_ = 0;
  std::uint64_t reported_failures_ = 0;
  ChannelId ch_published_ = kInvalidChannel, ch_stale_ = kInvalidChannel, ch_busy_ = kInvalidChannel;
};

// RAII pin for flight code: pins on construction, unpins on destruction.
class ScopedImagePin {
 public:
  ScopedImagePin(ImageRing& ring, const ImageHandle& h) : ring_(ring), status_(ring.pin(h, view_)) {}
  ~ScopedImagePin() {
    if (ok(status_)) ring_.unpin(view_.handle);
  }
  ScopedImagePin(const ScopedImagePin&) = delete;
  ScopedImagePin& operator=(const ScopedImagePin&) = delete;
  Status status() const { return status_; }
  const ImageView& view() const { return view_; }

 private:
  ImageRing& ring_;
  ImageView view_;
  Status status_;
};

}  // namespace slipnav
