// SlipRegressor: learns per-class slip curves online, refuses slopes it never saw, persists to a
// versioned checksummed little-endian file, refuses damaged files, and allocates nothing after init.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "components/lwpr/CrossFunction.hpp"
#include "components/slip_regressor/SlipRegressor.hpp"
#include "platform/alloc/CountingAllocator.hpp"
#include "platform/os/Clock.hpp"

namespace slipnav {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Analytic truth curves (until the simulator's per-class curves are used): slip X in percent.
double truth_x(int c, double pitch_deg) {
  if (c == 0) return 5.0 + 60.0 / (1.0 + std::exp(-(pitch_deg - 10.0) / 2.5));  // sand: sigmoid
  return 2.0 + 1.2 * pitch_deg;                                                  // gravel: linear
}
double truth_yaw(int c, double roll_deg) { return (c == 0 ? 1.5 : 0.5) * roll_deg; }

struct Harness {
  SimClock clock{0};
  EventLog events;
  TelemetryTable telemetry;
  InitArena arena;
  SlipRegressor reg;
  Status init_status = Status::Ok;
  explicit Harness(const SlipRegressorConfig& c) : reg(c) {
    EXPECT_TRUE(arena.reserve(4 << 20));
    InitContext ctx{&arena, &events, &telemetry, &clock, 3};
    init_status = reg.init(ctx);
  }
};

SlipRegressorConfig two_classes() {
  SlipRegressorConfig c;
  c.class_count = 2;
  return c;
}

TrainingExample example(int best, float p, double pitch_deg, double roll_deg, double sx, double syaw) {
  TrainingExample e;
  e.classes.class_count = 2;
  e.classes.p[best] = p;
  e.classes.p[1 - best] = 1.0f - p;
  e.classes.best = best;
  e.classes.confidence = p;
  e.pitch_rad = pitch_deg * kDeg;
  e.roll_rad = roll_deg * kDeg;
  e.slip_pct[0] = sx;
  e.slip_pct[2] = syaw;
  return e;
}

void train(SlipRegressor& reg, int n, std::uint64_t seed) {
  cross::Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    const int c = i % 2;
    const double pitch = rng.uniform(-4.0, 18.0), roll = rng.uniform(-6.0, 6.0);
    const TrainingExample e = example(c, 0.9f, pitch, roll, truth_x(c, pitch) + 2.0 * rng.normal(),
                                      truth_yaw(c, roll) + 1.0 * rng.normal());
    ASSERT_EQ(reg.learn(e), Status::Ok);
  }
}

TEST(SlipRegressor, LearnsPerClassCurvesAndRefusesUnseenSlopes) {
  Harness h(two_classes());
  ASSERT_EQ(h.init_status, Status::Ok) << h.reg.last_error();
  train(h.reg, 6000, 1);
  double worst = 0.0;
  for (int c = 0; c < 2; ++c) {
    double pitch = -2.0;
    for (int i = 0; i < 19; ++i, pitch += 1.0) {  // -2 .. 16 deg
      const SlipAxisPrediction p = h.reg.predict(c, pitch, 0.0, SlipAxis::X);
      ASSERT_TRUE(p.valid) << c << " " << pitch;
      worst = std::max(worst, std::fabs(p.slip_pct - truth_x(c, pitch)));
      EXPECT_GT(p.sigma_pct, 0.0);
    }
    const SlipAxisPrediction yaw = h.reg.predict(c, 5.0, 4.0, SlipAxis::Yaw);
    ASSERT_TRUE(yaw.valid);
    EXPECT_NEAR(yaw.slip_pct, truth_yaw(c, 4.0), 1.5);
  }
  std::printf("worst |slip X error| inside the training slopes: %.2f %%\n", worst);
  EXPECT_LT(worst, 5.0);
  // Steep downslopes never seen: no answer (the thesis's point against the neural network).
  for (int c = 0; c < 2; ++c) {
    EXPECT_FALSE(h.reg.predict(c, -20.0, 0.0, SlipAxis::X).valid);
    EXPECT_FALSE(h.reg.predict(c, 5.0, 25.0, SlipAxis::X).valid);
    EXPECT_FALSE(h.reg.predict_all(c, -20.0, 0.0).known);
  }
  EXPECT_TRUE(h.reg.predict_all(0, 5.0, 0.0).known);
  // Disabled axis and bad class: never valid.
  EXPECT_FALSE(h.reg.predict(0, 5.0, 0.0, SlipAxis::Y).valid);
  EXPECT_FALSE(h.reg.predict(7, 5.0, 0.0, SlipAxis::X).valid);
  EXPECT_EQ(h.reg.learned(), 6000u);
}

TEST(SlipRegressor, WinnerTakeAllNeedsAConfidentClassWeightedSharesIt) {
  Harness wta(two_classes());
  ASSERT_EQ(wta.init_status, Status::Ok);
  EXPECT_EQ(wta.reg.learn(example(0, 0.45f, 3.0, 0.0, 10.0, 0.0)), Status::Empty);
  EXPECT_EQ(wta.reg.model(0, SlipAxis::X).updates() + wta.reg.model(1, SlipAxis::X).updates(), 0u);
  EXPECT_EQ(wta.reg.learn(example(0, 0.8f, 3.0, 0.0, 10.0, 0.0)), Status::Ok);
  EXPECT_EQ(wta.reg.model(0, SlipAxis::X).updates(), 1u);
  EXPECT_EQ(wta.reg.model(1, SlipAxis::X).updates(), 0u);
  SlipRegressorConfig wc = two_classes();
  wc.assignment = SlipRegressorConfig::Assignment::Weighted;
  wc.min_class_probability = 0.1f;
  Harness w(wc);
  ASSERT_EQ(w.init_status, Status::Ok);
  EXPECT_EQ(w.reg.learn(example(0, 0.7f, 3.0, 0.0, 10.0, 0.0)), Status::Ok);
  EXPECT_EQ(w.reg.model(0, SlipAxis::X).updates(), 1u);
  EXPECT_EQ(w.reg.model(1, SlipAxis::X).updates(), 1u);  // P = 0.3 >= 0.1
  TrainingExample bad = example(0, 0.9f, 3.0, 0.0, NAN, 0.0);
  EXPECT_EQ(w.reg.learn(bad), Status::BadData);
  EXPECT_EQ(w.reg.rejected(), 1u);
}

TEST(SlipRegressor, FullModelsAreReportedAndKeepLearning) {
  SlipRegressorConfig c = two_classes();
  c.max_fields = 3;
  Harness h(c);
  ASSERT_EQ(h.init_status, Status::Ok);
  train(h.reg, 2000, 2);
  EXPECT_EQ(h.reg.full_models(), 4);
  EXPECT_GT(h.reg.model(0, SlipAxis::X).fields_refused(), 0u);
  EXPECT_GE(h.events.emitted(), 4u);
  EXPECT_EQ(h.reg.learned(), 2000u);
}

std::string temp_path(const char* name) {
  const char* base = std::getenv("TMPDIR");
  return std::string(base != nullptr ? base : "/tmp") + "/slipnav_" + name + "_" + std::to_string(::getpid()) + ".bin";
}

std::vector<std::uint8_t> encode(const SlipRegressor& r) {
  std::vector<std::uint8_t> buf(r.max_file_bytes());
  std::size_t size = 0;
  EXPECT_EQ(r.encode(buf.data(), buf.size(), size), Status::Ok);
  buf.resize(size);
  return buf;
}

void write_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(std::fwrite(bytes.data(), 1, bytes.size(), f), bytes.size());
  std::fclose(f);
}

