#pragma once
// SlipLearning: measured slip and learning from experience (100 Hz group, after the drivers).
// Feeds the SlipEstimator with every new wheel state, IMU sample and drive command; at each
// stereo frame's stamp (frame_boundary(), from the camera side) it ends a step with the pose at
// that stamp once the wheel data brackets it; every measured step is paired by the
// TrainingAssociator with the evidence the map held for the cell under the rover when it was
// seen from afar, and the pair trains the OnlineSlipModel (when learning is on).
// It owns the associator's memory: init() initialises the TrainingAssociator from the arena.
// Outputs: measured steps (pop_measured(), for the ground log), counters, telemetry.
#include <cstdint>

#include "components/drivers/ImuDriver.hpp"
#include "components/drivers/WheelEncoderDriver.hpp"
#include "components/flight/DriveCommandMonitor.hpp"
#include "components/flight/OnlineSlipModel.hpp"
#include "components/flight/PoseSource.hpp"
#include "components/framework/Component.hpp"
#include "components/slip/SlipEstimator.hpp"
#include "components/slip/TrainingAssociator.hpp"
#include "platform/base/RingBuffer.hpp"

namespace slipnav {

struct MeasuredStep {
  SlipMeasurement measurement;
  bool paired = false;       // an example was made from it
  bool learned = false;      // and the model learned it
  TrainingExample example;   // valid when paired
};

class SlipLearning final : public Component {
 public:
  static constexpr std::size_t kBoundaries = 16;
  static constexpr std::size_t kOutput = 256;

  SlipLearning(SlipEstimator& estimator, TrainingAssociator& associator, const WheelEncoderDriver& wheels,
               const ImuDriver& imu, const DriveCommandMonitor& drive, PoseSource& poses, OnlineSlipModel* model,
               const TrainingAssociatorConfig& associator_config = TrainingAssociatorConfig{})
      : Component("slip_learning"),
        associator_config_(associator_config),
        estimator_(estimator),
        associator_(associator),
        wheels_(wheels),
        imu_(imu),
        drive_(drive),
        poses_(poses),
        model_(model) {}
  std::size_t object_bytes() const override { return sizeof(*this); }

  void set_learning(bool on) { learning_ = on; }
  // A stereo frame was taken at stamp_ns: a step boundary (same thread as step()).
  void frame_boundary(std::int64_t stamp_ns);
  bool pop_measured(MeasuredStep& out) { return output_.pop(out); }

  std::uint64_t steps_measured() const { return measured_; }
  std::uint64_t examples_paired() const { return paired_; }
  std::uint64_t examples_learned() const { return learned_; }
  std::uint64_t boundaries_dropped() const { return boundaries_dropped_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  TrainingAssociatorConfig associator_config_;
  SlipEstimator& estimator_;
  TrainingAssociator& associator_;
  const WheelEncoderDriver& wheels_;
  const ImuDriver& imu_;
  const DriveCommandMonitor& drive_;
  PoseSource& poses_;
  OnlineSlipModel* model_;
  bool learning_ = true;
  RingBuffer<std::int64_t, kBoundaries> boundaries_;
  RingBuffer<MeasuredStep, kOutput> output_;
  std::int64_t last_wheel_ns_ = -1, last_imu_ns_ = -1, last_cmd_ns_ = -1;
  std::uint64_t measured_ = 0, paired_ = 0, learned_ = 0, boundaries_dropped_ = 0;
  ChannelId ch_learned_ = kInvalidChannel;
};

}  // namespace slipnav
