#include "components/slip_regressor/SlipRegressor.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "platform/base/Assert.hpp"

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {slip_model_event::kModelFull, Severity::Warning, "slip_regressor.model_full", {"class", "axis", "fields"}},
    {slip_model_event::kModelRejected, Severity::Error, "slip_regressor.model_rejected", {"status"}},
    {slip_model_event::kExampleRejected, Severity::Warning, "slip_regressor.example_rejected", {"reason"}},
};
}  // namespace

EventTable SlipRegressor::event_table() const { return slipnav::event_table(kEvents); }

namespace {
constexpr double kRadToDeg = 57.29577951308232;
constexpr std::size_t kHeaderBytes = 4 * 4;   // magic, version, payload bytes, reserved
constexpr std::size_t kConfigBytes = 4 * 4 + 8;  // class_count, axis mask, assignment, max_fields, min P
}  // namespace

void SlipRegressor::set_error(const char* fmt, ...) const {
  va_list args;
  va_start(args, fmt);
  // clang-analyzer-valist.Uninitialized is a false positive here: va_start above initialises it.
  // NOLINTNEXTLINE(clang-analyzer-valist.Uninitialized)
  const int written = std::vsnprintf(error_, sizeof(error_), fmt, args);
  va_end(args);
  if (written < 0) std::snprintf(error_, sizeof(error_), "slip model refused (its message could not be formatted)");
}

Status SlipRegressor::on_init(const InitContext& ctx) {
  error_[0] = '\0';
  if (config_.class_count < 1 || config_.class_count > kMaxTerrainClasses || config_.max_fields == 0 ||
      config_.max_fields > 100000 || !(config_.min_class_probability >= 0.0f && config_.min_class_probability <= 1.0f)) {
    set_error("slip model: invalid configuration");
    return Status::InvalidArgument;
  }
  LwprConfig lc = config_.lwpr;
  lc.n_in = 2;
  for (std::int32_t c = 0; c < config_.class_count; ++c) {
    for (int a = 0; a < kSlipAxes; ++a) {
      if (!config_.axis_enabled[a]) continue;
      const Status s = at(c, a).init(lc, *ctx.arena, config_.max_fields);
      if (!ok(s)) {
        set_error("slip model: cannot reserve fields for class %lld axis %lld", static_cast<long long>(c), static_cast<long long>(a));
        return s;
      }
      const double margin[2] = {config_.support_margin_deg, config_.support_margin_deg};
      at(c, a).set_support_guard(config_.support_sigmas, margin);
    }
  }
  file_capacity_ = max_file_bytes();
  file_buffer_ = ctx.arena->take<std::uint8_t>(file_capacity_);
  if (file_buffer_ == nullptr) {
    set_error("slip model: cannot reserve the %lld-byte file buffer", static_cast<long long>(file_capacity_));
    return Status::CapacityExceeded;
  }
  ch_learned_ = add_channel("examples_learned", "count");
  ch_fields_ = add_channel("receptive_fields", "count");
  ch_full_ = add_channel("full_models", "count");
  if (config_.model_path != nullptr) {
    const Status s = load(config_.model_path);
    if (s == Status::IoError && config_.missing_model_ok) return Status::Ok;  // start empty
    if (!ok(s)) {
      std::fprintf(stderr, "slipnav: %s\n", error_);
      emit(Severity::Error, slip_model_event::kModelRejected, static_cast<std::int64_t>(s));
      return s;
    }
  }
  return Status::Ok;
}

void SlipRegressor::on_step(const CycleContext&) {
  publish(ch_learned_, static_cast<double>(learned_));
  publish(ch_fields_, static_cast<double>(total_fields()));
  publish(ch_full_, static_cast<double>(full_models()));
}

const Lwpr& SlipRegressor::model(std::int32_t c, SlipAxis axis) const {
  SLIPNAV_ASSERT(c >= 0 && c < config_.class_count, c, config_.class_count);
  return at(c, static_cast<int>(axis));
}

std::size_t SlipRegressor::total_fields() const {
  std::size_t n = 0;
  for (std::int32_t c = 0; c < config_.class_count; ++c) {
    for (int a = 0; a < kSlipAxes; ++a) n += config_.axis_enabled[a] ? at(c, a).field_count() : 0;
  }
  return n;
}

