#include "platform/camera/AravisStereoCamera.hpp"

#include <arv.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include "platform/camera/CameraClockMap.hpp"
#include "platform/camera/StereoPairer.hpp"

namespace slipnav::camera {

namespace {

constexpr const char* kSideName[2] = {"left", "right"};
constexpr const char* kIdKey[2] = {"camera.left_id", "camera.right_id"};
constexpr std::uint64_t kPopTimeoutUs = 50000;  // stop() is seen within 50 ms

std::string take_error(GError*& err) {
  std::string m = err != nullptr && err->message != nullptr ? err->message : "unknown error";
  g_clear_error(&err);
  return m;
}

// One camera: its Aravis objects (camera thread only), fixed memory, clock map and counters.
struct Camera {
  int index = 0;
  std::string id;
  ArvCamera* cam = nullptr;
  ArvStream* stream = nullptr;
  gulong lost_handler = 0;
  std::atomic<bool> control_lost{false};
  std::vector<std::uint8_t> pool;  // stream buffers: stream_buffers x payload, taken at open()
  std::size_t payload = 0;
  std::vector<std::uint8_t> ring;  // converted frames: kSideSlots x plane
  std::size_t plane = 0;
  CameraClockMap clock;
  std::uint64_t resent_before = 0, missing_before = 0, underruns_before = 0;  // earlier streams
  std::uint64_t resent_now = 0, missing_now = 0, underruns_now = 0;
  std::thread thread;
};

void on_control_lost(ArvGvDevice* device, gpointer user) {
  (void)device;
  static_cast<Camera*>(user)->control_lost.store(true);
}

}  // namespace

struct AravisStereoCamera::Impl {
  Impl(Clock& c, StereoFrameSink& s) : clock(c), sink(s) {}
  Clock& clock;
  StereoFrameSink& sink;
  AravisStereoConfig cfg;
  StereoStatus status;
  Camera side[2];
  std::mutex pair_mutex;  // serialises the pairer and the sink (camera threads only)
  StereoPairer pairer;
  std::atomic<bool> stop{false};
  bool opened = false;

