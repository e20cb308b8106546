// Test support (header only, tests link GoogleTest): what a real-data test does when its data is
// absent. Normally it skips (CTest shows it as skipped, SKIP_REGULAR_EXPRESSION in
// slipnav_add_gtest); with SLIPNAV_REQUIRE_DATA=1 (set by .ci/run, where ../shared/data is
// present) it fails, so a moved or missing data set cannot turn a real-data test into a pass.
//   if (!exists(path)) SLIPNAV_DATA_ABSENT() << "no Middlebury data at " << path;
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

namespace slipnav::testing {

inline bool require_data() {
  const char* env = std::getenv("SLIPNAV_REQUIRE_DATA");
  return env != nullptr && std::strcmp(env, "1") == 0;
}

inline ::testing::TestPartResult::Type data_absent_result() {
  return require_data() ? ::testing::TestPartResult::kFatalFailure : ::testing::TestPartResult::kSkip;
}

inline const char* data_absent_prefix() {
  return require_data() ? "real data absent and SLIPNAV_REQUIRE_DATA=1" : "Skipped";
}

}  // namespace slipnav::testing

// Skips (or, under SLIPNAV_REQUIRE_DATA=1, fails) the current test; stream the reason into it.
#define SLIPNAV_DATA_ABSENT()                                                                     \
  return GTEST_MESSAGE_AT_(__FILE__, __LINE__, ::slipnav::testing::data_absent_prefix(),           \
                           ::slipnav::testing::data_absent_result())