std::int32_t SlipRegressor::full_models() const {
  std::int32_t n = 0;
  for (std::int32_t c = 0; c < config_.class_count; ++c) {
    for (int a = 0; a < kSlipAxes; ++a) n += (config_.axis_enabled[a] && at(c, a).full()) ? 1 : 0;
  }
  return n;
}

void SlipRegressor::note_full(std::int32_t c, int a) {
  const int i = c * kSlipAxes + a;
  if (at(c, a).full() && !full_reported_[i]) {
    full_reported_[i] = true;
    emit(Severity::Warning, slip_model_event::kModelFull, c, a, static_cast<std::int64_t>(at(c, a).field_count()));
  }
}

Status SlipRegressor::learn_one(std::int32_t c, SlipAxis axis, double pitch_deg, double roll_deg, double slip_pct,
                                double weight) {
  const int a = static_cast<int>(axis);
  if (c < 0 || c >= config_.class_count || a < 0 || a >= kSlipAxes || !config_.axis_enabled[a]) {
    ++rejected_;
    return Status::InvalidArgument;
  }
  const double x[2] = {pitch_deg, roll_deg};
  const Status s = at(c, a).update(x, slip_pct, weight);
  if (!ok(s)) {
    ++rejected_;
    return s;
  }
  note_full(c, a);
  return Status::Ok;
}

Status SlipRegressor::learn(const TrainingExample& ex) {
  if (!initialized()) return Status::NotInitialized;
  bool finite = std::isfinite(ex.pitch_rad) && std::isfinite(ex.roll_rad) && ex.classes.valid() &&
                ex.classes.class_count <= kMaxTerrainClasses && ex.classes.best < ex.classes.class_count;
  for (int a = 0; a < kSlipAxes; ++a) finite = finite && (!config_.axis_enabled[a] || std::isfinite(ex.slip_pct[a]));
  if (!finite) {
    ++rejected_;
    emit(Severity::Warning, slip_model_event::kExampleRejected, 1);
    return Status::BadData;
  }
  const double x[2] = {ex.pitch_rad * kRadToDeg, ex.roll_rad * kRadToDeg};
  const std::int32_t classes = ex.classes.class_count < config_.class_count ? ex.classes.class_count : config_.class_count;
  bool any = false;
  for (std::int32_t c = 0; c < classes; ++c) {
    const float p = ex.classes.p[c];
    double weight = 1.0;
    if (config_.assignment == SlipRegressorConfig::Assignment::WinnerTakeAll) {
      if (c != ex.classes.best || p < config_.min_class_probability) continue;
    } else {
      if (!(p >= config_.min_class_probability) || !(p > 0.0f)) continue;
      weight = p > 1.0f ? 1.0 : static_cast<double>(p);
    }
    for (int a = 0; a < kSlipAxes; ++a) {
      if (!config_.axis_enabled[a]) continue;
      if (ok(at(c, a).update(x, ex.slip_pct[a], weight))) note_full(c, a);
    }
    any = true;
  }
  if (!any) {
    ++rejected_;
    return Status::Empty;
  }
  ++learned_;
  return Status::Ok;
}

SlipAxisPrediction SlipRegressor::predict(std::int32_t c, double pitch_deg, double roll_deg, SlipAxis axis) const {
  SlipAxisPrediction out;
  const int a = static_cast<int>(axis);
  if (!initialized() || c < 0 || c >= config_.class_count || a < 0 || a >= kSlipAxes || !config_.axis_enabled[a]) return out;
  const double x[2] = {pitch_deg, roll_deg};
  const LwprPrediction p = at(c, a).predict(x);
  out.valid = p.valid;
  if (p.valid) {
    out.slip_pct = p.value;
    out.sigma_pct = p.confidence;
  }
  return out;
}