  // Opens and configures one camera; on failure says why, naming the key, and leaves nothing open.
  // found: false when the camera is not there at all (as opposed to refusing the setup).
  bool connect(Camera& c, std::string& why, bool& found);
  void disconnect(Camera& c);
  void run(Camera& c);
  void on_buffer(Camera& c, ArvBuffer* buffer);
  void update_stream_stats(Camera& c);
  void set_state(Camera& c, LinkState s) { status.side[c.index].state.store(static_cast<std::uint8_t>(s)); }
  bool sleep_ns(std::int64_t ns);
};

bool AravisStereoCamera::Impl::connect(Camera& c, std::string& why, bool& found) {
  GError* err = nullptr;
  found = false;
  c.cam = arv_camera_new(c.id.c_str(), &err);
  if (c.cam == nullptr) {
    why = std::string("key '") + kIdKey[c.index] + "': no camera '" + c.id + "' (" + take_error(err) + ")";
    return false;
  }
  found = true;
  auto fail = [&](const std::string& key, const std::string& m) {
    why = "key '" + key + "': " + kSideName[c.index] + " camera '" + c.id + "': " + m;
    disconnect(c);
    return false;
  };
  if (!arv_camera_is_gv_device(c.cam)) return fail(kIdKey[c.index], "not a GigE Vision camera");
  arv_camera_set_acquisition_mode(c.cam, ARV_ACQUISITION_MODE_CONTINUOUS, &err);
  if (err != nullptr) return fail(kIdKey[c.index], "AcquisitionMode Continuous: " + take_error(err));
  const std::uint32_t pfnc = pixel_format_pfnc(cfg.format);
  arv_camera_set_pixel_format(c.cam, pfnc, &err);
  if (err != nullptr)
    return fail("camera.pixel_format", std::string(pixel_format_name(cfg.format)) + ": " + take_error(err));
  const ArvPixelFormat got_format = arv_camera_get_pixel_format(c.cam, &err);
  if (err != nullptr || got_format != pfnc) {
    g_clear_error(&err);
    return fail("camera.pixel_format", std::string("the camera does not deliver ") + pixel_format_name(cfg.format));
  }
  const std::string size = std::to_string(cfg.width) + "x" + std::to_string(cfg.height);
  gint wmin = 0, wmax = 0, hmin = 0, hmax = 0;
  arv_camera_get_width_bounds(c.cam, &wmin, &wmax, &err);
  if (err == nullptr) arv_camera_get_height_bounds(c.cam, &hmin, &hmax, &err);
  if (err != nullptr) return fail("models.stereo_calibration", "image size bounds: " + take_error(err));
  if (cfg.width < wmin || cfg.width > wmax || cfg.height < hmin || cfg.height > hmax) {
    return fail("models.stereo_calibration", "the calibration's " + size + " is outside the camera's " +
                                                 std::to_string(wmin) + ".." + std::to_string(wmax) + " x " +
                                                 std::to_string(hmin) + ".." + std::to_string(hmax));
  }
  arv_camera_set_integer(c.cam, "Width", cfg.width, &err);
  if (err == nullptr) arv_camera_set_integer(c.cam, "Height", cfg.height, &err);
  if (err != nullptr) return fail("models.stereo_calibration", "cannot set " + size + ": " + take_error(err));
  gint x = 0, y = 0, w = 0, h = 0;
  arv_camera_get_region(c.cam, &x, &y, &w, &h, &err);
  if (err != nullptr || w != cfg.width || h != cfg.height) {
    g_clear_error(&err);
    return fail("models.stereo_calibration",
                "delivers " + std::to_string(w) + "x" + std::to_string(h) + ", the calibration is " + size);
  }
  if (arv_camera_is_frame_rate_available(c.cam, &err)) {
    arv_camera_set_frame_rate(c.cam, cfg.frame_rate_hz, &err);
    const double rate = err == nullptr ? arv_camera_get_frame_rate(c.cam, &err) : 0.0;
    if (err != nullptr || std::fabs(rate - cfg.frame_rate_hz) > 0.01 * cfg.frame_rate_hz) {
      const std::string m = err != nullptr ? take_error(err) : "runs at " + std::to_string(rate) + " Hz";
      return fail("camera.frame_rate_hz", m);
    }
  } else {
    g_clear_error(&err);
    return fail("camera.frame_rate_hz", "the camera has no AcquisitionFrameRate");
  }
  const guint payload = arv_camera_get_payload(c.cam, &err);
  if (err != nullptr) return fail(kIdKey[c.index], "PayloadSize: " + take_error(err));
  if (payload != frame_bytes(cfg.format, cfg.width, cfg.height)) {
    return fail("camera.pixel_format", "payload " + std::to_string(payload) + " bytes, expected " +
                                           std::to_string(frame_bytes(cfg.format, cfg.width, cfg.height)) +
                                           " (padded lines or chunk data are not supported)");
  }
  if (c.pool.empty()) {  // the fixed stream buffer pool, once (open() on the main thread)
    c.payload = payload;
    c.pool.assign(static_cast<std::size_t>(cfg.stream_buffers) * c.payload, 0);
  }
  c.stream = arv_camera_create_stream(c.cam, nullptr, nullptr, &err);
  if (c.stream == nullptr) return fail(kIdKey[c.index], "stream: " + take_error(err));
  for (std::int32_t i = 0; i < cfg.stream_buffers; ++i) {
    arv_stream_push_buffer(
        c.stream,
        arv_buffer_new_full(c.payload, c.pool.data() + static_cast<std::size_t>(i) * c.payload, nullptr, nullptr));
  }
  c.control_lost.store(false);
  c.lost_handler = g_signal_connect(arv_camera_get_device(c.cam), "control-lost", G_CALLBACK(on_control_lost), &c);
  arv_camera_start_acquisition(c.cam, &err);
  if (err != nullptr) return fail(kIdKey[c.index], "AcquisitionStart: " + take_error(err));
  return true;
}

void AravisStereoCamera::Impl::disconnect(Camera& c) {
  if (c.cam == nullptr) return;
  GError* err = nullptr;
  if (c.stream != nullptr) {
    update_stream_stats(c);
    c.resent_before += c.resent_now, c.missing_before += c.missing_now, c.underruns_before += c.underruns_now;
    c.resent_now = c.missing_now = c.underruns_now = 0;
    if (!c.control_lost.load()) arv_camera_stop_acquisition(c.cam, &err);  // a lost camera cannot be told
    g_clear_error(&err);
    g_object_unref(c.stream);  // joins Aravis' receive thread; the buffers' memory is ours
    c.stream = nullptr;
  }
  if (c.lost_handler != 0) g_signal_handler_disconnect(arv_camera_get_device(c.cam), c.lost_handler);
  c.lost_handler = 0;
  g_object_unref(c.cam);  // releases control
  c.cam = nullptr;
}

void AravisStereoCamera::Impl::update_stream_stats(Camera& c) {
  if (c.stream == nullptr) return;
  guint64 resent = 0, missing = 0, completed = 0, failures = 0, underruns = 0;
  arv_gv_stream_get_statistics(ARV_GV_STREAM(c.stream), &resent, &missing);
  arv_stream_get_statistics(c.stream, &completed, &failures, &underruns);
  c.resent_now = resent, c.missing_now = missing, c.underruns_now = underruns;
  SideStatus& s = status.side[c.index];
  s.packets_resent.store(c.resent_before + resent);
  s.packets_missing.store(c.missing_before + missing);
  s.buffer_underruns.store(c.underruns_before + underruns);
}

bool AravisStereoCamera::Impl::sleep_ns(std::int64_t ns) {
  const std::int64_t end = clock.now_ns() + ns;
  for (;;) {
    if (stop.load()) return false;
    const std::int64_t now = clock.now_ns();
    if (now >= end) return true;
    clock.sleep_until_ns(std::min(end, now + 20000000));
  }
}

void AravisStereoCamera::Impl::on_buffer(Camera& c, ArvBuffer* buffer) {
  SideStatus& s = status.side[c.index];
  const std::int64_t arrival_ns = clock.now_ns();
  if (arv_buffer_get_status(buffer) != ARV_BUFFER_STATUS_SUCCESS) {
    s.frames_incomplete.fetch_add(1);
    return;
  }
  size_t bytes = 0;
  const auto* data = static_cast<const std::uint8_t*>(arv_buffer_get_data(buffer, &bytes));
  if (arv_buffer_get_payload_type(buffer) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE ||
      arv_buffer_get_image_width(buffer) != cfg.width || arv_buffer_get_image_height(buffer) != cfg.height ||
      arv_buffer_get_image_pixel_format(buffer) != pixel_format_pfnc(cfg.format)) {
    s.format_mismatches.fetch_add(1);
    return;
  }
  const std::uint64_t resets = c.clock.resets();
  const std::int64_t stamp_ns = c.clock.map(arv_buffer_get_timestamp(buffer), arrival_ns);
  if (c.clock.resets() != resets) s.clock_resets.fetch_add(1);
  s.host_stamped.store(c.clock.host_stamped());
  s.clock_offset_ns.store(c.clock.offset_ns());
  const Side which = c.index == 0 ? Side::Left : Side::Right;
  int slot = -1;
  {
    std::lock_guard<std::mutex> lock(pair_mutex);
    slot = pairer.free_slot(which);
  }
  if (slot < 0 || !convert_frame(cfg.format, data, bytes, cfg.width, cfg.height,
                                 c.ring.data() + static_cast<std::size_t>(slot) * c.plane, cfg.channels)) {
    s.format_mismatches.fetch_add(1);
    return;
  }
  s.frames.fetch_add(1);
  s.last_frame_ns.store(stamp_ns);
  std::lock_guard<std::mutex> lock(pair_mutex);
  const StereoPairer::Pair p = pairer.add(which, slot, stamp_ns);
  for (int k = 0; k < 2; ++k) {
    const Side sk = k == 0 ? Side::Left : Side::Right;
    status.unpaired[k].store(pairer.unpaired(sk));
    status.stamp_regressions[k].store(pairer.stamp_regressions(sk));
  }
  if (!p.paired) return;
  const int out = sink.acquire();
  if (out < 0) {
    status.pairs_dropped.fetch_add(1);
    return;
  }
  const FramePlane l = sink.left(out), r = sink.right(out);
  std::memcpy(l.data, side[0].ring.data() + static_cast<std::size_t>(p.left_slot) * side[0].plane, side[0].plane);
  std::memcpy(r.data, side[1].ring.data() + static_cast<std::size_t>(p.right_slot) * side[1].plane, side[1].plane);
  const std::int64_t skew = p.skew_ns < 0 ? -p.skew_ns : p.skew_ns;
  if (skew > status.max_abs_skew_ns.load()) status.max_abs_skew_ns.store(skew);
  if (sink.publish(out, p.stamp_ns)) {
    status.pairs_published.fetch_add(1);
  } else {
    status.pairs_dropped.fetch_add(1);
  }
}

void AravisStereoCamera::Impl::run(Camera& c) {
  SideStatus& s = status.side[c.index];
  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / cfg.frame_rate_hz);
  const std::int64_t lost_after =
      cfg.lost_after_ns > 0 ? cfg.lost_after_ns : std::max<std::int64_t>(1000000000, 5 * period_ns);
  std::int64_t last_buffer_ns = 0;
  while (!stop.load()) {
    if (c.cam == nullptr) {
      std::string why;
      bool found = false;
      if (!connect(c, why, found)) {
        if (found) s.connect_failures.fetch_add(1);
        if (!sleep_ns(cfg.reconnect_period_ns)) break;
        continue;
      }
      c.clock.reset();
      {
        std::lock_guard<std::mutex> lock(pair_mutex);
        pairer.reset_side(c.index == 0 ? Side::Left : Side::Right);
      }
      s.connects.fetch_add(1);
      set_state(c, LinkState::Streaming);
      last_buffer_ns = clock.now_ns();
    }
    ArvBuffer* buffer = arv_stream_timeout_pop_buffer(c.stream, kPopTimeoutUs);
    if (buffer != nullptr) {
      // Any buffer, complete or not, shows the camera alive: lossy links are counted, not reopened.
      on_buffer(c, buffer);
      arv_stream_push_buffer(c.stream, buffer);
      last_buffer_ns = clock.now_ns();
    }
    update_stream_stats(c);
    if (c.control_lost.load() || clock.now_ns() - last_buffer_ns > lost_after) {
      s.losses.fetch_add(1);
      set_state(c, LinkState::Lost);
      {
        std::lock_guard<std::mutex> lock(pair_mutex);
        pairer.drop_side(c.index == 0 ? Side::Left : Side::Right);
      }
      disconnect(c);
    }
  }
  disconnect(c);
}

