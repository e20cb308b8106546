#pragma once
// AravisStereoCamera: two GigE Vision cameras (left, right) through Aravis (GenICam), paired by
// timestamp and handed to a StereoFrameSink (the flight side's StereoHandoff).
//
// Threads: one per camera (open, configure, acquire, convert), started by start() and joined by
// stop(); Aravis adds its own stream-receive and heartbeat threads. Every Aravis/GLib call and
// allocation happens on these threads (or in open(), before the flight loop): the flight thread
// only takes finished pairs from the sink.
// Memory: open() takes each camera's stream buffers (stream_buffers frames of the payload size)
// and its converted-frame ring (StereoPairer::kSideSlots images of the calibrated size) once; a
// reconnection reuses them (Aravis allocates only its small buffer descriptors, on the camera
// thread).
// Camera setup, at open() and on every reconnection: acquisition mode Continuous, PixelFormat,
// Width/Height (the calibration's size; offsets as the camera has them), AcquisitionFrameRate.
// open() refuses, naming the rover.yaml key, a camera that is found but cannot deliver that
// (format, size, rate, padded lines); a camera not found at open() is waited for (a note).
// Timestamps: the camera's hardware stamp mapped onto the run clock (CameraClockMap); frames
// without one are stamped at arrival.
// Faults: a camera that loses control (GVCP heartbeat) or sends no frame at all for lost_after_ns
// is torn down and reopened every reconnect_period_ns; incomplete frames (lost packets beyond
// resends), wrong-format frames and stamps that do not rise are dropped and counted; one side
// alone never produces a pair (StereoPairer). Counters: StereoStatus.
// Limits: Mono8, BayerRG8, RGB8 (PixelConvert.hpp); packed lines; one stream channel per camera.
#include <cstdint>
#include <memory>
#include <string>

#include "platform/camera/PixelConvert.hpp"
#include "platform/camera/StereoCameraStatus.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav::camera {

struct AravisStereoConfig {
  std::string left_id;  // Aravis device id ("Aravis-Fake-GV01"), serial or IP address
  std::string right_id;
  PixelFormat format = PixelFormat::Mono8;
  std::int32_t width = 0;  // the calibration's image size
  std::int32_t height = 0;
  std::int32_t channels = 1;  // the pipeline's image: 1 grey, 3 BGR
  double frame_rate_hz = 10.0;
  std::int64_t pair_tolerance_ns = 5000000;
  std::int32_t stream_buffers = 8;  // per camera
  std::int64_t lost_after_ns = 0;   // 0: max(1 s, 5 frame periods)
  std::int64_t reconnect_period_ns = 250000000;
  std::int64_t open_timeout_ms = 1000;  // at open(): how long a camera is looked for
};

class AravisStereoCamera {
 public:
  AravisStereoCamera(Clock& clock, StereoFrameSink& sink);
  ~AravisStereoCamera();
  AravisStereoCamera(const AravisStereoCamera&) = delete;
  AravisStereoCamera& operator=(const AravisStereoCamera&) = delete;

  // Init (may allocate): checks the configuration, takes the buffers, and tries each camera once.
  // false: `why` starts with "key '<rover.yaml key>'". A camera not found leaves a line in `note`.
  bool open(const AravisStereoConfig& config, std::string& why, std::string& note);
  bool start(std::string& why);
  void stop();  // idempotent: acquisition stopped, control released, threads joined

  const StereoStatus& status() const;
  const AravisStereoConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Aravis' discovery on every interface: "id (address)" per camera, one per line (ground tools, tests).
std::string list_aravis_cameras();

}  // namespace slipnav::camera