TEST(SlipRegressorModelFile, RoundTripsThroughAFileAndLoadsAtInit) {
  Harness a(two_classes());
  ASSERT_EQ(a.init_status, Status::Ok);
  train(a.reg, 3000, 3);
  const std::string path = temp_path("model");
  ASSERT_EQ(a.reg.save(path.c_str()), Status::Ok);
  SlipRegressorConfig c = two_classes();
  c.model_path = path.c_str();
  Harness b(c);
  ASSERT_EQ(b.init_status, Status::Ok) << b.reg.last_error();
  EXPECT_EQ(b.reg.total_fields(), a.reg.total_fields());
  for (int k = 0; k < 2; ++k) {
    double pitch = -6.0;
    for (int i = 0; i < 38; ++i, pitch += 0.7) {  // -6 .. 19.9 deg in 0.7 steps
      const SlipAxisPrediction pa = a.reg.predict(k, pitch, 1.0, SlipAxis::X);
      const SlipAxisPrediction pb = b.reg.predict(k, pitch, 1.0, SlipAxis::X);
      ASSERT_EQ(pa.valid, pb.valid);
      EXPECT_EQ(pa.slip_pct, pb.slip_pct);
      EXPECT_EQ(pa.sigma_pct, pb.sigma_pct);
    }
  }
  // Learning continues identically after the reload.
  EXPECT_EQ(encode(a.reg), encode(b.reg));
  std::remove(path.c_str());
  // A missing file is allowed (start empty) unless configured otherwise.
  SlipRegressorConfig m = two_classes();
  const std::string missing = temp_path("missing");
  m.model_path = missing.c_str();
  Harness ok_missing(m);
  EXPECT_EQ(ok_missing.init_status, Status::Ok);
  EXPECT_EQ(ok_missing.reg.total_fields(), 0u);
  m.missing_model_ok = false;
  Harness no_missing(m);
  EXPECT_EQ(no_missing.init_status, Status::IoError);
}

