// Writes the binary seed inputs of fuzz_terrain_model, fuzz_slip_model and fuzz_auto_terrain_model (flags byte + a small,
// valid model file) into tests/fuzz/seeds/: `build/host/bin/fuzz_seed_writer tests/fuzz/seeds`.
// The text seeds there are copies of real files (README.md in seeds/ says which).
#include <cmath>
#include <memory>
#include <cstdio>
#include <string>
#include <vector>

#include "components/auto_terrain/AutoTerrainModel.hpp"
#include "components/slip_regressor/SlipRegressor.hpp"
#include "components/terrain/TerrainCascade.hpp"
#include "components/terrain/TerrainModel.hpp"
#include "platform/os/Clock.hpp"

using namespace slipnav;

namespace {
bool write(const std::string& path, std::uint8_t flags, const std::uint8_t* data, std::size_t n) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = std::fputc(flags, f) != EOF && std::fwrite(data, 1, n, f) == n;
  return std::fclose(f) == 0 && ok;
}

// A two-class gray cascade (mean, mean + histogram, all cheap blocks) around the tiny texton model.
bool cascade_seed(const std::string& dir, const std::vector<std::uint8_t>& texton) {
  terrain::CascadeMeta m;
  m.channels = 1;
  m.class_count = 2;
  m.stage_count = 3;
  const std::uint32_t blocks[3] = {terrain::kBlockMean, terrain::kBlockMean | terrain::kBlockHist,
                                   terrain::kAllCheapBlocks};
  for (int s = 0; s < 3; ++s) {
    terrain::CascadeStage& st = m.stages[s];
    st.blocks = blocks[s];
    st.length = terrain::cheap_length(blocks[s], 1);
    st.threshold = 0.1f * static_cast<float>(s + 1);
    st.cost_fixed_units = 1.0f;
    st.cost_units_per_pixel = 0.01f;
    for (int j = 0; j < st.length; ++j) {
      st.mean[j] = 0.1f * static_cast<float>(j % 3);
      st.inv_scale[j] = 1.0f;
      st.weight[j] = 0.5f * static_cast<float>(j % 2);
      st.weight[st.length + j] = -0.5f * static_cast<float>(j % 2);
    }
  }
  std::vector<std::uint8_t> bytes(terrain::cascade_file_bytes(m, texton.size()));
  if (terrain::serialise_cascade(m, texton.data(), texton.size(), bytes.data(), bytes.size()) != bytes.size()) {
    return false;
  }
  return write(dir + "/fuzz_terrain_cascade/tiny.sntc", 0, bytes.data(), bytes.size()) &&
         write(dir + "/fuzz_terrain_cascade/tiny-fixcrc.sntc", 3, bytes.data(), bytes.size());
}

bool terrain_seed(const std::string& dir) {
  terrain::ModelMeta m;
  m.features.channels = 1;
  m.features.lbp = 1;
  m.features.texton_count = 4;
  m.class_count = 2;
  std::snprintf(m.class_names[0], terrain::kClassNameBytes, "sand");
  std::snprintf(m.class_names[1], terrain::kClassNameBytes, "gravel");
  m.texton_count = 4;
  m.dim = 25;
  m.feature_length = m.features.feature_length();
  m.band_n[0] = 2;
  m.band_n[2] = 2;
  std::vector<std::int16_t> textons(100);
  for (std::size_t i = 0; i < textons.size(); ++i) textons[i] = static_cast<std::int16_t>(i * 37 % 200 - 100);
  std::vector<float> hist(static_cast<std::size_t>(4 * m.feature_length));
  for (std::size_t i = 0; i < hist.size(); ++i) hist[i] = static_cast<float>(i % 5) * 0.1f;
  const std::int32_t labels[4] = {0, 1, 0, 1};
  std::vector<std::uint8_t> bytes(terrain::model_file_bytes(m));
  if (terrain::serialise_model(m, textons.data(), hist.data(), labels, bytes.data(), bytes.size()) != bytes.size()) {
    return false;
  }
  return write(dir + "/fuzz_terrain_model/tiny.sntx", 0, bytes.data(), bytes.size()) &&
         write(dir + "/fuzz_terrain_model/tiny-fixcrc.sntx", 1, bytes.data(), bytes.size()) &&
         cascade_seed(dir, bytes);
}

