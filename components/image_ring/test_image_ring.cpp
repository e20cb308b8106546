// ImageRing: publish/poll/pin, generations and stale handles, the oldest-unpinned reuse policy,
// bad input, and an I/O-thread producer against the flight-thread consumer (no torn reads).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "components/image_ring/ImageRing.hpp"
#include "components/map/test/TestHarness.hpp"

namespace slipnav {
namespace {

struct RingFixture {
  explicit RingFixture(std::uint16_t slots, std::int32_t w = 64, std::int32_t h = 48, std::int32_t c = 3)
      : ring(make(slots, w, h, c)) {
    EXPECT_EQ(harness.init(ring), Status::Ok);
    harness.seal();
  }
  static ImageRingConfig make(std::uint16_t slots, std::int32_t w, std::int32_t h, std::int32_t c) {
    ImageRingConfig cfg;
    cfg.slots = slots;
    cfg.max_width = w;
    cfg.max_height = h;
    cfg.max_channels = c;
    return cfg;
  }
  // Writes a w x h grey image filled with `value`; returns its handle.
  ImageHandle put(std::uint8_t value, std::int32_t w = 32, std::int32_t h = 24) {
    std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h, value);
    ImageMeta meta;
    meta.stamp_ns = value * 1000;
    meta.camera.fx = value;
    ImageHandle out;
    EXPECT_EQ(ring.write(ConstImageU8(px.data(), w, h, w, 1), meta, &out), Status::Ok);
    return out;
  }
  testing_support::InitHarness harness{1 << 22};
  ImageRing ring;
};

TEST(ImageRing, PublishPollPinReadsTheImageAndItsMetadata) {
  RingFixture f(4);
  const ImageHandle h = f.put(7);
  ASSERT_TRUE(h.valid());
  ImageHandle polled;
  ASSERT_TRUE(f.ring.poll(polled));
  EXPECT_EQ(polled, h);
  EXPECT_FALSE(f.ring.poll(polled));
  ImageView v;
  ASSERT_EQ(f.ring.pin(h, v), Status::Ok);
  EXPECT_EQ(v.image.width, 32);
  EXPECT_EQ(v.image.height, 24);
  EXPECT_EQ(v.image.channels, 1);
  EXPECT_EQ(v.image.row(23)[31], 7);
  EXPECT_EQ(v.meta->stamp_ns, 7000);
  EXPECT_EQ(f.ring.pin_count(h.slot), 1u);
  f.ring.unpin(h);
  EXPECT_EQ(f.ring.pin_count(h.slot), 0u);
  ImageMeta m;
  EXPECT_EQ(f.ring.meta(h, m), Status::Ok);
  EXPECT_DOUBLE_EQ(m.camera.fx, 7.0);
  EXPECT_EQ(f.ring.images_published(), 1u);
}

TEST(ImageRing, OverwrittenSlotMakesTheOldHandleStale) {
  RingFixture f(4);
  ImageHandle first = f.put(1);
  for (std::uint8_t v = 2; v <= 4; ++v) (void)f.put(v);
  EXPECT_TRUE(f.ring.current(first));
  const ImageHandle fifth = f.put(5);  // oldest slot (first's) reused
  EXPECT_EQ(fifth.slot, first.slot);
  EXPECT_NE(fifth.generation, first.generation);
  EXPECT_FALSE(f.ring.current(first));
  ImageView v;
  const std::uint64_t stale0 = f.ring.stale_lookups();
  EXPECT_EQ(f.ring.pin(first, v), Status::Stale);
  EXPECT_EQ(f.ring.stale_lookups(), stale0 + 1);
  EXPECT_EQ(v.meta, nullptr);
  ASSERT_EQ(f.ring.pin(fifth, v), Status::Ok);
  EXPECT_EQ(v.image.row(0)[0], 5);
  f.ring.unpin(fifth);
  // Polling: the first announcement is stale now and skipped (counted), the rest come in order.
  ImageHandle h;
  std::vector<std::uint32_t> stamps;
  while (f.ring.poll(h)) {
    ImageMeta m;
    ASSERT_EQ(f.ring.meta(h, m), Status::Ok);
    stamps.push_back(static_cast<std::uint32_t>(m.stamp_ns / 1000));
  }
  EXPECT_EQ(stamps, (std::vector<std::uint32_t>{2, 3, 4, 5}));
  EXPECT_EQ(f.ring.images_polled(), 5u);
  // Malformed handles.
  EXPECT_EQ(f.ring.pin(ImageHandle{}, v), Status::InvalidArgument);
  ImageHandle bogus;
  bogus.slot = 99;
  bogus.generation = 1;
  EXPECT_EQ(f.ring.pin(bogus, v), Status::InvalidArgument);
}

TEST(ImageRing, PinnedSlotIsNeverReusedAndAFullyPinnedRingRefusesWrites) {
  RingFixture f(3);
  const ImageHandle a = f.put(10);
  const ImageHandle b = f.put(11);
  const ImageHandle c = f.put(12);
  ImageView va;
  ASSERT_EQ(f.ring.pin(a, va), Status::Ok);  // the oldest is being read this cycle
  const ImageHandle d = f.put(13);
  EXPECT_NE(d.slot, a.slot);  // took the oldest UNPINNED slot (b's)
  EXPECT_EQ(d.slot, b.slot);
  EXPECT_TRUE(f.ring.current(a));
  EXPECT_EQ(va.image.row(5)[5], 10);  // pixels unchanged under the reader
  ImageView vc, vd;
  ASSERT_EQ(f.ring.pin(c, vc), Status::Ok);
  ASSERT_EQ(f.ring.pin(d, vd), Status::Ok);
  std::vector<std::uint8_t> px(32 * 24, 99);
  EXPECT_EQ(f.ring.write(ConstImageU8(px.data(), 32, 24, 32, 1), ImageMeta{}), Status::CapacityExceeded);
  EXPECT_EQ(f.ring.acquire_failures(), 1u);
  f.ring.unpin(c);
  const ImageHandle e = f.put(14);
  EXPECT_EQ(e.slot, c.slot);
  f.ring.unpin(a);
  f.ring.unpin(d);
  // The busy refusal is reported as an event from the flight side's step.
  WorkBudget budget(0);
  CycleContext ctx;
  ctx.budget = &budget;
  const std::uint64_t ev0 = f.harness.events.emitted();
  f.ring.step(ctx);
  EXPECT_EQ(f.harness.events.emitted(), ev0 + 1);
}

TEST(ImageRing, BadImagesAndAbandonedSlotsAreRefusedAndCounted) {
  RingFixture f(2, 16, 16, 1);
  std::vector<std::uint8_t> big(32 * 32 * 3, 1);
  EXPECT_EQ(f.ring.write(ConstImageU8(big.data(), 32, 32, 96, 3), ImageMeta{}), Status::BadData);
  EXPECT_EQ(f.ring.write(ConstImageU8(nullptr, 8, 8, 8, 1), ImageMeta{}), Status::BadData);
  EXPECT_EQ(f.ring.bad_images(), 2u);
  const ImageHandle h = f.put(3, 16, 16);
  ImageWriteSlot w;
  ASSERT_EQ(f.ring.acquire(w), Status::Ok);
  EXPECT_EQ(f.ring.publish(w, ImageMeta{}, 17, 16, 1), Status::BadData);  // wider than max: abandoned
  EXPECT_EQ(f.ring.publish(w, ImageMeta{}, 16, 16, 1), Status::InvalidArgument);  // not held any more
  ASSERT_EQ(f.ring.acquire(w), Status::Ok);
  if (w.slot == h.slot) {
    EXPECT_FALSE(f.ring.current(h));
  }
  f.ring.abandon(w);
  ImageView v;
  if (w.slot == h.slot) {
    EXPECT_EQ(f.ring.pin(h, v), Status::Stale);  // abandoned rewrite still invalidates the old image
  }
  testing_support::InitHarness hh(1 << 16);
  ImageRing tiny(RingFixture::make(1, 8, 8, 1));
  EXPECT_EQ(hh.init(tiny), Status::InvalidArgument);
  ImageRing huge(RingFixture::make(4, 640, 480, 3));
  EXPECT_EQ(hh.init(huge), Status::CapacityExceeded);
}

TEST(ImageRing, DroppedAnnouncementsAreRescuedFromTheSlotsInOrderOnce) {
  RingFixture f(4);
  // 70 images without polling: 64 announcements queued (all but the last 4 images are stale by
  // then), the last 6 announcements dropped.
  std::vector<std::uint8_t> px(32 * 24, 0);
  Status last = Status::Ok;
  for (int i = 1; i <= 70; ++i) {
    ImageMeta m;
    m.stamp_ns = i;
    px[0] = static_cast<std::uint8_t>(i);
    last = f.ring.write(ConstImageU8(px.data(), 32, 24, 32, 1), m);
  }
  EXPECT_EQ(last, Status::CapacityExceeded);  // the announcement of image 70 was dropped
  EXPECT_EQ(f.ring.announce_drops(), 6u);
  std::vector<std::int64_t> stamps;
  ImageHandle h;
  while (f.ring.poll(h)) {
    ImageMeta m;
    ASSERT_EQ(f.ring.meta(h, m), Status::Ok);
    stamps.push_back(m.stamp_ns);
  }
  EXPECT_EQ(stamps, (std::vector<std::int64_t>{67, 68, 69, 70}));  // the 4 images still held
  EXPECT_EQ(f.ring.images_rescued(), 4u);
  EXPECT_EQ(f.ring.stale_lookups(), 64u);
  EXPECT_FALSE(f.ring.poll(h));  // nothing is handed out twice
  // Normal operation resumes through the queue.
  const ImageHandle next = f.put(9);
  ASSERT_TRUE(f.ring.poll(h));
  EXPECT_EQ(h, next);
  EXPECT_FALSE(f.ring.poll(h));
}

TEST(ImageRing, IoThreadProducerNeverTearsWhatTheFlightThreadReads) {
  RingFixture f(4, 64, 48, 1);
  constexpr int kImages = 3000;
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> seen{0};
  std::thread producer([&] {
    for (int i = 1; i <= kImages; ++i) {
      // Pace: stay at most two images ahead of the reader so that most are read, while the
      // writer still fills other slots concurrently with the reads.
      while (f.ring.images_published() > seen.load() + 2) std::this_thread::yield();
      ImageWriteSlot w;
      if (!ok(f.ring.acquire(w))) continue;  // ring busy: drop (counted)
      const std::uint8_t v = static_cast<std::uint8_t>(i & 0xFF);
      for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 64; ++x) w.image.row(y)[x] = v;
      }
      ImageMeta m;
      m.stamp_ns = i;
      (void)f.ring.publish(w, m, 64, 48, 1);
    }
    done.store(true);
  });
  std::uint64_t read = 0, torn = 0;
  ImageHandle h;
  for (;;) {
    const bool finished = done.load();
    seen.store(f.ring.images_polled());
    if (!f.ring.poll(h)) {
      if (finished) break;
      std::this_thread::yield();
      continue;
    }
    ImageView v;
    if (!ok(f.ring.pin(h, v))) continue;  // overwritten before we got to it: fine, counted
    const std::uint8_t expect = static_cast<std::uint8_t>(v.meta->stamp_ns & 0xFF);
    for (int y = 0; y < 48; y += 7) {
      for (int x = 0; x < 64; x += 5) torn += v.image.row(y)[x] != expect;
    }
    ++read;
    f.ring.unpin(h);
  }
  producer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_GT(read, 0u);
  EXPECT_EQ(f.ring.images_published() + f.ring.acquire_failures(), static_cast<std::uint64_t>(kImages));
}

}  // namespace
}  // namespace slipnav
