#pragma once
// The camera source of `slipnav run` with camera.source aravis: the platform's AravisStereoCamera
// (two GigE Vision cameras, platform/camera) feeding the flight side's StereoHandoff, each pair
// also recorded in the stream format (images.csv + PNGs) on the camera thread when recording.
// Poses come from the flight side (visual odometry), not from this source.
#include <memory>
#include <string>

#include "platform/camera/StereoCameraStatus.hpp"
#include "platform/os/Clock.hpp"
#include "sim_io/config/RoverConfig.hpp"
#include "sim_io/run/CameraSource.hpp"
#include "sim_io/stream/StreamIo.hpp"

namespace slipnav::run {

class AravisRunCamera final : public CameraSource {
 public:
  // nullptr when this build has no Aravis (cross builds): the caller refuses camera.source aravis.
  static std::unique_ptr<AravisRunCamera> make(Clock& clock, StereoHandoff& handoff);
  ~AravisRunCamera() override;

  // Init: opens both cameras (refusals name the key); `note` says which camera is waited for.
  bool open(const config::CameraConfig& camera, std::string& why, std::string& note);
  void set_recorder(stream::StreamRecorder* recorder);
  const char* name() const override { return "aravis"; }
  bool start(std::string& why) override;
  void stop() override;
  const CameraStats& stats() const override;
  const camera::StereoStatus& status() const;

  struct Impl;

 private:
  explicit AravisRunCamera(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slipnav::run
