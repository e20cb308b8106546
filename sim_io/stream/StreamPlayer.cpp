#include "sim_io/stream/StreamPlayer.hpp"

#include <algorithm>
#include <climits>

#include "platform/can/CandumpLog.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav::stream {

namespace {
constexpr EventSpec kEvents[] = {
    {event_code::kStreamFault, Severity::Warning, "stream.fault", {"file", "line", "status"}},
    {event_code::kStreamImageDropped, Severity::Warning, "stream.image_dropped", {"image", "stamp_ns", "reason"}},
};

int file_kind(const std::string& file) {
  if (file == "stream.yaml") return 1;
  if (file == "can.log") return 2;
  if (file == "images.csv") return 3;
  if (file == "pose.txt") return 4;
  if (file == "calibration.yaml") return 5;
  return 6;
}
}  // namespace

EventTable player_events() { return event_table(kEvents); }

void StreamPlayer::record_fault(int kind, const StreamFault& f, Status s) {
  if (options_.events != nullptr) {
    options_.events->emit(0, f.fatal ? Severity::Error : Severity::Warning, options_.component_id,
                          event_id(base(), event_code::kStreamFault), kind, f.line, static_cast<std::int64_t>(s));
  }
}

bool StreamPlayer::open(const std::string& dir, const PlayerOptions& options) {
  StreamData d;
  (void)read_stream(dir, d);
  return open(std::move(d), options);
}

bool StreamPlayer::open(StreamData&& data, const PlayerOptions& options) {
  data_ = std::move(data);
  options_ = options;
  if (options_.events != nullptr) {
    (void)options_.events->register_table(base(), player_events());
  }
  for (const StreamFault& f : data_.faults) record_fault(file_kind(f.file), f, Status::BadData);
  image_failed_.assign(data_.images.size(), 0);
  rewind();
  return data_.usable;
}

void StreamPlayer::rewind() {
  can_cursor_ = 0;
  decode_cursor_ = 0;
  deliver_cursor_ = 0;
  std::fill(image_failed_.begin(), image_failed_.end(), 0);
  stats_ = PlayerStats{};
}

bool StreamPlayer::finished() const {
  const bool can_done = !options_.deliver_can || can_cursor_ >= data_.can.size();
  const bool img_done = !options_.deliver_images || deliver_cursor_ >= data_.images.size();
  return can_done && img_done;
}

std::int64_t StreamPlayer::start_ns() const {
  std::int64_t t = INT64_MAX;
  if (!data_.can.empty()) t = std::min(t, data_.can.front().stamp_ns);
  if (!data_.images.empty()) t = std::min(t, data_.images.front().stamp_ns);
  if (!data_.poses.empty()) t = std::min(t, data_.poses.front().stamp_ns);
  return t == INT64_MAX ? data_.meta.start_ns : t;
}

std::int64_t StreamPlayer::end_ns() const {
  std::int64_t t = INT64_MIN;
  if (!data_.can.empty()) t = std::max(t, data_.can.back().stamp_ns);
  if (!data_.images.empty()) t = std::max(t, data_.images.back().stamp_ns);
  if (!data_.poses.empty()) t = std::max(t, data_.poses.back().stamp_ns);
  return t == INT64_MIN ? data_.meta.start_ns : t;
}