// The byte layout is explicit little-endian: a model made of first samples only (no arithmetic
// beyond sqrt, so identical on every IEEE-754 platform) has a fixed encoding. This checks the
// header bytes and the CRC of the whole file: a big-endian host that wrote native integers or
// doubles would produce a different file.
TEST(SlipRegressorModelFile, EncodingIsByteOrderIndependent) {
  SlipRegressorConfig c;
  c.class_count = 1;
  Harness h(c);
  ASSERT_EQ(h.init_status, Status::Ok);
  ASSERT_EQ(h.reg.learn_one(0, SlipAxis::X, 4.0, -1.5, 12.5), Status::Ok);
  ASSERT_EQ(h.reg.learn_one(0, SlipAxis::Yaw, 4.0, -1.5, -3.25), Status::Ok);
  const std::vector<std::uint8_t> bytes = encode(h.reg);
  ASSERT_GE(bytes.size(), 16u);
  const std::uint8_t head[12] = {'S', 'N', 'S', 'R', 2, 0, 0, 0,
                                 static_cast<std::uint8_t>((bytes.size() - 20) & 0xFF),
                                 static_cast<std::uint8_t>((bytes.size() - 20) >> 8), 0, 0};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(bytes[i], head[i]) << i;
  EXPECT_EQ(bytes.size(), 1268u);
  // The CRC of everything before the stored CRC: the content itself. (Over the whole file, stored
  // CRC included, CRC-32 gives its residue 0x2144DF1C for any intact file, which checks nothing
  // about the content: that is the self-check below.)
  const std::uint32_t content_crc = crc32_ieee(bytes.data(), bytes.size() - 4);
  EXPECT_EQ(content_crc, 0x6ADA222Du) << std::hex << content_crc;
  EXPECT_EQ(crc32_ieee(bytes.data(), bytes.size()), 0x2144DF1Cu) << "the stored CRC does not match the file";
  const std::uint8_t check[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32_ieee(check, 9), 0xCBF43926u);
}

