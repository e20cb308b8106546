// Slip ground tools: the dense reference LWPR agrees with the flight implementation, CSV data
// sets are read strictly, `slipnav lwpr-eval` writes its metrics.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "components/lwpr/Lwpr.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/slip_tools/DenseLwpr.hpp"
#include "sim_io/slip_tools/LwprEval.hpp"

namespace slipnav {
namespace {

std::string temp_dir(const char* name) {
  const char* base = std::getenv("TMPDIR");
  std::string d = std::string(base != nullptr ? base : "/tmp") + "/slipnav_test_" + name + "_" + std::to_string(::getpid());
  return d;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return -1.0;
  const auto colon = json.find(':', at);
  return std::strtod(json.c_str() + colon + 1, nullptr);
}

TEST(DenseLwpr, AgreesWithTheFlightImplementation) {
  const ground::Dataset tr = ground::make_cross_training(5, 2000, 0.1);
  const ground::Dataset te = ground::make_cross_test();
  LwprConfig c;
  c.init_d = 50.0;
  c.init_alpha = 250.0;
  c.w_gen = 0.2;
  std::vector<LwprField> storage(300);
  Lwpr ours;
  ASSERT_EQ(ours.init(c, storage.data(), storage.size()), Status::Ok);
  ground::DenseLwpr dense(c);
  for (int e = 0; e < 2; ++e) {
    for (std::size_t i = 0; i < tr.size(); ++i) {
      ASSERT_EQ(ours.update(&tr.x[2 * i], tr.y[i]), Status::Ok);
      dense.update(&tr.x[2 * i], tr.y[i]);
    }
  }
  ASSERT_EQ(ours.field_count(), dense.field_count());
  double max_diff = 0.0;
  for (std::size_t k = 0; k < te.size(); ++k) {
    const LwprPrediction a = ours.predict(&te.x[2 * k]);
    const LwprPrediction b = dense.predict(&te.x[2 * k]);
    ASSERT_EQ(a.valid, b.valid);
    if (!a.valid) continue;
    max_diff = std::max(max_diff, std::fabs(a.value - b.value));
    EXPECT_NEAR(a.confidence, b.confidence, 1e-6 + 1e-6 * std::fabs(b.confidence));
  }
  EXPECT_LT(max_diff, 1e-6);
}

TEST(LwprEvalCsv, ReadsStrictly) {
  const std::string dir = temp_dir("csv");
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  auto write = [&](const char* name, const char* text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  ground::Dataset d;
  std::string err;
  EXPECT_TRUE(ground::read_csv_dataset(write("ok.csv", "a,b,y\n1,2,3\n4, 5,6\n"), d, &err)) << err;
  EXPECT_EQ(d.n_in, 2);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d.x[3], 5.0);
  EXPECT_EQ(d.y[1], 6.0);
  EXPECT_FALSE(ground::read_csv_dataset(write("bad1.csv", "a,b,y\n1,2\n"), d, &err));
  EXPECT_NE(err.find(":2:"), std::string::npos) << err;
  EXPECT_FALSE(ground::read_csv_dataset(write("bad2.csv", "a,b,y\n1,x,3\n"), d, &err));
  EXPECT_FALSE(ground::read_csv_dataset(write("bad3.csv", "a,b,y\n1,2,3,4\n"), d, &err));
  EXPECT_FALSE(ground::read_csv_dataset(write("bad4.csv", "a,b,c,d,e,y\n1,2,3,4,5,6\n"), d, &err));
  EXPECT_FALSE(ground::read_csv_dataset(write("empty.csv", "a,y\n"), d, &err));
  EXPECT_FALSE(ground::read_csv_dataset(dir + "/missing.csv", d, &err));
  ASSERT_EQ(std::system(("rm -rf " + dir).c_str()), 0);
}

TEST(LwprEvalCommand, CrossReachesThePaperAccuracy) {
  const std::string dir = temp_dir("eval");
  std::vector<std::string> a = {"lwpr-eval", "--cross", "--out", dir, "--epochs", "20", "--init-d", "50",
                                "--init-alpha", "250", "--w-gen", "0.2", "--penalty", "1e-7"};
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  ASSERT_EQ(app::run_command("lwpr-eval", app::declare_lwpr_eval, static_cast<int>(argv.size()), argv.data()), 0);
  const std::string json = read_all(dir + "/metrics.json");
  const double nmse = json_number(json, "nmse");
  const double fields = json_number(json, "receptive_fields");
  EXPECT_GT(nmse, 0.0);
  EXPECT_LE(nmse, 0.02);
  EXPECT_GE(fields, 20.0);
  EXPECT_LE(fields, 100.0);
  EXPECT_GT(json_number(json, "update_ns"), 0.0);
  EXPECT_GT(json_number(json, "predict_ns"), 0.0);
  // The written CSVs evaluate the same way through --train/--test.
  std::vector<std::string> b = {"lwpr-eval", "--train", dir + "/cross_train.csv", "--test", dir + "/cross_test.csv",
                                "--out", dir + "/again", "--epochs", "2"};
  std::vector<char*> argv2;
  for (auto& s : b) argv2.push_back(s.data());
  EXPECT_EQ(app::run_command("lwpr-eval", app::declare_lwpr_eval, static_cast<int>(argv2.size()), argv2.data()), 0);
  EXPECT_GT(json_number(read_all(dir + "/again/metrics.json"), "nmse"), 0.0);
  // Usage errors.
  std::vector<std::string> c = {"lwpr-eval", "--train", dir + "/nope.csv", "--test", dir + "/nope.csv", "--out", dir};
  std::vector<char*> argv3;
  for (auto& s : c) argv3.push_back(s.data());
  EXPECT_EQ(app::run_command("lwpr-eval", app::declare_lwpr_eval, static_cast<int>(argv3.size()), argv3.data()), 1);
  ASSERT_EQ(std::system(("rm -rf " + dir).c_str()), 0);
}

}  // namespace
}  // namespace slipnav
