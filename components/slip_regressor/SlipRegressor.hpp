#pragma once
// SlipRegressor: slip as a function of terrain geometry, learned per terrain class (thesis §2.9,
// docs/science.md §5): one Lwpr per (terrain class, slip axis), inputs (pitch, roll) in DEGREES
// (the slopes of the map cell along / across the rover's heading), output slip in percent.
// Learning: online from TrainingAssociator examples, either winner-take-all (the example's most
// probable class, if its probability >= min_class_probability) or weighted (every class with
// P >= min_class_probability, the LWPR activations scaled by P). Prediction: predict(class,
// pitch, roll, axis) -> value, LWPR confidence bound and validity ("no valid answer" outside
// the learned slopes: never read as zero slip).
// Persistence: a versioned, CRC-32-checked, explicitly little-endian model file (docs/slip.md),
// loaded at init; a damaged, truncated, foreign or mismatching file is refused with a clear
// message (last_error()) and the init fails. save() is for shutdown / ground use (stdio).
// Memory: all fields and the file buffer come from the InitArena; learning and prediction make
// no allocation. Full models say so (telemetry full_models, event once per model) and keep
// learning in their existing fields.
#include <cstddef>
#include <cstdint>

#include "components/framework/Component.hpp"
#include "components/interfaces/Slip.hpp"
#include "components/interfaces/Terrain.hpp"
#include "components/lwpr/Lwpr.hpp"
#include "components/slip/TrainingAssociator.hpp"

namespace slipnav {

namespace slip_model_event {
constexpr std::uint8_t kModelFull = 0x01;       // args: class, axis, fields
constexpr std::uint8_t kModelRejected = 0x02;   // args: status
constexpr std::uint8_t kExampleRejected = 0x03;  // args: reason (1 bad values, 2 class)
}  // namespace slip_model_event

constexpr std::uint32_t kSlipModelMagic = 0x52534E53u;  // "SNSR" as little-endian bytes
constexpr std::uint32_t kSlipModelVersion = 2;  // 2: the LWPR record carries its ridge

struct SlipRegressorConfig {
  enum class Assignment : std::uint8_t { WinnerTakeAll = 0, Weighted = 1 };
  std::int32_t class_count = 4;                      // <= kMaxTerrainClasses
  bool axis_enabled[kSlipAxes] = {true, false, true};  // X, Y, Yaw
  Assignment assignment = Assignment::WinnerTakeAll;
  float min_class_probability = 0.5f;
  std::size_t max_fields = 64;                       // per (class, axis) model
  LwprConfig lwpr = default_lwpr();
  const char* model_path = nullptr;                  // loaded at init when set
  bool missing_model_ok = true;                      // absent file: start empty (a damaged one never)
  // No answer outside the slopes a field learned from: support_sigmas standard deviations of its
  // inputs plus support_margin_deg (Lwpr::set_support_guard; runtime, not in the model file).
  double support_sigmas = 2.5;
  double support_margin_deg = 3.0;

  // Inputs in degrees scaled by 10 deg, output by 10 %; the library's init_D = 25 on the scaled
  // inputs (fields start about 2 deg wide, sigma = 10/sqrt(25)); answers only where some field's
  // activation exceeds 0.01 (about 3 sigma from its centre).
  static LwprConfig default_lwpr() {
    LwprConfig c;
    c.n_in = 2;
    c.norm_in[0] = c.norm_in[1] = 10.0;
    c.norm_out = 10.0;
    c.init_d = 25.0;
    c.init_alpha = 50.0;
    c.predict_cutoff = 0.01;
    // Ridge = (noise sd / prior slope sd)^2 in the scaled units: 3 % slip noise (the measured
    // slip's error, docs/slip.md §1) and a prior slope of 10 % per degree (steeper than any slip
    // curve the thesis shows), so (0.3 / 10)^2. A projection whose inputs vary by ~0.1 deg or
    // less keeps its coefficient near zero (docs/slip.md §3).
    c.ridge = 9e-4;
    return c;
  }
};

struct SlipAxisPrediction {
  double slip_pct = 0.0;
  double sigma_pct = 0.0;  // LWPR confidence bound
  bool valid = false;
};

class SlipRegressor final : public Component {
 public:
  explicit SlipRegressor(const SlipRegressorConfig& config) : Component("slip_regressor"), config_(config) {}
  std::size_t object_bytes() const override { return sizeof(*this); }
  EventTable event_table() const override;

  // One training example. Ok (learned), Empty (no class confident enough), BadData.
  Status learn(const TrainingExample& example);
  // Direct update of one model (ground tools, tests): slopes in degrees.
  Status learn_one(std::int32_t terrain_class, SlipAxis axis, double pitch_deg, double roll_deg, double slip_pct,
                   double weight = 1.0);
  SlipAxisPrediction predict(std::int32_t terrain_class, double pitch_deg, double roll_deg, SlipAxis axis) const;
  // All enabled axes for one class (the SlipPrediction's known flag: every enabled axis valid).
  SlipPrediction predict_all(std::int32_t terrain_class, double pitch_deg, double roll_deg) const;

  // Model file: encode into / decode from a caller buffer (no allocation), or a file (stdio).
  Status encode(std::uint8_t* buffer, std::size_t capacity, std::size_t& size) const;
  Status decode(const std::uint8_t* data, std::size_t size);
  Status save(const char* path) const;
  Status load(const char* path);
  std::size_t max_file_bytes() const;
  const char* last_error() const { return error_; }

  const Lwpr& model(std::int32_t terrain_class, SlipAxis axis) const;
  std::uint64_t learned() const { return learned_; }
  std::uint64_t rejected() const { return rejected_; }
  std::size_t total_fields() const;
  std::int32_t full_models() const;

 protected:
  Status on_init(const InitContext& ctx) override;
  void on_step(const CycleContext& ctx) override;

 private:
  Lwpr& at(std::int32_t c, int a) { return models_[c * kSlipAxes + a]; }
  const Lwpr& at(std::int32_t c, int a) const { return models_[c * kSlipAxes + a]; }
  void set_error(const char* fmt, ...) const __attribute__((format(printf, 2, 3)));
  void note_full(std::int32_t c, int a);

  SlipRegressorConfig config_;
  Lwpr models_[kMaxTerrainClasses * kSlipAxes];
  bool full_reported_[kMaxTerrainClasses * kSlipAxes] = {};
  std::uint8_t* file_buffer_ = nullptr;
  std::size_t file_capacity_ = 0;
  mutable char error_[160] = {};
  std::uint64_t learned_ = 0, rejected_ = 0;
  ChannelId ch_learned_ = kInvalidChannel, ch_fields_ = kInvalidChannel, ch_full_ = kInvalidChannel;
};

}  // namespace slipnav
