#pragma once
// SlipLearning: learning from experience (100 Hz group, after the SlipEstimator). Each step it takes
// the measured slip steps from the estimator's record channel; the TrainingAssociator pairs each
// with the evidence the map held for the cell under the rover when it was seen from afar, and the
// pair trains the OnlineSlipModel (when learning is on). Every step goes out on the record channel
// measured_steps() (for the ground log), paired and learned or not.
// It owns the associator's memory: init() initialises the TrainingAssociator from the arena.
// Inputs are wired by the topology (connect()); it holds no other component.
#include <cstdint>

#include "components/flight/OnlineSlipModel.hpp"
#include "components/framework/Component.hpp"
#include "components/framework/Topic.hpp"
#include "components/interfaces/PoseHistory.hpp"
#include "components/interfaces/Slip.hpp"
#include "components/slip/TrainingAssociator.hpp"

namespace slipnav {

struct MeasuredStep {
  SlipMeasurement measurement;
  bool paired = false;       // an example was made from it
  bool learned = false;      // and the model learned it
  bool vo_backed = true;     // the step's motion was measured (VO or the stream), not dead reckoned
  double vo_sigma_m = 0.0;   // the VO's own 1-sigma translation uncertainty over it (0: stream, < 0: not backed)
  TrainingExample example;   // valid when paired
};

namespace learning_event {
constexpr std::uint8_t kStepWithoutVo = 0x01;  // args: start_ns, end_ns (not learned from)
constexpr std::uint8_t kWeakVoStep = 0x02;     // args: start_ns, slip sigma (0.01 %) (not learned from)
}  // namespace learning_event

class SlipLearning final : public Component {
 public:
  static constexpr std::size_t kInput = 32;    // = SlipEstimator::kQueue
  static constexpr std::size_t kOutput = 256;
  using MeasurementChannel = RecordChannel<SlipMeasurement, kInput>;
  using StepChannel = RecordChannel<MeasuredStep, kOutput>;
  using BackedChannel = RecordChannel<SlipMeasurement, kInput>;

  SlipLearning(TrainingAssociator& associator, OnlineSlipModel* model,
               const TrainingAssociatorConfig& associator_config = TrainingAssociatorConfig{})
      : Component("slip_learning"), associator_config_(associator_config), associator_(associator), model_(model) {}
  std::size_t object_bytes() const override { return sizeof(*this); }

  void connect(MeasurementChannel& measurements) { measurements_ = &measurements; }
  // Steps the backing does not vouch for (dead-reckoned poses: wheels against wheels) are passed
  // on but never paired nor learned (counted, event). nullptr: every step is measured (stream).
  // So are backed steps measured too loosely: the backing's own translation sigma over the step,
  // divided by the commanded distance, above max_slip_sigma_pct (<= 0: no such limit).
  void set_backing(const PoseBacking* backing, double max_slip_sigma_pct = 0.0) {
    backing_ = backing;
    max_slip_sigma_pct_ = max_slip_sigma_pct;
  }
  // The backed steps (the ones it would learn from, weak ones left out) also go out on
  // backed_steps() for the slip check (SlipCheck), once set_backed_output(true) says one reads them.
  // Steps driven backward (a negative commanded distance) are neither paired nor learned: their
  // slip is that of the slope along the travel, not along the heading the model is asked for.
  void set_backed_output(bool on) { backed_output_ = on; }
  BackedChannel& backed_steps() { return backed_; }
  std::uint64_t steps_reversing() const { return reversing_; }
  std::uint64_t steps_without_vo() const { return without_vo_; }
  std::uint64_t steps_weak_vo() const { return weak_vo_; }
  EventTable event_table() const override;
  void set_learning(bool on) { learning_ = on; }
  StepChannel& measured_steps() { return output_; }

  std::uint64_t steps_measured() const { return measured_; }
  std::uint64_t examples_paired() const { return paired_; }
  std::uint64_t examples_learned() const { return learned_; }

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  TrainingAssociatorConfig associator_config_;
  TrainingAssociator& associator_;
  OnlineSlipModel* model_;
  MeasurementChannel* measurements_ = nullptr;
  bool too_weak(const SlipMeasurement& m, double sigma_m) const;

  const PoseBacking* backing_ = nullptr;
  double max_slip_sigma_pct_ = 0.0;
  std::uint64_t without_vo_ = 0, weak_vo_ = 0, reversing_ = 0;
  bool backed_output_ = false;
  BackedChannel backed_;
  bool learning_ = true;
  StepChannel output_;
  std::uint64_t measured_ = 0, paired_ = 0, learned_ = 0;
  ChannelId ch_learned_ = kInvalidChannel;
};

}  // namespace slipnav