SlipPrediction SlipRegressor::predict_all(std::int32_t c, double pitch_deg, double roll_deg) const {
  SlipPrediction out;
  bool known = true, any = false;
  for (int a = 0; a < kSlipAxes; ++a) {
    if (!config_.axis_enabled[a]) continue;
    const SlipAxisPrediction p = predict(c, pitch_deg, roll_deg, static_cast<SlipAxis>(a));
    any = true;
    known = known && p.valid;
    out.slip_pct[a] = p.slip_pct;
    out.sigma_pct[a] = p.sigma_pct;
  }
  out.known = any && known;
  return out;
}

// ---- model file -----------------------------------------------------------------------------
// [u32 magic "SNSR"][u32 version][u32 payload bytes][u32 reserved 0]
// payload: [u32 class_count][u32 axis mask][u32 assignment][u32 max_fields][f64 min P]
//          then for every class c, axis a enabled: [u32 c][u32 a][Lwpr record]
// [u32 CRC-32 of everything before it]
std::size_t SlipRegressor::max_file_bytes() const {
  std::size_t models = 0;
  for (int a = 0; a < kSlipAxes; ++a) models += config_.axis_enabled[a] ? static_cast<std::size_t>(config_.class_count) : 0;
  return kHeaderBytes + kConfigBytes + models * (8 + Lwpr::serialized_bytes(config_.max_fields)) + 4;
}

Status SlipRegressor::encode(std::uint8_t* buffer, std::size_t capacity, std::size_t& size) const {
  size = 0;
  if (!initialized()) return Status::NotInitialized;
  ByteWriter w(buffer, capacity);
  w.u32(kSlipModelMagic);
  w.u32(kSlipModelVersion);
  w.u32(0);  // payload bytes, patched below
  w.u32(0);
  const std::size_t payload_start = w.size();
  std::uint32_t mask = 0;
  for (int a = 0; a < kSlipAxes; ++a) mask |= config_.axis_enabled[a] ? (1u << a) : 0u;
  w.u32(static_cast<std::uint32_t>(config_.class_count));
  w.u32(mask);
  w.u32(static_cast<std::uint32_t>(config_.assignment));
  w.u32(static_cast<std::uint32_t>(config_.max_fields));
  w.f64(static_cast<double>(config_.min_class_probability));
  for (std::int32_t c = 0; c < config_.class_count; ++c) {
    for (int a = 0; a < kSlipAxes; ++a) {
      if (!config_.axis_enabled[a]) continue;
      w.u32(static_cast<std::uint32_t>(c));
      w.u32(static_cast<std::uint32_t>(a));
      at(c, a).serialize(w);
    }
  }
  w.patch_u32(8, static_cast<std::uint32_t>(w.size() - payload_start));
  if (w.overflow()) return Status::CapacityExceeded;
  w.u32(crc32_ieee(buffer, w.size()));
  if (w.overflow()) return Status::CapacityExceeded;
  size = w.size();
  return Status::Ok;
}

