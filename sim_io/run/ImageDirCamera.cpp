#include "sim_io/run/ImageDirCamera.hpp"

#include <algorithm>

namespace slipnav::run {

Status AnchoringCanBus::receive(CanFrame& out, std::int64_t deadline_ns) {
  const Status s = inner_.receive(out, deadline_ns);
  if (s == Status::Ok && !anchored_ && !out.error) {
    anchored_ = true;
    anchor_.id.store(out.id, std::memory_order_relaxed);
    anchor_.stamp_ns.store(out.stamp_ns, std::memory_order_release);
  }
  return s;
}

void record_pair(stream::StreamRecorder& recorder, std::int64_t stamp_ns, const ImageU8& l, const ImageU8& r,
                 CameraStats& stats) {
  const ConstImageU8 lv(l.data, l.width, l.height, l.stride, l.channels);
  const ConstImageU8 rv(r.data, r.width, r.height, r.stride, r.channels);
  if (recorder.record_images(stamp_ns, lv, rv)) {
    stats.pairs_recorded.fetch_add(1);
  } else {
    stats.record_errors.fetch_add(1);
  }
}

bool ImageDirCamera::open(const std::string& stream_dir, Sync sync, std::string& why) {
  dir_ = stream_dir;
  sync_ = sync;
  std::vector<stream::StreamFault> faults;
  stream::read_images_csv(stream_dir, images_, faults, true);
  stream::read_pose_tum(stream::stream_file(stream_dir, "pose.txt"), poses_, faults);
  for (const stream::StreamFault& f : faults) {
    if (f.fatal) {
      why = f.str();
      return false;
    }
  }
  if (images_.empty()) {
    why = stream::stream_file(stream_dir, "images.csv") + ": no images";
    return false;
  }
  // Stamps must rise (the reader keeps file order); a backwards stamp would stall the playback.
  for (std::size_t i = 1; i < images_.size(); ++i) {
    if (images_[i].stamp_ns <= images_[i - 1].stamp_ns) {
      why = stream::stream_file(stream_dir, "images.csv") + ":" + std::to_string(images_[i].line) +
            ": image stamps must increase";
      return false;
    }
  }
  if (sync_ == Sync::FirstCanFrame) {
    std::vector<CanFrame> frames;
    std::vector<stream::StreamFault> can_faults;
    stream::read_can_log(stream::stream_file(stream_dir, "can.log"), frames, can_faults);
    if (frames.empty()) {
      why = stream::stream_file(stream_dir, "can.log") +
            ": no frames to align with (camera.sync first_can_frame needs the stream's CAN log)";
      return false;
    }
    const std::size_t n = std::min<std::size_t>(frames.size(), 4096);
    can_head_.reserve(n);
    for (std::size_t i = 0; i < n; ++i) can_head_.push_back(LogFrame{frames[i].id, frames[i].stamp_ns});
  }
  return true;
}

bool ImageDirCamera::start(std::string& why) {
  if (images_.empty()) {
    why = "image_dir camera not opened";
    return false;
  }
  if (sync_ == Sync::None) {
    offset_ns_.store(clock_.now_ns() - images_.front().stamp_ns);
    anchored_.store(true);
  }
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
  return true;
}

void ImageDirCamera::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

bool ImageDirCamera::wait_until(std::int64_t t_ns) {
  // Short sleeps so that stop() is seen within 5 ms.
  for (;;) {
    if (stop_.load(std::memory_order_relaxed)) return false;
    const std::int64_t now = clock_.now_ns();
    if (now >= t_ns) return true;
    clock_.sleep_until_ns(std::min(t_ns, now + 5000000));
  }
}

bool ImageDirCamera::anchor_offset() {
  for (;;) {
    if (stop_.load(std::memory_order_relaxed)) return false;
    const std::int64_t stamp = anchor_.stamp_ns.load(std::memory_order_acquire);
    if (stamp >= 0) {
      const std::uint32_t id = anchor_.id.load(std::memory_order_relaxed);
      std::int64_t log_stamp = can_head_.front().stamp_ns;
      for (const LogFrame& f : can_head_) {
        if (f.id == id) {
          log_stamp = f.stamp_ns;
          break;
        }
      }
      offset_ns_.store(stamp - log_stamp);
      anchored_.store(true);
      return true;
    }
    clock_.sleep_until_ns(clock_.now_ns() + 1000000);
  }
}

void ImageDirCamera::run() {
  if (!anchored_.load() && !anchor_offset()) return;
  const std::int64_t offset = offset_ns_.load();
  std::size_t next_image = 0, next_pose = 0;
  std::string error;
  while (next_image < images_.size() || next_pose < poses_.size()) {
    // The next event in stream time; a pose goes before an image of the same stamp.
    if (!publish_poses_) next_pose = poses_.size();
    const bool pose_next = next_pose < poses_.size() &&
                           (next_image >= images_.size() || poses_[next_pose].stamp_ns <= images_[next_image].stamp_ns);
    const std::int64_t stream_t = pose_next ? poses_[next_pose].stamp_ns : images_[next_image].stamp_ns;
    if (!wait_until(stream_t + offset)) return;
    if (pose_next) {
      Pose3 p = poses_[next_pose++];
      p.stamp_ns += offset;
      // The flight side drains the queue every tick; a full queue means it stalled: retry briefly.
      bool pushed = pose_sink_.push(p);
      for (int retry = 0; !pushed && retry < 20 && !stop_.load(); ++retry) {
        clock_.sleep_until_ns(clock_.now_ns() + 1000000);
        pushed = pose_sink_.push(p);
      }
      if (!pushed) {
        stats_.poses_dropped.fetch_add(1);
        continue;
      }
      stats_.poses_published.fetch_add(1);
      if (recorder_ != nullptr && !recorder_->record_pose(p)) stats_.record_errors.fetch_add(1);
      continue;
    }
    const stream::ImageEntry& e = images_[next_image++];
    const int slot = handoff_.acquire();
    if (slot < 0) {
      stats_.pairs_dropped.fetch_add(1);
      continue;
    }
    const ImageU8 l = handoff_.left(slot), r = handoff_.right(slot);
    if (stream::decode_png_into(dir_ + "/" + e.left, l, &error) != Status::Ok ||
        stream::decode_png_into(dir_ + "/" + e.right, r, &error) != Status::Ok) {
      stats_.decode_errors.fetch_add(1);
      handoff_.publish(slot, -1);  // returned by the flight side unused (it refuses stamp < 0)
      continue;
    }
    const std::int64_t stamp = e.stamp_ns + offset;
    if (!handoff_.publish(slot, stamp)) {
      stats_.pairs_dropped.fetch_add(1);
      continue;
    }
    stats_.pairs_published.fetch_add(1);
    if (recorder_ != nullptr) record_pair(*recorder_, stamp, l, r, stats_);
  }
  stats_.finished.store(true);
}

}  // namespace slipnav::run
