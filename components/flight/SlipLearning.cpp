#include "components/flight/SlipLearning.hpp"

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {learning_event::kStepWithoutVo, Severity::Info, "learning.step_without_vo", {"start_ns", "end_ns"}},
};
}  // namespace

EventTable SlipLearning::event_table() const { return slipnav::event_table(kEvents); }

Status SlipLearning::on_init(const InitContext& ctx) {
  if (measurements_ == nullptr) return Status::NotInitialized;  // connect() was not called
  const Status s = associator_.init(associator_config_, *ctx.arena);
  if (s != Status::Ok) return s;
  ch_learned_ = add_channel("examples_learned", "count");
  return Status::Ok;
}

void SlipLearning::on_step(const CycleContext&) {
  SlipMeasurement m;
  for (std::size_t i = 0; i < kInput && measurements_->pop(m); ++i) {
    ++measured_;
    MeasuredStep out;
    out.measurement = m;
    out.vo_backed = backing_ == nullptr || backing_->backed(m.start_ns, m.end_ns);
    if (!out.vo_backed) {
      ++without_vo_;
      emit(Severity::Info, learning_event::kStepWithoutVo, m.start_ns, m.end_ns);
    } else if (associator_.associate(m, out.example) == Status::Ok) {
      out.paired = true;
      ++paired_;
      if (learning_ && model_ != nullptr && model_->learn(out.example) == Status::Ok) {
        out.learned = true;
        ++learned_;
      }
    }
    (void)output_.publish(out);  // a full channel counts the drop (measured_steps().dropped())
  }
  publish(ch_learned_, static_cast<double>(learned_));
}

}  // namespace slipnav
