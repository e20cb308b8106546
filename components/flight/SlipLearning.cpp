#include "components/flight/SlipLearning.hpp"

#include <cmath>

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {learning_event::kStepWithoutVo, Severity::Info, "learning.step_without_vo", {"start_ns", "end_ns"}},
    {learning_event::kWeakVoStep, Severity::Info, "learning.weak_vo_step", {"start_ns", "slip_sigma_cpct"}},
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

bool SlipLearning::too_weak(const SlipMeasurement& m, double sigma_m) const {
  if (max_slip_sigma_pct_ <= 0.0) return false;
  // No commanded motion: the slip is not defined by it, the estimator marks such a step invalid.
  if (!(m.commanded_forward_m > 0.0)) return false;
  return 100.0 * sigma_m / m.commanded_forward_m > max_slip_sigma_pct_;
}

void SlipLearning::on_step(const CycleContext&) {
  SlipMeasurement m;
  for (std::size_t i = 0; i < kInput && measurements_->pop(m); ++i) {
    ++measured_;
    MeasuredStep out;
    out.measurement = m;
    out.vo_sigma_m = backing_ == nullptr ? 0.0 : backing_->step_sigma_m(m.start_ns, m.end_ns);
    out.vo_backed = out.vo_sigma_m >= 0.0;
    bool usable = out.vo_backed;
    if (!out.vo_backed) {
      ++without_vo_;
      emit(Severity::Info, learning_event::kStepWithoutVo, m.start_ns, m.end_ns);
    } else if (too_weak(m, out.vo_sigma_m)) {
      usable = false;
      ++weak_vo_;
      const double cpct = 10000.0 * out.vo_sigma_m / m.commanded_forward_m;
      emit(Severity::Info, learning_event::kWeakVoStep, m.start_ns, static_cast<std::int64_t>(std::fmin(cpct, 1e9)));
    }
    // A full channel counts the drop (backed_steps().dropped()); learning goes on.
    if (usable && backed_output_) (void)backed_.publish(m);
    if (usable && m.commanded_forward_m < 0.0) {
      usable = false;
      ++reversing_;
    }
    if (usable && associator_.associate(m, out.example) == Status::Ok) {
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
