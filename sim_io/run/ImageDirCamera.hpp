#pragma once
// ImageDirCamera: the camera source of `slipnav run` with camera.source image_dir. It plays a
// recorded stream directory (images.csv + PNGs, and pose.txt standing in for visual odometry) on
// the run's clock, so the onboard program can be flown end to end against hardware-in-the-loop CAN
// (canplayer playing the same stream's can.log into the bus).
//
// Time: stream time s maps to run time s + offset. With sync first_can_frame the offset is fixed
// when the first CAN frame reaches the flight thread (AnchoringCanBus records its receive stamp and
// ID; the offset aligns it with the first frame of that ID in the stream's can.log), so images,
// poses and CAN keep the stream's relative timing to within the bus latency. With sync none the
// stream's first image is mapped to the moment start() is called.
// Order: a pose and an image at the same stamp are published pose first; an image's pose must have
// arrived when the image does (the flight side refuses pairs without a pose, as in replay).
// Thread: one, started by start(); PNG decoding and recording (StreamRecorder, optional) run here.
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "components/flight/PoseSource.hpp"
#include "platform/can/CanBus.hpp"
#include "platform/os/Clock.hpp"
#include "sim_io/run/CameraSource.hpp"
#include "sim_io/stream/StreamFormat.hpp"
#include "sim_io/stream/StreamIo.hpp"

namespace slipnav::run {

// The first CAN frame's receive stamp (run clock) and identifier, written once by the flight thread.
struct CanAnchor {
  std::atomic<std::uint32_t> id{0};
  std::atomic<std::int64_t> stamp_ns{-1};  // < 0 until the first frame arrived
};

// Wraps a CanBus; records the first frame received into a CanAnchor. Otherwise transparent.
class AnchoringCanBus final : public CanBus {
 public:
  AnchoringCanBus(CanBus& inner, CanAnchor& anchor) : inner_(inner), anchor_(anchor) {}
  Status send(const CanFrame& frame) override { return inner_.send(frame); }
  Status receive(CanFrame& out, std::int64_t deadline_ns) override;
  Status set_filters(const CanFilter* filters, std::size_t count) override { return inner_.set_filters(filters, count); }
  CanBusState state() const override { return inner_.state(); }
  const CanBusStats& stats() const override { return inner_.stats(); }
  bool poll_event(CanBusEvent& out) override { return inner_.poll_event(out); }

 private:
  CanBus& inner_;
  CanAnchor& anchor_;
  bool anchored_ = false;
};

// Records a published pair (camera thread), counted in stats (pairs_recorded / record_errors).
void record_pair(stream::StreamRecorder& recorder, std::int64_t stamp_ns, const ImageU8& left, const ImageU8& right,
                 CameraStats& stats);

class ImageDirCamera final : public CameraSource {
 public:
  enum class Sync : std::uint8_t { FirstCanFrame, None };

  ImageDirCamera(Clock& clock, StereoHandoff& handoff, PoseSource& poses, const CanAnchor& anchor)
      : clock_(clock), handoff_(handoff), pose_sink_(poses), anchor_(anchor) {}
  ~ImageDirCamera() override { stop(); }

  // Init: reads images.csv, pose.txt and (for sync first_can_frame) can.log of stream_dir. Refuses
  // a directory without images, with a reason naming the file and line.
  bool open(const std::string& stream_dir, Sync sync, std::string& why);
  // Optional: pairs and poses published are also written to this recorder (camera thread only).
  void set_recorder(stream::StreamRecorder* recorder) { recorder_ = recorder; }
  // false (pose.source vo / wheel): pose.txt is not played; the flight side makes its own poses.
  void set_publish_poses(bool on) { publish_poses_ = on; }
  const Pose3* first_pose() const { return poses_.empty() ? nullptr : &poses_.front(); }

  const char* name() const override { return "image_dir"; }
  bool start(std::string& why) override;
  void stop() override;
  const CameraStats& stats() const override { return stats_; }
  std::size_t images_in_stream() const { return images_.size(); }
  std::size_t poses_in_stream() const { return poses_.size(); }
  // Run time minus stream time (valid once anchored); -1 before.
  std::int64_t offset_ns() const { return anchored_ ? offset_ns_.load() : -1; }
  bool anchored() const { return anchored_.load(); }

 private:
  void run();
  bool wait_until(std::int64_t t_ns);  // false when stopped first
  bool anchor_offset();

  Clock& clock_;
  StereoHandoff& handoff_;
  PoseSource& pose_sink_;
  bool publish_poses_ = true;
  const CanAnchor& anchor_;
  stream::StreamRecorder* recorder_ = nullptr;
  std::string dir_;
  Sync sync_ = Sync::FirstCanFrame;
  std::vector<stream::ImageEntry> images_;
  std::vector<Pose3> poses_;
  struct LogFrame {
    std::uint32_t id;
    std::int64_t stamp_ns;
  };
  std::vector<LogFrame> can_head_;  // the first frames of can.log, to align with the anchor
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> anchored_{false};
  std::atomic<std::int64_t> offset_ns_{0};
  CameraStats stats_;
};

}  // namespace slipnav::run