TEST(SlipRegressorModelFile, DamagedFilesAreRefusedWithAClearMessage) {
  Harness a(two_classes());
  ASSERT_EQ(a.init_status, Status::Ok);
  train(a.reg, 500, 4);
  const std::vector<std::uint8_t> good = encode(a.reg);
  Harness b(two_classes());
  ASSERT_EQ(b.init_status, Status::Ok);
  ASSERT_EQ(b.reg.decode(good.data(), good.size()), Status::Ok);

  EXPECT_EQ(b.reg.decode(good.data(), good.size() - 1), Status::BadData);
  EXPECT_NE(std::string(b.reg.last_error()).find("truncated"), std::string::npos) << b.reg.last_error();
  EXPECT_EQ(b.reg.decode(good.data(), 10), Status::BadData);
  EXPECT_NE(std::string(b.reg.last_error()).find("truncated"), std::string::npos);

  std::vector<std::uint8_t> flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  EXPECT_EQ(b.reg.decode(flipped.data(), flipped.size()), Status::ChecksumMismatch);
  EXPECT_NE(std::string(b.reg.last_error()).find("checksum"), std::string::npos);

  std::vector<std::uint8_t> v1 = good;  // a file of the version before the LWPR ridge
  v1[4] = 1;
  EXPECT_EQ(b.reg.decode(v1.data(), v1.size()), Status::VersionMismatch);
  EXPECT_NE(std::string(b.reg.last_error()).find("version 1, this software reads version 2"), std::string::npos)
      << b.reg.last_error();

  std::vector<std::uint8_t> magic = good;
  magic[0] = 'X';
  EXPECT_EQ(b.reg.decode(magic.data(), magic.size()), Status::BadData);
  EXPECT_NE(std::string(b.reg.last_error()).find("not a slip model"), std::string::npos);

  // A valid file for another configuration (three classes).
  SlipRegressorConfig three;
  three.class_count = 3;
  Harness t(three);
  ASSERT_EQ(t.init_status, Status::Ok);
  EXPECT_EQ(t.reg.decode(good.data(), good.size()), Status::BadData);
  EXPECT_NE(std::string(t.reg.last_error()).find("2 classes"), std::string::npos) << t.reg.last_error();

  // At init a damaged file makes the init fail (and says why).
  const std::string path = temp_path("damaged");
  write_file(path, flipped);
  SlipRegressorConfig c = two_classes();
  c.model_path = path.c_str();
  Harness d(c);
  EXPECT_EQ(d.init_status, Status::ChecksumMismatch);
  EXPECT_NE(std::string(d.reg.last_error()).find("checksum"), std::string::npos);
  EXPECT_GE(d.events.count_at_least(Severity::Error), 1u);
  std::remove(path.c_str());
}

TEST(SlipRegressorNoHeap, LearningAndPredictionMakeNoAllocation) {
  ASSERT_TRUE(heap::counting_works());
  Harness h(two_classes());
  ASSERT_EQ(h.init_status, Status::Ok);
  h.arena.seal();
  std::vector<TrainingExample> examples;
  cross::Rng rng(9);
  for (int i = 0; i < 3000; ++i) {
    const double pitch = rng.uniform(-4.0, 18.0), roll = rng.uniform(-6.0, 6.0);
    examples.push_back(example(i % 2, 0.9f, pitch, roll, truth_x(i % 2, pitch), truth_yaw(i % 2, roll)));
  }
  std::vector<std::uint8_t> buf(h.reg.max_file_bytes());
  std::uint64_t allocations = 0;
  double sum = 0.0;
  {
    heap::ScopedCount count;
    for (const TrainingExample& e : examples) {
      if (!ok(h.reg.learn(e))) sum += 1e9;
      sum += h.reg.predict(e.classes.best, 5.0, 0.0, SlipAxis::X).slip_pct;
      sum += h.reg.predict_all(1, -30.0, 0.0).known ? 1e9 : 0.0;
    }
    std::size_t size = 0;
    if (!ok(h.reg.encode(buf.data(), buf.size(), size)) || !ok(h.reg.decode(buf.data(), size))) sum += 1e9;
    CycleContext ctx;
    WorkBudget budget;
    ctx.budget = &budget;
    h.reg.step(ctx);
    allocations = count.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_LT(sum, 1e9);
  EXPECT_GT(h.reg.total_fields(), 4u);
}

}  // namespace
}  // namespace slipnav