AravisStereoCamera::AravisStereoCamera(Clock& clock, StereoFrameSink& sink)
    : impl_(std::make_unique<Impl>(clock, sink)) {}

AravisStereoCamera::~AravisStereoCamera() { stop(); }

const StereoStatus& AravisStereoCamera::status() const { return impl_->status; }
const AravisStereoConfig& AravisStereoCamera::config() const { return impl_->cfg; }

bool AravisStereoCamera::open(const AravisStereoConfig& config, std::string& why, std::string& note) {
  Impl& m = *impl_;
  if (m.opened) {
    why = "aravis camera opened twice";
    return false;
  }
  if (config.left_id.empty() || config.right_id.empty()) {
    why = std::string("key '") + (config.left_id.empty() ? kIdKey[0] : kIdKey[1]) +
          "': required for camera.source aravis";
    return false;
  }
  if (config.left_id == config.right_id) {
    why = "key 'camera.right_id': the same camera as camera.left_id ('" + config.left_id + "')";
    return false;
  }
  if (!converts_to(config.format, config.channels)) {
    why = std::string("key 'camera.pixel_format': ") + pixel_format_name(config.format) + " cannot give " +
          (config.channels == 1 ? "grey" : "BGR") + " images (camera.channels " + std::to_string(config.channels) + ")";
    return false;
  }
  if (config.width < 2 || config.height < 2) {
    why = "key 'models.stereo_calibration': image size " + std::to_string(config.width) + "x" +
          std::to_string(config.height);
    return false;
  }
  if (!(config.frame_rate_hz > 0.0) || config.stream_buffers < 2 || config.pair_tolerance_ns < 0) {
    why = "key 'camera.frame_rate_hz': must be > 0 (with at least 2 stream buffers)";
    return false;
  }
  m.cfg = config;
  m.pairer.set_tolerance_ns(config.pair_tolerance_ns);
  // Discovery answers within the interface timeout; a camera not there yet is waited for.
  arv_update_device_list();
  for (int i = 0; i < 2; ++i) {
    Camera& c = m.side[i];
    c.index = i;
    c.id = i == 0 ? config.left_id : config.right_id;
    c.plane = static_cast<std::size_t>(config.width) * static_cast<std::size_t>(config.height) *
              static_cast<std::size_t>(config.channels);
    c.ring.assign(static_cast<std::size_t>(StereoPairer::kSideSlots) * c.plane, 0);
    std::string reason;
    bool found = false;
    if (m.connect(c, reason, found)) {
      m.disconnect(c);  // checked; the camera thread opens it again at start()
    } else if (found) {
      why = reason;
      return false;
    } else {
      note += std::string(note.empty() ? "" : "; ") + kSideName[i] + " camera '" + c.id +
              "' not found: it is waited for (reopened every " + std::to_string(config.reconnect_period_ns / 1000000) +
              " ms)";
    }
    if (c.pool.empty()) {  // not found: size the pool from the configuration
      c.payload = frame_bytes(config.format, config.width, config.height);
      c.pool.assign(static_cast<std::size_t>(config.stream_buffers) * c.payload, 0);
    }
  }
  m.opened = true;
  return true;
}

bool AravisStereoCamera::start(std::string& why) {
  Impl& m = *impl_;
  if (!m.opened) {
    why = "aravis camera not opened";
    return false;
  }
  if (m.side[0].thread.joinable()) return true;
  m.stop.store(false);
  for (Camera& c : m.side) c.thread = std::thread([&m, &c] { m.run(c); });
  return true;
}

void AravisStereoCamera::stop() {
  Impl& m = *impl_;
  m.stop.store(true);
  for (Camera& c : m.side) {
    if (c.thread.joinable()) c.thread.join();
  }
}

std::string list_aravis_cameras() {
  arv_update_device_list();
  std::string out;
  const unsigned n = arv_get_n_devices();
  for (unsigned i = 0; i < n; ++i) {
    const char* id = arv_get_device_id(i);
    const char* addr = arv_get_device_address(i);
    out += std::string(id != nullptr ? id : "?") + " (" + (addr != nullptr ? addr : "?") + ")\n";
  }
  return out;
}

}  // namespace slipnav::camera