std::size_t StreamPlayer::prefetch(std::int64_t until_ns, StereoSlot* slots, std::size_t slot_count) {
  if (!options_.deliver_images) return 0;
  std::size_t decoded = 0;
  while (decode_cursor_ < data_.images.size() && data_.images[decode_cursor_].stamp_ns <= until_ns) {
    const ImageEntry& e = data_.images[decode_cursor_];
    StereoSlot* slot = nullptr;
    for (std::size_t i = 0; i < slot_count; ++i) {
      if (slots[i].state == StereoSlot::State::Free) {
        slot = &slots[i];
        break;
      }
    }
    const std::uint32_t index = static_cast<std::uint32_t>(decode_cursor_);
    ++decode_cursor_;
    if (slot == nullptr) {
      image_failed_[index] = 1;
      ++stats_.images_dropped;
      if (options_.events != nullptr) {
        options_.events->emit(e.stamp_ns, Severity::Warning, options_.component_id, event_id(base(), event_code::kStreamImageDropped),
                              index, e.stamp_ns, 0);
      }
      continue;
    }
    std::string err;
    Status s = decode_png_into(data_.dir + "/" + e.left, slot->left, &err);
    const std::string* bad = &e.left;
    if (ok(s)) {
      s = decode_png_into(data_.dir + "/" + e.right, slot->right, &err);
      bad = &e.right;
    }
    if (!ok(s)) {
      image_failed_[index] = 1;
      ++stats_.images_failed;
      StreamFault f{"images.csv", e.line, *bad + ": " + err + " (pair skipped)", false};
      data_.faults.push_back(f);
      record_fault(6, f, s);
      if (options_.events != nullptr) {
        options_.events->emit(e.stamp_ns, Severity::Warning, options_.component_id, event_id(base(), event_code::kStreamImageDropped),
                              index, e.stamp_ns, 1);
      }
      continue;
    }
    slot->stamp_ns = e.stamp_ns;
    slot->index = index;
    slot->state = StereoSlot::State::Decoded;
    ++stats_.images_decoded;
    ++decoded;
  }
  return decoded;
}

std::size_t StreamPlayer::deliver(std::int64_t until_ns, ReplaySink& sink, StereoSlot* slots, std::size_t slot_count) {
  std::size_t items = 0;
  const std::size_t max_items = data_.can.size() + data_.images.size() + 1;  // loop bound
  for (std::size_t guard = 0; guard < max_items; ++guard) {
    // next image candidate: skip failed/dropped, stop at one not decoded yet
    StereoSlot* img = nullptr;
    if (options_.deliver_images) {
      while (deliver_cursor_ < data_.images.size() && deliver_cursor_ < decode_cursor_ &&
             image_failed_[deliver_cursor_] != 0) {
        ++deliver_cursor_;
      }
      if (deliver_cursor_ < decode_cursor_ && data_.images[deliver_cursor_].stamp_ns <= until_ns) {
        for (std::size_t i = 0; i < slot_count; ++i) {
          if (slots[i].state == StereoSlot::State::Decoded && slots[i].index == deliver_cursor_) {
            img = &slots[i];
            break;
          }
        }
      }
    }
    const CanFrame* can = nullptr;
    if (options_.deliver_can && can_cursor_ < data_.can.size() && data_.can[can_cursor_].stamp_ns <= until_ns) {
      can = &data_.can[can_cursor_];
    }
    if (can == nullptr && img == nullptr) break;
    if (can != nullptr && (img == nullptr || can->stamp_ns <= img->stamp_ns)) {
      ++can_cursor_;
      ++stats_.can_delivered;
      sink.on_can_frame(*can);
    } else {
      ++deliver_cursor_;
      ++stats_.images_delivered;
      img->state = StereoSlot::State::Delivered;
      sink.on_stereo(*img);
    }
    ++items;
  }
  return items;
}

// ---------------------------------------------------------------- StreamCanBus

StreamCanBus::StreamCanBus(const std::vector<CanFrame>& frames) {
  char line[candump::kMaxLineChars];
  text_.reserve(frames.size() * 40);
  for (const CanFrame& f : frames) text_.append(line, candump::format_line(f, "can0", line, sizeof(line)));
  (void)log_.open_memory(text_.data(), text_.size());  // an empty log is an empty bus
}

// ---------------------------------------------------------------- ReplayPacer

ReplayPacer::ReplayPacer(double rate, std::int64_t stream_start_ns) : rate_(rate), stream_start_ns_(stream_start_ns) {}

void ReplayPacer::pace(std::int64_t stream_ns) {
  if (!(rate_ > 0)) return;
  MonotonicClock wall;
  if (wall_start_ns_ < 0) wall_start_ns_ = wall.now_ns();
  const double offset = static_cast<double>(stream_ns - stream_start_ns_) / rate_;
  wall.sleep_until_ns(wall_start_ns_ + static_cast<std::int64_t>(offset));
}

}  // namespace slipnav::stream
