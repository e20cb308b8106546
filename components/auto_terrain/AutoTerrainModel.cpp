#include "components/auto_terrain/AutoTerrainModel.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "platform/base/LeBytes.hpp"

namespace slipnav::auto_terrain {

namespace {

constexpr double kLog2Pi = 1.8378770664093453;

double logistic(double z) { return 1.0 / (1.0 + std::exp(-z)); }

void say(char* why, std::size_t len, const char* msg) {
  if (why != nullptr && len > 0) std::snprintf(why, len, "auto terrain model: %s", msg);
}

// Every refusal of decode_auto_model and load_auto_model: the message, and an empty model (components = 0) whatever
// the caller's object held before, so a refused file never leaves a half-decoded model behind.
Status refuse(AutoTerrainModel& m, char* why, std::size_t why_len, const char* msg, Status s = Status::BadData) {
  m.components = 0;
  say(why, why_len, msg);
  return s;
}

bool sizes_valid(std::int64_t k, std::int64_t d, std::int64_t l, std::int64_t h, std::int64_t c) {
  return k >= 1 && k <= kMaxAutoComponents && l >= 1 && l <= kMaxAutoFeatureLength && h >= 0 &&
         h <= kMaxHistogramDims && (c == 0 || c == 3) && d == h + c && d >= 1 && d <= kMaxAutoDims;
}

std::size_t payload_bytes(std::int64_t k, std::int64_t d, std::int64_t l, std::int64_t h) {
  const std::int64_t per_component = 1 + d + d * d + kSlipBasis + 3;
  return static_cast<std::size_t>(5 * 4 + 8 * (l + h * l + 2 * d + k * per_component));
}

bool factor_sizes_valid(std::int64_t k, std::int64_t d, std::int64_t l, std::int64_t c, std::int64_t q) {
  return k >= 1 && k <= kMaxAutoComponents && l >= 1 && (c == 0 || c == 3) && d == l + c && d <= kMaxMfaDims && q >= 1 &&
         q <= kMaxLatentDims;
}

std::size_t factor_payload_bytes(std::int64_t k, std::int64_t d, std::int64_t q) {
  const std::int64_t per_component = 1 + d * (2 + q) + kSlipBasis + 3;
  return static_cast<std::size_t>(5 * 4 + 8 * (2 * d + k * per_component));
}

// Every decoded value is checked where it is read: non-finite numbers are refused.
bool slip_part_valid(const AutoComponent& c) {
  if (!std::isfinite(c.log_weight) || !std::isfinite(c.sigma_pct) || !(c.sigma_pct > 0.0)) return false;
  if (!std::isfinite(c.pitch_lo_deg) || !std::isfinite(c.pitch_hi_deg) || c.pitch_lo_deg > c.pitch_hi_deg) return false;
  for (int k = 0; k < kSlipBasis; ++k) {
    if (!std::isfinite(c.theta[k])) return false;
  }
  return true;
}

bool component_valid(const AutoComponent& c, std::int32_t d) {
  if (!slip_part_valid(c)) return false;
  for (std::int32_t r = 0; r < d; ++r) {
    if (!std::isfinite(c.mean[r]) || !(c.chol[r * d + r] > 0.0)) return false;
    for (std::int32_t q = 0; q < d; ++q) {
      if (!std::isfinite(c.chol[r * d + q])) return false;
    }
  }
  return true;
}

}  // namespace

void slip_basis(double y, double out[kSlipBasis]) {
  out[0] = 1.0;
  out[1] = y / 10.0;
  out[2] = logistic((y - 4.0) / 3.0);
  out[3] = logistic((y - 10.0) / 3.0);
  out[4] = logistic((y - 16.0) / 3.0);
}

double component_slip(const AutoComponent& c, double pitch_deg) {
  double y = pitch_deg < c.pitch_lo_deg ? c.pitch_lo_deg : pitch_deg;
  y = y > c.pitch_hi_deg ? c.pitch_hi_deg : y;
  double b[kSlipBasis];
  slip_basis(y, b);
  double f = 0.0;
  for (int k = 0; k < kSlipBasis; ++k) f += c.theta[k] * b[k];
  return f;
}

void patch_mean_colour(const ConstImageU8& patch, double out[3]) {
  double sum[3] = {0, 0, 0};
  const std::int32_t ch = patch.channels == 3 ? 3 : 1;
  for (std::int32_t y = 0; y < patch.height; ++y) {
    const std::uint8_t* row = patch.data + static_cast<std::size_t>(y) * static_cast<std::size_t>(patch.stride);
    for (std::int32_t x = 0; x < patch.width; ++x) {
      for (std::int32_t c = 0; c < ch; ++c) sum[c] += row[x * patch.channels + c];
    }
  }
  const double n = static_cast<double>(patch.width) * static_cast<double>(patch.height) * 255.0;
  for (int c = 0; c < 3; ++c) out[c] = n > 0.0 ? sum[ch == 3 ? c : 0] / n : 0.0;
}

void project_features(const AutoTerrainModel& m, const float* h, const double colour[3], double* x) {
  if (m.kind == kAutoFactor) {  // the full vector, standardised
    for (std::int32_t i = 0; i < m.feature_length; ++i) x[i] = m.input_scale[i] * (static_cast<double>(h[i]) - m.input_offset[i]);
    for (std::int32_t c = 0; c < m.colour_dims; ++c) {
      const std::int32_t r = m.feature_length + c;
      x[r] = m.input_scale[r] * (colour[c] - m.input_offset[r]);
    }
    return;
  }
  for (std::int32_t r = 0; r < m.histogram_dims; ++r) {
    const double* p = &m.projection[static_cast<std::size_t>(r) * static_cast<std::size_t>(m.feature_length)];
    double s = 0.0;
    for (std::int32_t i = 0; i < m.feature_length; ++i) s += p[i] * (static_cast<double>(h[i]) - m.feature_mean[i]);
    x[r] = m.scale[r] * (s - m.offset[r]);
  }
  for (std::int32_t c = 0; c < m.colour_dims; ++c) {
    const std::int32_t r = m.histogram_dims + c;
    x[r] = m.scale[r] * (colour[c] - m.offset[r]);
  }
}

bool factor_prepare(AutoTerrainModel& m) {
  const std::int32_t d = m.dims, q = m.latent_dims;
  if (m.kind != kAutoFactor || q < 1 || q > kMaxLatentDims || d < 1 || d > kMaxMfaDims) return false;
  for (std::int32_t j = 0; j < m.components; ++j) {
    FactorComponent& f = m.f[j];
    double mm[kMaxLatentDims * kMaxLatentDims] = {};
    double log_det = 0.0;
    for (std::int32_t r = 0; r < d; ++r) {
      if (!(f.psi[r] > 0.0) || !std::isfinite(f.psi[r])) return false;
      log_det += std::log(f.psi[r]);
      const double* w = &f.loadings[r * q];
      for (std::int32_t a = 0; a < q; ++a) {
        for (std::int32_t b = 0; b <= a; ++b) mm[a * q + b] += w[a] * w[b] / f.psi[r];
      }
    }
    for (std::int32_t a = 0; a < q; ++a) mm[a * q + a] += 1.0;
    for (std::int32_t a = 0; a < q; ++a) {  // Cholesky of the q x q matrix, lower triangle
      for (std::int32_t b = 0; b <= a; ++b) {
        double s = mm[a * q + b];
        for (std::int32_t k = 0; k < b; ++k) s -= f.m_chol[a * q + k] * f.m_chol[b * q + k];
        if (a == b) {
          if (!(s > 0.0) || !std::isfinite(s)) return false;
          f.m_chol[a * q + a] = std::sqrt(s);
          log_det += 2.0 * std::log(f.m_chol[a * q + a]);
        } else {
          f.m_chol[a * q + b] = s / f.m_chol[b * q + b];
        }
      }
    }
    f.log_det = log_det;
    if (!std::isfinite(log_det)) return false;
  }
  return true;
}

namespace {

// Woodbury: (x−μ)ᵀ Σ⁻¹ (x−μ) = eᵀ Ψ⁻¹ e − |L⁻¹ Wᵀ Ψ⁻¹ e|², M = L Lᵀ.
double factor_log_density(const AutoTerrainModel& m, std::int32_t j, const double* x) {
  const FactorComponent& f = m.f[j];
  const std::int32_t d = m.dims, q = m.latent_dims;
  double u[kMaxLatentDims] = {};
  double a = 0.0;
  for (std::int32_t r = 0; r < d; ++r) {
    const double e = x[r] - f.mean[r];
    const double p = e / f.psi[r];
    a += e * p;
    for (std::int32_t k = 0; k < q; ++k) u[k] += f.loadings[r * q + k] * p;
  }
  double b = 0.0;
  for (std::int32_t k = 0; k < q; ++k) {  // forward substitution L v = u
    double s = u[k];
    for (std::int32_t t = 0; t < k; ++t) s -= f.m_chol[k * q + t] * u[t];
    u[k] = s / f.m_chol[k * q + k];
    b += u[k] * u[k];
  }
  return -0.5 * (d * kLog2Pi + a - b + f.log_det);
}

}  // namespace

double component_log_density(const AutoTerrainModel& m, std::int32_t j, const double* x) {
  if (m.kind == kAutoFactor) return factor_log_density(m, j, x);
  const AutoComponent& c = m.c[j];
  const std::int32_t d = m.dims;
  double u[kMaxAutoDims];
  double maha = 0.0, log_det = 0.0;
  for (std::int32_t r = 0; r < d; ++r) {  // forward substitution C u = x − μ
    double s = x[r] - c.mean[r];
    for (std::int32_t q = 0; q < r; ++q) s -= c.chol[r * d + q] * u[q];
    u[r] = s / c.chol[r * d + r];
    maha += u[r] * u[r];
    log_det += std::log(c.chol[r * d + r]);
  }
  return -0.5 * (d * kLog2Pi + maha) - log_det;
}

bool vision_posterior(const AutoTerrainModel& m, const double* x, ClassDistribution& out) {
  out = ClassDistribution{};
  for (std::int32_t r = 0; r < m.dims; ++r) {
    if (!std::isfinite(x[r])) return false;
  }
  double lp[kMaxAutoComponents];
  double top = -1e300;
  for (std::int32_t j = 0; j < m.components; ++j) {
    lp[j] = m.c[j].log_weight + component_log_density(m, j, x);
    top = lp[j] > top ? lp[j] : top;
  }
  double sum = 0.0;
  for (std::int32_t j = 0; j < m.components; ++j) {
    lp[j] = std::exp(lp[j] - top);
    sum += lp[j];
  }
  if (!(sum > 0.0) || !std::isfinite(sum)) return false;
  out.class_count = m.components;
  for (std::int32_t j = 0; j < m.components; ++j) out.p[j] = static_cast<float>(lp[j] / sum);
  out.best = 0;
  for (std::int32_t j = 1; j < m.components; ++j) {
    if (out.p[j] > out.p[out.best]) out.best = j;
  }
  out.confidence = out.p[out.best];
  return true;
}

std::size_t auto_model_bytes(const AutoTerrainModel& m) {
  if (m.kind == kAutoFactor) return kAutoHeaderBytes + factor_payload_bytes(m.components, m.dims, m.latent_dims);
  return kAutoHeaderBytes + payload_bytes(m.components, m.dims, m.feature_length, m.histogram_dims);
}

namespace {

void put_slip_part(ByteWriter& p, const AutoComponent& c) {
  for (int k = 0; k < kSlipBasis; ++k) p.f64(c.theta[k]);
  p.f64(c.sigma_pct);
  p.f64(c.pitch_lo_deg);
  p.f64(c.pitch_hi_deg);
}

void get_slip_part(ByteReader& p, AutoComponent& c) {
  for (int q = 0; q < kSlipBasis; ++q) c.theta[q] = p.f64();
  c.sigma_pct = p.f64();
  c.pitch_lo_deg = p.f64();
  c.pitch_hi_deg = p.f64();
}

std::size_t seal(std::uint8_t* out, std::size_t total, std::uint32_t version, const ByteWriter& p) {
  ByteWriter h(out, kAutoHeaderBytes);
  const std::uint8_t magic[4] = {'S', 'N', 'A', 'T'};
  h.bytes(magic, sizeof magic);
  h.u32(version);
  h.u32(static_cast<std::uint32_t>(total - kAutoHeaderBytes));
  h.u32(crc32_ieee(out + kAutoHeaderBytes, total - kAutoHeaderBytes));
  return p.overflow() || p.size() != total - kAutoHeaderBytes || h.overflow() ? 0 : total;
}

std::size_t encode_factor(const AutoTerrainModel& m, std::uint8_t* out, std::size_t capacity) {
  if (!factor_sizes_valid(m.components, m.dims, m.feature_length, m.colour_dims, m.latent_dims)) return 0;
  const std::size_t total = auto_model_bytes(m);
  if (out == nullptr || total > capacity) return 0;
  const std::int32_t d = m.dims, q = m.latent_dims;
  ByteWriter p(out + kAutoHeaderBytes, total - kAutoHeaderBytes);
  p.u32(static_cast<std::uint32_t>(m.components));
  p.u32(static_cast<std::uint32_t>(d));
  p.u32(static_cast<std::uint32_t>(m.feature_length));
  p.u32(static_cast<std::uint32_t>(m.colour_dims));
  p.u32(static_cast<std::uint32_t>(q));
  for (std::int32_t r = 0; r < d; ++r) p.f64(m.input_offset[r]);
  for (std::int32_t r = 0; r < d; ++r) p.f64(m.input_scale[r]);
  for (std::int32_t j = 0; j < m.components; ++j) {
    const FactorComponent& f = m.f[j];
    p.f64(m.c[j].log_weight);
    for (std::int32_t r = 0; r < d; ++r) p.f64(f.mean[r]);
    for (std::int32_t i = 0; i < d * q; ++i) p.f64(f.loadings[i]);
    for (std::int32_t r = 0; r < d; ++r) p.f64(f.psi[r]);
    put_slip_part(p, m.c[j]);
  }
  return seal(out, total, kAutoModelVersionFactor, p);
}

// Version 2 payload after the header (size and CRC already checked).
Status decode_factor(ByteReader& p, std::uint32_t payload, AutoTerrainModel& m, char* why, std::size_t why_len) {
  const std::int64_t k = p.u32(), d = p.u32(), l = p.u32(), col = p.u32(), q = p.u32();
  if (!factor_sizes_valid(k, d, l, col, q) || factor_payload_bytes(k, d, q) != payload) {
    return refuse(m, why, why_len, "sizes out of range or inconsistent with the payload");
  }
  m.kind = kAutoFactor;
  m.components = static_cast<std::int32_t>(k);
  m.dims = static_cast<std::int32_t>(d);
  m.feature_length = static_cast<std::int32_t>(l);
  m.histogram_dims = 0;
  m.colour_dims = static_cast<std::int32_t>(col);
  m.latent_dims = static_cast<std::int32_t>(q);
  bool finite = true;
  for (std::int64_t r = 0; r < d; ++r) finite = std::isfinite(m.input_offset[r] = p.f64()) && finite;
  for (std::int64_t r = 0; r < d; ++r) finite = std::isfinite(m.input_scale[r] = p.f64()) && finite;
  for (std::int64_t j = 0; j < k; ++j) {
    AutoComponent& c = m.c[j];
    FactorComponent& f = m.f[j];
    c = AutoComponent{};
    c.log_weight = p.f64();
    for (std::int64_t r = 0; r < d; ++r) finite = std::isfinite(f.mean[r] = p.f64()) && finite;
    for (std::int64_t i = 0; i < d * q; ++i) finite = std::isfinite(f.loadings[i] = p.f64()) && finite;
    for (std::int64_t r = 0; r < d; ++r) f.psi[r] = p.f64();
    get_slip_part(p, c);
    finite = slip_part_valid(c) && finite;
  }
  if (!finite || !factor_prepare(m)) {
    return refuse(m, why, why_len, "non-finite values, a non-positive noise variance psi or sigma");
  }
  return Status::Ok;
}

}  // namespace

std::size_t encode_auto_model(const AutoTerrainModel& m, std::uint8_t* out, std::size_t capacity) {
  if (m.kind == kAutoFactor) return encode_factor(m, out, capacity);
  if (m.kind != kAutoGaussian) return 0;
  if (!sizes_valid(m.components, m.dims, m.feature_length, m.histogram_dims, m.colour_dims)) return 0;
  const std::size_t total = auto_model_bytes(m);
  if (out == nullptr || total > capacity) return 0;
  const std::int32_t d = m.dims, l = m.feature_length;
  ByteWriter p(out + kAutoHeaderBytes, total - kAutoHeaderBytes);
  p.u32(static_cast<std::uint32_t>(m.components));
  p.u32(static_cast<std::uint32_t>(d));
  p.u32(static_cast<std::uint32_t>(l));
  p.u32(static_cast<std::uint32_t>(m.histogram_dims));
  p.u32(static_cast<std::uint32_t>(m.colour_dims));
  for (std::int32_t i = 0; i < l; ++i) p.f64(m.feature_mean[i]);
  for (std::int32_t i = 0; i < m.histogram_dims * l; ++i) p.f64(m.projection[i]);
  for (std::int32_t r = 0; r < d; ++r) p.f64(m.offset[r]);
  for (std::int32_t r = 0; r < d; ++r) p.f64(m.scale[r]);
  for (std::int32_t j = 0; j < m.components; ++j) {
    const AutoComponent& c = m.c[j];
    p.f64(c.log_weight);
    for (std::int32_t r = 0; r < d; ++r) p.f64(c.mean[r]);
    for (std::int32_t i = 0; i < d * d; ++i) p.f64(c.chol[i]);
    put_slip_part(p, c);
  }
  return seal(out, total, kAutoModelVersion, p);
}

Status decode_auto_model(const std::uint8_t* bytes, std::size_t n, AutoTerrainModel& m, char* why,
                         std::size_t why_len) {
  if (bytes == nullptr || n < kAutoHeaderBytes + 20) return refuse(m, why, why_len, "truncated (shorter than its header)");
  if (bytes[0] != 'S' || bytes[1] != 'N' || bytes[2] != 'A' || bytes[3] != 'T') {
    return refuse(m, why, why_len, "not an auto terrain model file (magic)");
  }
  ByteReader p(bytes + 4, n - 4);
  const std::uint32_t version = p.u32(), payload = p.u32(), crc = p.u32();
  if (version != kAutoModelVersion && version != kAutoModelVersionFactor) {
    char msg[96];
    std::snprintf(msg, sizeof msg, "version %u, this software reads versions %u and %u", version, kAutoModelVersion,
                  kAutoModelVersionFactor);
    return refuse(m, why, why_len, msg, Status::VersionMismatch);
  }
  if (static_cast<std::size_t>(payload) + kAutoHeaderBytes != n) {
    return refuse(m, why, why_len, "truncated (file size differs from its header)");
  }
  const std::uint32_t computed = crc32_ieee(bytes + kAutoHeaderBytes, payload);
  if (computed != crc) {
    char msg[96];
    std::snprintf(msg, sizeof msg, "checksum mismatch (stored %08x, computed %08x)", crc, computed);
    return refuse(m, why, why_len, msg, Status::ChecksumMismatch);
  }
  m.kind = kAutoGaussian;
  m.latent_dims = 0;
  if (version == kAutoModelVersionFactor) return decode_factor(p, payload, m, why, why_len);
  const std::int64_t k = p.u32(), d = p.u32(), l = p.u32(), h = p.u32(), col = p.u32();
  if (!sizes_valid(k, d, l, h, col) || payload_bytes(k, d, l, h) != payload) {
    return refuse(m, why, why_len, "sizes out of range or inconsistent with the payload");
  }
  m.components = static_cast<std::int32_t>(k);
  m.dims = static_cast<std::int32_t>(d);
  m.feature_length = static_cast<std::int32_t>(l);
  m.histogram_dims = static_cast<std::int32_t>(h);
  m.colour_dims = static_cast<std::int32_t>(col);
  bool finite = true;
  for (std::int64_t i = 0; i < l; ++i) finite = std::isfinite(m.feature_mean[i] = p.f64()) && finite;
  for (std::int64_t i = 0; i < h * l; ++i) finite = std::isfinite(m.projection[i] = p.f64()) && finite;
  for (std::int64_t r = 0; r < d; ++r) finite = std::isfinite(m.offset[r] = p.f64()) && finite;
  for (std::int64_t r = 0; r < d; ++r) finite = std::isfinite(m.scale[r] = p.f64()) && finite;
  bool components_ok = true;
  for (std::int64_t j = 0; j < k; ++j) {
    AutoComponent& c = m.c[j];
    c = AutoComponent{};
    c.log_weight = p.f64();
    for (std::int64_t r = 0; r < d; ++r) c.mean[r] = p.f64();
    for (std::int64_t i = 0; i < d * d; ++i) c.chol[i] = p.f64();
    get_slip_part(p, c);
    components_ok = components_ok && component_valid(c, m.dims);
  }
  if (!finite || !components_ok) {
    return refuse(m, why, why_len, "non-finite values, a non-positive covariance factor or sigma");
  }
  return Status::Ok;
}

Status load_auto_model(const char* path, std::uint8_t* buf, std::size_t capacity, AutoTerrainModel& m, char* why,
                       std::size_t why_len) {
  std::FILE* f = path != nullptr ? std::fopen(path, "rb") : nullptr;
  if (f == nullptr) {
    return refuse(m, why, why_len, "cannot open the file", Status::IoError);
  }
  const std::size_t n = std::fread(buf, 1, capacity, f);
  const bool more = n == capacity && std::fgetc(f) != EOF;
  const bool read_error = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || read_error) {
    return refuse(m, why, why_len, "read error", Status::IoError);
  }
  if (more) {
    return refuse(m, why, why_len, "larger than the largest model this software accepts", Status::CapacityExceeded);
  }
  return decode_auto_model(buf, n, m, why, why_len);
}

}  // namespace slipnav::auto_terrain
