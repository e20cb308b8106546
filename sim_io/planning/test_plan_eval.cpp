// plan-eval's outcomes: a found path is driven in the truth and scored; "no path" (the planner
// prices every route lethal) is a reported result, not a failure of the tool.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sim_io/planning/PlanEval.hpp"

namespace slipnav::planning {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(PlanEval, OracleFindsBothPaths) {
  PlanEvalOptions o;
  o.out_dir = ::testing::TempDir() + "/plan_eval_oracle";
  std::string report, err;
  ASSERT_EQ(run_plan_eval(o, &report, &err), 0) << err;
  EXPECT_EQ(report.find("no path"), std::string::npos) << report;
  const std::string m = read_all(o.out_dir + "/metrics.json");
  EXPECT_EQ(m.find("\"no_path\": true"), std::string::npos) << m;
  EXPECT_NE(m.find("\"no_path\": false"), std::string::npos) << m;
}

// Every slip-aware move lethal (any slip is above a lethal threshold far below zero): the
// slip-aware planner has no route; the run succeeds and says so, the geometric path is still scored.
TEST(PlanEval, NoSlipAwarePathIsReportedNotAFailure) {
  PlanEvalOptions o;
  o.out_dir = ::testing::TempDir() + "/plan_eval_no_path";
  o.lethal_slip_pct = -1000.0;
  std::string report, err;
  ASSERT_EQ(run_plan_eval(o, &report, &err), 0) << err;
  EXPECT_NE(report.find("slip-aware: no path"), std::string::npos) << report;
  EXPECT_EQ(report.find("geometric: no path"), std::string::npos) << report;
  const std::string m = read_all(o.out_dir + "/metrics.json");
  const std::size_t slip = m.find("\"slip_aware\"");
  ASSERT_NE(slip, std::string::npos) << m;
  EXPECT_NE(m.find("\"no_path\": true", slip), std::string::npos) << m;
  EXPECT_EQ(m.find("\"length_m\"", slip), std::string::npos) << m;  // nothing driven, nothing scored
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/plan.png"));
}

}  // namespace
}  // namespace slipnav::planning
