// libFuzzer target: the terrain model file (SNTX, components/terrain/TerrainModel parse_model).
// Input: [u8 flags][model bytes]. flags bit 0 "fix the header": writes the payload byte count and
// the CRC-32 of the payload into the header before parsing, so mutations get past the checksum and
// reach the field checks behind it (a real file with a wrong CRC is refused: bit 0 clear).
// Properties (a violation traps): no crash, UB or unbounded loop; a refused model names why; an
// accepted model has sizes inside the compiled limits, decodes with arrays sized from its
// metadata (the metadata pass accepts only what the decoding pass accepts), re-serialises to exactly model_file_bytes(meta) bytes, and that image parses back
// to the same arrays (serialise(parse(x)) is a fixed point).
#include <cstring>
#include <vector>

#include "components/terrain/TerrainModel.hpp"
#include "tests/fuzz/FuzzSupport.hpp"

using namespace slipnav;
using namespace slipnav::terrain;
using slipnav::fuzz::check;

namespace {
struct Decoded {
  ModelMeta meta;
  std::vector<std::int16_t> textons;
  std::vector<float> histograms;
  std::vector<std::int32_t> labels;
};

// Both passes; false when refused (why must then be set).
bool decode(const std::uint8_t* bytes, std::size_t n, Decoded& d) {
  char why[256] = {};
  if (parse_model(bytes, n, d.meta, nullptr, nullptr, nullptr, why, sizeof why) != Status::Ok) {
    check(why[0] != '\0');
    return false;
  }
  check(d.meta.texton_count >= 0 && d.meta.texton_count <= kMaxModelTextons && d.meta.dim >= 0);
  check(d.meta.class_count >= 0 && d.meta.class_count <= kMaxTerrainClasses && d.meta.feature_length >= 0);
  const std::int64_t rows = d.meta.total_histograms();
  check(rows >= 0 && rows * d.meta.feature_length < (std::int64_t{1} << 28));
  d.textons.assign(static_cast<std::size_t>(d.meta.texton_count) * static_cast<std::size_t>(d.meta.dim) + 1, 0);
  d.histograms.assign(static_cast<std::size_t>(rows * d.meta.feature_length) + 1, 0.0f);
  d.labels.assign(static_cast<std::size_t>(rows) + 1, 0);
  ModelMeta again;
  check(parse_model(bytes, n, again, d.textons.data(), d.histograms.data(), d.labels.data(), why, sizeof why) ==
        Status::Ok);
  check(again.total_histograms() == rows && again.texton_count == d.meta.texton_count);
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool fix = (data[0] & 1) != 0;
  std::vector<std::uint8_t> file(data + 1, data + size);
  if (fix) slipnav::fuzz::fix_model_header(file.data(), file.size());
  Decoded d;
  if (!decode(file.data(), file.size(), d)) return 0;
  const std::size_t bytes = model_file_bytes(d.meta);
  std::vector<std::uint8_t> out(bytes + 16);
  const std::size_t written =
      serialise_model(d.meta, d.textons.data(), d.histograms.data(), d.labels.data(), out.data(), out.size());
  check(written == bytes);
  Decoded back;
  check(decode(out.data(), written, back));
  check(back.meta.class_count == d.meta.class_count && back.meta.texton_count == d.meta.texton_count &&
        back.meta.feature_length == d.meta.feature_length && back.meta.total_histograms() == d.meta.total_histograms());
  check(std::memcmp(back.textons.data(), d.textons.data(), d.textons.size() * sizeof(std::int16_t)) == 0);
  check(std::memcmp(back.histograms.data(), d.histograms.data(), d.histograms.size() * sizeof(float)) == 0);
  check(std::memcmp(back.labels.data(), d.labels.data(), d.labels.size() * sizeof(std::int32_t)) == 0);
  return 0;
}