bool slip_seed(const std::string& dir, std::uint8_t flags) {
  SlipRegressorConfig c;
  c.class_count = (flags & 2) ? 2 : 1;  // as fuzz_slip_config() in fuzz_slip_model.cpp
  c.max_fields = 8;
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  InitArena arena;
  SlipRegressor reg(c);
  if (!arena.reserve(1 << 20)) return false;
  InitContext ctx{&arena, &events, &telemetry, &clock, 3};
  if (reg.init(ctx) != Status::Ok) return false;
  for (int i = 0; i < 200; ++i) {
    const double pitch = -5.0 + 0.1 * i, roll = std::sin(0.3 * i) * 3.0;
    for (std::int32_t k = 0; k < c.class_count; ++k) {
      if (reg.learn_one(k, SlipAxis::X, pitch, roll, 2.0 + 1.5 * pitch * (k + 1)) != Status::Ok) return false;
      if (reg.learn_one(k, SlipAxis::Yaw, pitch, roll, 0.5 * roll) != Status::Ok) return false;
    }
  }
  std::vector<std::uint8_t> bytes(reg.max_file_bytes());
  std::size_t n = 0;
  if (reg.encode(bytes.data(), bytes.size(), n) != Status::Ok) return false;
  const std::string name = (flags & 2) ? "two-classes" : "one-class";
  return write(dir + "/fuzz_slip_model/" + name + ".snsr", flags, bytes.data(), n) &&
         write(dir + "/fuzz_slip_model/" + name + "-fixcrc.snsr", static_cast<std::uint8_t>(flags | 1), bytes.data(), n);
}
// Two components over a 4-value feature vector: 2 projection rows + mean colour (d = 5).
bool auto_seed(const std::string& dir) {
  auto m = std::make_unique<auto_terrain::AutoTerrainModel>();
  m->components = 2;
  m->feature_length = 4;
  m->histogram_dims = 2;
  m->colour_dims = 3;
  m->dims = 5;
  m->projection[0] = 1.0;
  m->projection[4 + 1] = 1.0;
  for (int r = 0; r < m->dims; ++r) m->scale[r] = 1.0 + 0.5 * r;
  for (int j = 0; j < 2; ++j) {
    auto_terrain::AutoComponent& c = m->c[j];
    c.log_weight = std::log(0.5);
    for (int r = 0; r < m->dims; ++r) {
      c.mean[r] = j == 0 ? -1.0 : 1.0;
      c.chol[r * m->dims + r] = 1.0 + 0.1 * j;
    }
    c.theta[0] = 5.0;
    c.theta[3] = 30.0 * j;
    c.sigma_pct = 2.0;
    c.pitch_lo_deg = -8.0;
    c.pitch_hi_deg = 18.0;
  }
  std::vector<std::uint8_t> bytes(auto_terrain::auto_model_bytes(*m));
  if (auto_terrain::encode_auto_model(*m, bytes.data(), bytes.size()) != bytes.size()) return false;
  return write(dir + "/fuzz_auto_terrain_model/two-components.snat", 0, bytes.data(), bytes.size()) &&
         write(dir + "/fuzz_auto_terrain_model/two-components-fixcrc.snat", 1, bytes.data(), bytes.size());
}
// Version 2: two factor analysers (q = 2) over a 4-value feature vector + mean colour (D = 7).
bool auto_factor_seed(const std::string& dir) {
  auto m = std::make_unique<auto_terrain::AutoTerrainModel>();
  m->kind = auto_terrain::kAutoFactor;
  m->components = 2;
  m->feature_length = 4;
  m->colour_dims = 3;
  m->dims = 7;
  m->latent_dims = 2;
  for (int r = 0; r < m->dims; ++r) {
    m->input_offset[r] = 0.1 * r;
    m->input_scale[r] = 1.0 + 0.25 * r;
  }
  for (int j = 0; j < 2; ++j) {
    auto_terrain::AutoComponent& c = m->c[j];
    auto_terrain::FactorComponent& f = m->f[j];
    c.log_weight = std::log(0.5);
    for (int r = 0; r < m->dims; ++r) {
      f.mean[r] = j == 0 ? -1.0 : 1.0;
      f.psi[r] = 0.5 + 0.1 * r;
      f.loadings[r * 2 + 0] = 0.3 * (r % 3);
      f.loadings[r * 2 + 1] = j == 0 ? 0.2 : -0.4;
    }
    c.theta[0] = 3.0;
    c.theta[2] = 20.0 * j;
    c.sigma_pct = 1.5;
    c.pitch_lo_deg = -10.0;
    c.pitch_hi_deg = 15.0;
  }
  std::vector<std::uint8_t> bytes(auto_terrain::auto_model_bytes(*m));
  if (auto_terrain::encode_auto_model(*m, bytes.data(), bytes.size()) != bytes.size()) return false;
  return write(dir + "/fuzz_auto_terrain_model/two-factor-analysers.snat", 0, bytes.data(), bytes.size()) &&
         write(dir + "/fuzz_auto_terrain_model/two-factor-analysers-fixcrc.snat", 1, bytes.data(), bytes.size());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seed_writer SEEDS_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  if (!terrain_seed(dir) || !slip_seed(dir, 0) || !slip_seed(dir, 2) || !auto_seed(dir) || !auto_factor_seed(dir)) {
    std::fprintf(stderr, "fuzz_seed_writer: failed (do %s/fuzz_terrain_model, fuzz_terrain_cascade, fuzz_slip_model and fuzz_auto_terrain_model exist?)\n", argv[1]);
    return 1;
  }
  std::printf("fuzz_seed_writer: seeds written under %s\n", argv[1]);
  return 0;
}
