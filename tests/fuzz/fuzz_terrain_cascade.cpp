// libFuzzer target: the terrain cascade model file (SNTC, components/terrain/TerrainCascade
// parse_cascade + CascadeClassifier::init on its embedded SNTX texton model, then classify()).
// Input: [u8 flags][cascade bytes]. flags bit 0 "fix the header": writes the payload byte count and
// CRC-32 into the cascade header before parsing; bit 1 does the same for the embedded texton model's
// header (found through the length field), so mutations reach the field checks behind both CRCs.
// Properties (a violation traps): no crash, UB or unbounded loop; a refusal names why; an accepted
// cascade re-serialises to exactly the input bytes (the format is canonical); a cascade the
// classifier accepts classifies a fixed patch into a normalised distribution, leaving at a stage
// that exists and reporting a finite cost, and refuses an empty patch.
#include <cmath>
#include <cstring>
#include <vector>

#include "components/terrain/TerrainCascade.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using namespace slipnav::terrain;
using slipnav::fuzz::check;
using slipnav::fuzz::fix_model_header;

namespace {
// The embedded texton model: its length field sits right before it, after the stages.
void fix_texton(std::vector<std::uint8_t>& file) {
  CascadeMeta m;
  const std::uint8_t* t = nullptr;
  std::size_t tn = 0;
  char why[8];
  if (parse_cascade(file.data(), file.size(), m, &t, &tn, why, sizeof why) != Status::Ok) return;
  fix_model_header(file.data() + (t - file.data()), tn);  // t points into file
  fix_model_header(file.data(), file.size());
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t flags = data[0];
  std::vector<std::uint8_t> file(data + 1, data + size);
  if ((flags & 1) != 0) fix_model_header(file.data(), file.size());
  if ((flags & 2) != 0) fix_texton(file);
  CascadeMeta meta;
  const std::uint8_t* texton = nullptr;
  std::size_t texton_bytes = 0;
  char why[256] = {};
  if (parse_cascade(file.data(), file.size(), meta, &texton, &texton_bytes, why, sizeof why) != Status::Ok) {
    check(why[0] != '\0');
    return 0;
  }
  check(meta.stage_count >= 1 && meta.stage_count <= kMaxCheapStages && meta.class_count >= 2 &&
        meta.class_count <= kMaxTerrainClasses);
  check(texton >= file.data() && texton + texton_bytes <= file.data() + file.size());
  std::vector<std::uint8_t> out(cascade_file_bytes(meta, texton_bytes));
  check(out.size() == file.size());
  check(serialise_cascade(meta, texton, texton_bytes, out.data(), out.size()) == out.size());
  check(std::memcmp(out.data(), file.data(), out.size()) == 0);

  TerrainCapacities caps;  // small: the arena is reserved per input
  caps.max_textons = 64;
  caps.max_train_histograms = 256;
  caps.max_patch_width = 16;
  caps.max_patch_height = 16;
  InitArena arena;
  check(arena.reserve(CascadeClassifier::arena_bytes_max(caps, false)));
  CascadeClassifier c;
  why[0] = '\0';
  if (c.init(arena, caps, file.data(), file.size(), why, sizeof why) != Status::Ok) {
    check(why[0] != '\0');
    return 0;
  }
  std::uint8_t patch[12 * 12 * 3];
  for (std::size_t i = 0; i < sizeof patch; ++i) patch[i] = static_cast<std::uint8_t>((i * 29) ^ (i >> 3));
  const std::int32_t ch = static_cast<std::int32_t>(meta.channels);
  ClassDistribution d;
  if (c.classify(ConstImageU8(patch, 12, 12, 12 * ch, ch), 2.5f, d) == Status::Ok) {
    check(d.valid() && d.class_count == meta.class_count);
    float sum = 0.0f;
    for (std::int32_t k = 0; k < d.class_count; ++k) {
      check(std::isfinite(d.p[k]) && d.p[k] >= 0.0f);
      sum += d.p[k];
    }
    check(std::fabs(sum - 1.0f) < 1e-3f);
    check(c.last_exit_stage() >= 0 && c.last_exit_stage() <= meta.stage_count);
  }
  check(c.classify(ConstImageU8(nullptr, 0, 0, 0, 1), 1.0f, d) != Status::Ok);
  check(c.last_cost_units() == 0);
  return 0;
}
