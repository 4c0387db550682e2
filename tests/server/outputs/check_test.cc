// Tests server/outputs/check.cc: thresholds pass and fail by name; a bad expectations file names the line.
#include "server/outputs/check.h"

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

const nlohmann::json kMetrics = {{"settling_time", {{"theta2", 0.29}}},
                                 {"lyapunov_check", {{"passed", true}}},
                                 {"final", {{"x", -2e-9}}}};

TEST(Check, ReportsWhatPassedAndWhatFailedByName) {
  auto out = check_metrics(kMetrics,
                           "\"settling_time.theta2\" = { below = 0.2 }\n"
                           "\"lyapunov_check.passed\" = { equals = true }\n"
                           "\"final.x\" = { above = -1e-6, below = 1e-6 }\n",
                           "e.toml");
  ASSERT_TRUE(out) << out.error().message();
  ASSERT_EQ(out->failed.size(), 1u);
  EXPECT_EQ(out->failed[0], "settling_time.theta2 = 0.29, expected below 0.2");
  EXPECT_EQ(out->passed.size(), 3u);
}

TEST(Check, AnUnknownMetricNamesTheLine) {
  auto out = check_metrics(
      kMetrics, "\"settling_time.theta2\" = { below = 1 }\n\"setling.x\" = { below = 1 }\n",
      "e.toml");
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().problems.at(0).rfind("e.toml:2:1: setling.x: no such metric", 0), 0u)
      << out.error().message();
}

TEST(Check, AnUnknownConditionSaysWhatIsAccepted) {
  auto out = check_metrics(kMetrics, "\"final.x\" = { under = 1 }\n", "e.toml");
  ASSERT_FALSE(out);
  EXPECT_NE(out.error().message().find("below = NUMBER"), std::string::npos);
  EXPECT_FALSE(check_metrics(kMetrics, "\"final.x\" = 3\n", "e.toml"));
  EXPECT_FALSE(check_metrics(kMetrics, "= = =\n", "e.toml"));
}

}  // namespace
}  // namespace boomsim::server
