#pragma once
// StreamPlayer: replays a recorded stream on a simulated clock, deterministically.
//
// Two sides, called alternately by the replay loop before every scheduler tick at time t:
//   1. I/O side (may allocate; in replay it runs on the loop thread while the allocation counter is
//      disarmed, on the rover it would be a reader thread): prefetch(t, slots, n) decodes every image
//      pair due by t into free caller-provided StereoSlots (PNG decode → the slot's own buffers).
//   2. Flight side (no heap, bounded): deliver(t, sink, slots, n) hands the sink every CAN frame and
//      every decoded pair with stamp <= t, merged in stamp order (CAN frames first on equal stamps),
//      then the caller runs the tick. The sink releases a slot (slot.state = Free) when done with it.
// Results depend only on the stream and t, never on wall time. A pair that will not decode, or for
// which no slot is free, is skipped, counted and reported as an event (and a StreamFault) — replay
// continues. StreamCanBus offers the same CAN frames through the CanBus interface instead (a
// replay backend over the preloaded log: receive() returns frames with stamp <= deadline only).
// ReplayPacer gives --rate pacing (1 = real time) for the ground loop; 0 = as fast as possible.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "components/framework/Events.hpp"
#include "components/interfaces/Image.hpp"
#include "platform/can/CanBus.hpp"
#include "platform/can/CanLogReplayBus.hpp"
#include "sim_io/stream/StreamIo.hpp"

namespace slipnav::stream {

namespace event_code {
constexpr std::uint8_t kStreamFault = 0x01;       // args: file (1 stream.yaml 2 can.log 3 images.csv 4 pose.txt 5 calibration 6 png), line, status
constexpr std::uint8_t kStreamImageDropped = 0x02;  // args: image index, stamp_ns, 0 = no free slot / 1 = decode failed
}  // namespace event_code
EventTable player_events();

struct StereoSlot {
  enum class State : std::uint8_t { Free = 0, Decoded, Delivered };
  ImageU8 left;   // caller-owned buffers of the stream's width/height/channels
  ImageU8 right;
  std::int64_t stamp_ns = 0;
  std::uint32_t index = 0;  // position in images.csv order (after validation)
  State state = State::Free;
};

class ReplaySink {
 public:
  virtual ~ReplaySink() = default;
  virtual void on_can_frame(const CanFrame& frame) = 0;
  // The slot stays Delivered (its pixels untouched) until the sink or the caller sets it Free.
  virtual void on_stereo(StereoSlot& slot) = 0;
};

struct PlayerOptions {
  bool deliver_can = true;       // false when CAN goes through StreamCanBus / a CanLogReplayBus
  bool deliver_images = true;
  EventLog* events = nullptr;    // faults become events (kStreamFault, kStreamImageDropped)
  std::uint16_t component_id = kGroundComponentId;  // event base = component_id << 8
};

struct PlayerStats {
  std::uint64_t can_delivered = 0;
  std::uint64_t images_decoded = 0;
  std::uint64_t images_delivered = 0;
  std::uint64_t images_failed = 0;   // would not decode
  std::uint64_t images_dropped = 0;  // no free slot when due
};

class StreamPlayer {
 public:
  // Reads and validates the stream (ground side). Returns false if it cannot be replayed at all;
  // every fault found is in faults() (and emitted as an event when options.events is set).
  bool open(const std::string& dir, const PlayerOptions& options = {});
  // Same, over an already-read stream (takes ownership).
  bool open(StreamData&& data, const PlayerOptions& options = {});

  // I/O side: decode pairs due by until_ns into Free slots. Returns pairs decoded.
  std::size_t prefetch(std::int64_t until_ns, StereoSlot* slots, std::size_t slot_count);
  // Flight side, no heap: deliver every due item to the sink in the fixed order. Returns items.
  std::size_t deliver(std::int64_t until_ns, ReplaySink& sink, StereoSlot* slots, std::size_t slot_count);
  bool finished() const;
  std::int64_t start_ns() const;     // earliest stamp in the stream (CAN, image or pose)
  std::int64_t end_ns() const;       // latest stamp
  const StreamData& data() const { return data_; }
  const std::vector<StreamFault>& faults() const { return data_.faults; }
  const PlayerStats& stats() const { return stats_; }
  // Rewinds to the start (same results again; slots must be Free).
  void rewind();

 private:
  void record_fault(int file_kind, const StreamFault& f, Status s);
  std::uint16_t base() const { return static_cast<std::uint16_t>(options_.component_id << 8); }
  StreamData data_;
  PlayerOptions options_;
  PlayerStats stats_;
  std::vector<std::uint8_t> image_failed_;  // per image: 1 = decode failed or dropped
  std::size_t can_cursor_ = 0;
  std::size_t decode_cursor_ = 0;
  std::size_t deliver_cursor_ = 0;
};

// CanBus over a stream's frames (replay backend): the platform's CanLogReplayBus over the frames
// as a candump -L log (written once, at construction, on the ground side), so replay has the
// flight backends' filtering, error-frame handling (bus state), statistics and bus events.
// receive() returns the next frame whose stamp <= deadline_ns (filters apply), Empty otherwise;
// send() is accepted and counted (tx_frames) but not looped back. Stamps keep candump's
// microsecond resolution (a stream's can.log has no finer). No heap after construction.
class StreamCanBus final : public CanBus {
 public:
  explicit StreamCanBus(const std::vector<CanFrame>& frames);
  Status send(const CanFrame& frame) override { return log_.send(frame); }
  Status receive(CanFrame& out, std::int64_t deadline_ns) override { return log_.receive(out, deadline_ns); }
  Status set_filters(const CanFilter* filters, std::size_t count) override { return log_.set_filters(filters, count); }
  CanBusState state() const override { return log_.state(); }
  const CanBusStats& stats() const override { return log_.stats(); }
  bool poll_event(CanBusEvent& out) override { return log_.poll_event(out); }
  bool finished() const { return log_.finished(); }

 private:
  std::string text_;  // the frames as candump -L lines
  CanLogReplayBus log_;
};

// Real-time pacing for the ground replay loop: pace(t) sleeps (monotonic clock) until the wall time
// that corresponds to stream time t at the given rate. rate <= 0: never sleeps.
class ReplayPacer {
 public:
  ReplayPacer(double rate, std::int64_t stream_start_ns);
  void pace(std::int64_t stream_ns);

 private:
  double rate_;
  std::int64_t stream_start_ns_;
  std::int64_t wall_start_ns_ = -1;
};

}  // namespace slipnav::stream
