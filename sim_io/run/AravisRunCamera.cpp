#include "sim_io/run/AravisRunCamera.hpp"

#include "sim_io/run/ImageDirCamera.hpp"

#ifdef SLIPNAV_HAVE_ARAVIS
#include "platform/camera/AravisStereoCamera.hpp"
#endif

namespace slipnav::run {

#ifdef SLIPNAV_HAVE_ARAVIS

namespace {

// The handoff as the camera source's sink; each published pair is also recorded (camera thread).
class HandoffSink final : public camera::StereoFrameSink {
 public:
  HandoffSink(StereoHandoff& handoff, CameraStats& stats) : handoff_(handoff), stats_(stats) {}
  void set_recorder(stream::StreamRecorder* r) { recorder_ = r; }
  int acquire() override { return handoff_.acquire(); }
  camera::FramePlane left(int slot) override { return plane(handoff_.left(slot)); }
  camera::FramePlane right(int slot) override { return plane(handoff_.right(slot)); }
  bool publish(int slot, std::int64_t stamp_ns) override {
    if (!handoff_.publish(slot, stamp_ns)) return false;
    stats_.pairs_published.fetch_add(1);
    // The slot stays readable here: only this (serialised) sink acquires slots again.
    if (recorder_ != nullptr) record_pair(*recorder_, stamp_ns, handoff_.left(slot), handoff_.right(slot), stats_);
    return true;
  }

 private:
  static camera::FramePlane plane(const ImageU8& im) {
    camera::FramePlane p;
    p.data = im.data;
    p.width = im.width;
    p.height = im.height;
    p.channels = im.channels;
    return p;
  }
  StereoHandoff& handoff_;
  CameraStats& stats_;
  stream::StreamRecorder* recorder_ = nullptr;
};

}  // namespace

struct AravisRunCamera::Impl {
  Impl(Clock& clock, StereoHandoff& h) : handoff(h), sink(h, stats), source(clock, sink) {}
  StereoHandoff& handoff;
  CameraStats stats;
  HandoffSink sink;
  camera::AravisStereoCamera source;
};

std::unique_ptr<AravisRunCamera> AravisRunCamera::make(Clock& clock, StereoHandoff& handoff) {
  return std::unique_ptr<AravisRunCamera>(new AravisRunCamera(std::make_unique<Impl>(clock, handoff)));
}

bool AravisRunCamera::open(const config::CameraConfig& c, std::string& why, std::string& note) {
  camera::AravisStereoConfig ac;
  ac.left_id = c.left_id;
  ac.right_id = c.right_id;
  ac.format = camera::pixel_format_from_name(c.pixel_format.c_str());
  ac.width = impl_->handoff.width();
  ac.height = impl_->handoff.height();
  ac.channels = impl_->handoff.channels();
  ac.frame_rate_hz = c.frame_rate_hz;
  ac.pair_tolerance_ns = static_cast<std::int64_t>(c.pair_tolerance_ms * 1e6);
  return impl_->source.open(ac, why, note);
}

void AravisRunCamera::set_recorder(stream::StreamRecorder* recorder) { impl_->sink.set_recorder(recorder); }
bool AravisRunCamera::start(std::string& why) { return impl_->source.start(why); }
void AravisRunCamera::stop() { impl_->source.stop(); }
const CameraStats& AravisRunCamera::stats() const { return impl_->stats; }
const camera::StereoStatus& AravisRunCamera::status() const { return impl_->source.status(); }

#else  // no Aravis in this build

struct AravisRunCamera::Impl {};
std::unique_ptr<AravisRunCamera> AravisRunCamera::make(Clock&, StereoHandoff&) { return nullptr; }
bool AravisRunCamera::open(const config::CameraConfig&, std::string& why, std::string&) {
  why = "no Aravis";
  return false;
}
void AravisRunCamera::set_recorder(stream::StreamRecorder*) {}
bool AravisRunCamera::start(std::string& why) {
  why = "no Aravis";
  return false;
}
void AravisRunCamera::stop() {}
const CameraStats& AravisRunCamera::stats() const {
  static const CameraStats none;
  return none;
}
const camera::StereoStatus& AravisRunCamera::status() const {
  static const camera::StereoStatus none;
  return none;
}

#endif

AravisRunCamera::AravisRunCamera(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
AravisRunCamera::~AravisRunCamera() { stop(); }

}  // namespace slipnav::run
