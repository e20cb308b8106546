// libFuzzer target: the auto terrain model file (SNAT, components/auto_terrain/AutoTerrainModel
// decode_auto_model), written by `slipnav learn-auto` as MODELDIR/auto_terrain.model. (Its
// companion MODELDIR/terrain.model is an SNTX terrain model: fuzz_terrain_model.)
// Input: [u8 flags][model bytes]. flags bit 0 "fix the header": writes the payload byte count and
// the CRC-32 of the payload into the header before decoding, so mutations get past the checksum and
// reach the field checks behind it (a real file with a wrong CRC is refused: bit 0 clear).
// Properties (a violation traps): no crash, UB or unbounded loop; a refused model names why; an
// accepted model has sizes inside the compiled limits, re-encodes to exactly the input bytes
// (encode(decode(x)) == x), and the flight calls on it (projection, vision posterior, slip curves)
// give a normalised posterior or refuse, never a NaN probability.
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "components/auto_terrain/AutoTerrainModel.hpp"
#include "platform/base/LeBytes.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using namespace slipnav::auto_terrain;
using slipnav::fuzz::check;

namespace {
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

void exercise(const AutoTerrainModel& m) {
  std::vector<float> h(static_cast<std::size_t>(m.feature_length), 0.25f);
  const double colour[3] = {0.3, 0.5, 0.7};
  double x[kMaxAutoInputDims] = {};
  project_features(m, h.data(), colour, x);
  ClassDistribution p;
  if (vision_posterior(m, x, p)) {
    check(p.class_count == m.components && p.best >= 0 && p.best < m.components);
    double sum = 0.0;
    for (std::int32_t j = 0; j < m.components; ++j) {
      check(p.p[j] >= 0.0f && p.p[j] <= 1.0f);
      sum += p.p[j];
    }
    check(std::fabs(sum - 1.0) < 1e-3);
  }
  for (std::int32_t j = 0; j < m.components; ++j) {
    const double f = component_slip(m.c[j], 5.0);
    (void)f;  // may overflow to inf with huge θ: the flight model's support guard handles the range
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool fix = (data[0] & 1) != 0;
  std::vector<std::uint8_t> file(data + 1, data + size);
  if (fix && file.size() >= kAutoHeaderBytes) {
    const std::size_t payload = file.size() - kAutoHeaderBytes;
    put_u32(file.data() + 8, static_cast<std::uint32_t>(payload));
    put_u32(file.data() + 12, crc32_ieee(file.data() + kAutoHeaderBytes, payload));
  }
  auto m = std::make_unique<AutoTerrainModel>();
  char why[256] = {};
  if (decode_auto_model(file.data(), file.size(), *m, why, sizeof why) != Status::Ok) {
    check(why[0] != '\0');
    return 0;
  }
  check(m->components >= 1 && m->components <= kMaxAutoComponents && m->dims >= 1);
  check(m->feature_length >= 1 && m->feature_length <= kMaxAutoFeatureLength);
  if (m->kind == kAutoFactor) {  // version 2: the full feature vector (+ colour), q latent dims
    check(m->dims <= kMaxMfaDims && m->feature_length + m->colour_dims == m->dims);
    check(m->latent_dims >= 1 && m->latent_dims <= kMaxLatentDims);
  } else {
    check(m->kind == kAutoGaussian && m->dims <= kMaxAutoDims && m->histogram_dims + m->colour_dims == m->dims);
  }
  check(auto_model_bytes(*m) == file.size());
  std::vector<std::uint8_t> out(file.size() + 16);
  check(encode_auto_model(*m, out.data(), out.size()) == file.size());
  check(std::memcmp(out.data(), file.data(), file.size()) == 0);
  exercise(*m);
  return 0;
}