Status SlipRegressor::decode(const std::uint8_t* data, std::size_t size) {
  if (!initialized() && file_buffer_ == nullptr) return Status::NotInitialized;
  error_[0] = '\0';
  if (size < kHeaderBytes + 4) {
    set_error("slip model refused: truncated (%lld bytes, the header alone needs %lld)", static_cast<long long>(size),
              static_cast<long long>(kHeaderBytes) + 4);
    return Status::BadData;
  }
  ByteReader hr(data, kHeaderBytes);
  const std::uint32_t magic = hr.u32();
  const std::uint32_t version = hr.u32();
  const std::uint32_t payload = hr.u32();
  if (magic != kSlipModelMagic) {
    set_error("slip model refused: not a slip model file (magic 0x%08llx)", static_cast<long long>(magic));
    return Status::BadData;
  }
  if (version != kSlipModelVersion) {
    set_error("slip model refused: version %lld, this software reads version %lld", static_cast<long long>(version),
              static_cast<long long>(kSlipModelVersion));
    return Status::VersionMismatch;
  }
  if (static_cast<std::size_t>(payload) + kHeaderBytes + 4 != size) {
    set_error("slip model refused: truncated or padded (%lld bytes, header says %lld)", static_cast<long long>(size),
              static_cast<long long>(payload) + static_cast<long long>(kHeaderBytes) + 4);
    return Status::BadData;
  }
  ByteReader cr(data + size - 4, 4);
  const std::uint32_t stored_crc = cr.u32();
  const std::uint32_t crc = crc32_ieee(data, size - 4);
  if (crc != stored_crc) {
    set_error("slip model refused: checksum mismatch (stored 0x%08llx, computed 0x%08llx)",
              static_cast<long long>(stored_crc), static_cast<long long>(crc));
    return Status::ChecksumMismatch;
  }
  ByteReader r(data + kHeaderBytes, payload);
  const std::uint32_t classes = r.u32();
  const std::uint32_t mask = r.u32();
  const std::uint32_t assignment = r.u32();
  (void)r.u32();  // max_fields of the writer (informative)
  const double min_p = r.f64();
  std::uint32_t want_mask = 0;
  for (int a = 0; a < kSlipAxes; ++a) want_mask |= config_.axis_enabled[a] ? (1u << a) : 0u;
  if (r.underflow() || classes != static_cast<std::uint32_t>(config_.class_count) || mask != want_mask ||
      assignment > 1 || !(min_p >= 0.0 && min_p <= 1.0)) {
    set_error("slip model refused: made for %lld classes / axis mask %lld, configured differently",
              static_cast<long long>(classes), static_cast<long long>(mask));
    return Status::BadData;
  }
  for (std::int32_t c = 0; c < config_.class_count; ++c) {
    for (int a = 0; a < kSlipAxes; ++a) {
      if (!config_.axis_enabled[a]) continue;
      const std::uint32_t fc = r.u32();
      const std::uint32_t fa = r.u32();
      const Status s = (r.underflow() || fc != static_cast<std::uint32_t>(c) || fa != static_cast<std::uint32_t>(a))
                           ? Status::BadData
                           : at(c, a).deserialize(r);
      if (!ok(s)) {
        for (std::int32_t k = 0; k < config_.class_count; ++k) {
          for (int b = 0; b < kSlipAxes; ++b) {
            if (config_.axis_enabled[b]) at(k, b).clear();
          }
        }
        set_error(s == Status::CapacityExceeded ? "slip model refused: class %lld axis %lld has more fields than configured"
                                                : "slip model refused: malformed model for class %lld axis %lld",
                  static_cast<long long>(c), static_cast<long long>(a));
        return s == Status::CapacityExceeded ? s : Status::BadData;
      }
      note_full(c, a);
    }
  }
  if (r.remaining() != 0) {
    for (std::int32_t k = 0; k < config_.class_count; ++k) {
      for (int b = 0; b < kSlipAxes; ++b) {
        if (config_.axis_enabled[b]) at(k, b).clear();
      }
    }
    set_error("slip model refused: %lld unexpected trailing bytes", static_cast<long long>(r.remaining()));
    return Status::BadData;
  }
  return Status::Ok;
}

Status SlipRegressor::save(const char* path) const {
  if (file_buffer_ == nullptr) return Status::NotInitialized;
  std::size_t size = 0;
  const Status s = encode(file_buffer_, file_capacity_, size);
  if (!ok(s)) return s;
  std::FILE* f = std::fopen(path, "wb");
  if (f == nullptr) {
    std::snprintf(error_, sizeof(error_), "slip model: cannot write %s", path);
    return Status::IoError;
  }
  const bool written = std::fwrite(file_buffer_, 1, size, f) == size;
  const bool closed = std::fclose(f) == 0;
  return written && closed ? Status::Ok : Status::IoError;
}

Status SlipRegressor::load(const char* path) {
  if (file_buffer_ == nullptr) return Status::NotInitialized;
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) {
    std::snprintf(error_, sizeof(error_), "slip model: cannot open %s", path);
    return Status::IoError;
  }
  const std::size_t n = std::fread(file_buffer_, 1, file_capacity_, f);
  const bool more = std::fgetc(f) != EOF;
  std::fclose(f);
  if (more) {
    set_error("slip model refused: larger than the %lld bytes this configuration can hold",
              static_cast<long long>(file_capacity_));
    return Status::BadData;
  }
  return decode(file_buffer_, n);
}

}  // namespace slipnav
