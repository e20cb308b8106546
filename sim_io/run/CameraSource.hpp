#pragma once
// The camera side of the onboard run: a CameraSource runs its own thread and hands stereo pairs to
// the flight thread through a StereoHandoff (fixed slots taken at init, two SPSC queues: no heap,
// no locks). The flight thread takes ready pairs once a master tick (FlightSystem::on_stereo_pair
// copies them into the ImageRing) and gives the slots back.
//
// Sources in this build: ImageDirCamera (a recorded stream's images and poses, played on the run's
// clock) and AravisRunCamera (two GigE Vision cameras through Aravis: platform/camera/
// AravisStereoCamera feeds the handoff through a StereoFrameSink). Another camera plugs in as a
// CameraSource the same way: its thread captures a synchronised pair
// (e.g. V4L2 mmap buffers or a vendor SDK callback), converts it into handoff.acquire()'d slot
// buffers of the calibrated size, stamps it on the run's clock (CLOCK_MONOTONIC) at exposure and
// publishes it; poses come from the VO component through FlightSystem::poses().
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "components/framework/SpscQueue.hpp"
#include "components/interfaces/Image.hpp"

namespace slipnav::run {

class StereoHandoff {
 public:
  static constexpr std::size_t kSlots = 4;

  // Init: allocates kSlots left+right buffers of width × height × channels.
  bool init(std::int32_t width, std::int32_t height, std::int32_t channels);

  // Camera side (one thread). acquire(): a free slot, or -1 when the flight side holds all of them
  // (the caller drops the pair and counts it).
  int acquire();
  ImageU8 left(int slot);
  ImageU8 right(int slot);
  bool publish(int slot, std::int64_t stamp_ns);

  // Flight side (one thread). take(): the oldest published pair; release() gives the slot back.
  bool take(int& slot, std::int64_t& stamp_ns);
  ConstImageU8 left_view(int slot) const;
  ConstImageU8 right_view(int slot) const;
  void release(int slot);

  std::int32_t width() const { return width_; }
  std::int32_t height() const { return height_; }
  std::int32_t channels() const { return channels_; }

 private:
  struct Ready {
    std::int32_t slot = -1;
    std::int64_t stamp_ns = 0;
  };
  std::int32_t width_ = 0, height_ = 0, channels_ = 0;
  std::vector<std::uint8_t> buffers_;  // 2 * kSlots planes, taken once at init
  SpscQueue<std::int32_t, kSlots> free_;
  SpscQueue<Ready, kSlots> ready_;
  std::size_t plane_bytes_ = 0;
};

struct CameraStats {
  std::atomic<std::uint64_t> pairs_published{0};
  std::atomic<std::uint64_t> pairs_dropped{0};      // no free slot (the flight side fell behind)
  std::atomic<std::uint64_t> decode_errors{0};      // unreadable / wrong-size image files
  std::atomic<std::uint64_t> poses_published{0};
  std::atomic<std::uint64_t> poses_dropped{0};      // the pose queue stayed full
  std::atomic<std::uint64_t> pairs_recorded{0};
  std::atomic<std::uint64_t> record_errors{0};
  std::atomic<bool> finished{false};                // the source has nothing more to give
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual const char* name() const = 0;
  // Starts the capture thread (after init, before the flight loop).
  virtual bool start(std::string& why) = 0;
  // Stops and joins the thread; pairs already published stay in the handoff. Idempotent.
  virtual void stop() = 0;
  virtual const CameraStats& stats() const = 0;
};

}  // namespace slipnav::run
