// Tests server/outputs/check.cc: thresholds pass and fail by name; a bad expectations file names
// the line.
#include "server/outputs/check.h"

#include <string>
#include <utility>
#include <vector>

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

// A null metric fails every condition and says why: "not settled within the run", or the
// Lyapunov check's reason for not applying.
TEST(Check, ANullMetricFailsWithItsReason) {
  const nlohmann::json metrics = {
      {"settling_time", {{"theta2", nullptr}}},
      {"why_null", {{"settling_time.theta2", "not settled within the run: ..."}}},
      {"lyapunov_check",
       {{"passed", nullptr}, {"outcome", "not applicable"}, {"why", "joints-only actuation"}}}};
  auto out = check_metrics(metrics,
                           "\"settling_time.theta2\" = { below = 0.5 }\n"
                           "\"lyapunov_check.passed\" = { equals = true }\n",
                           "e.toml");
  ASSERT_TRUE(out) << out.error().message();
  ASSERT_EQ(out->failed.size(), 2u);
  EXPECT_TRUE(out->passed.empty());
  EXPECT_EQ(out->failed[0],
            "lyapunov_check.passed is not applicable, expected true (joints-only actuation)");
  EXPECT_EQ(out->failed[1], "settling_time.theta2 is null: not settled within the run: ...");
}

TEST(Check, AnUnknownMetricNamesTheLine) {
  auto out = check_metrics(
      kMetrics, "\"settling_time.theta2\" = { below = 1 }\n\"setling.x\" = { below = 1 }\n",
      "e.toml");
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().problems.at(0).rfind("e.toml:2:1: setling.x: no such metric", 0), 0u)
      << out.error().message();
  // One edit from a path there is: that path is suggested.
  auto typo = check_metrics(kMetrics, "\"settling_time.theta22\" = { below = 1 }\n", "e.toml");
  ASSERT_FALSE(typo);
  EXPECT_NE(typo.error().message().find("(did you mean 'settling_time.theta2'?)"),
            std::string::npos)
      << typo.error().message();
}

TEST(Check, AnUnknownConditionSaysWhatIsAccepted) {
  auto out = check_metrics(kMetrics, "\"final.x\" = { under = 1 }\n", "e.toml");
  ASSERT_FALSE(out);
  EXPECT_NE(out.error().message().find("below = NUMBER"), std::string::npos);
  EXPECT_FALSE(check_metrics(kMetrics, "\"final.x\" = 3\n", "e.toml"));
  EXPECT_FALSE(check_metrics(kMetrics, "= = =\n", "e.toml"));
}

// An integer above 2^53 was read as 6.95e-310 and passed; nan always failed and inf always
// passed; contradictory bounds and a file with no expectation passed with exit 0.
TEST(Check, ThresholdsThatCannotMeanWhatTheySayAreErrors) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"\"final.x\" = { below = 9007199254740993 }\n",
       "e.toml:1:23: final.x.below: got "
       "9007199254740993, not exactly a double"},
      {"\"final.x\" = { above = nan }\n", "e.toml:1:23: final.x.above: got nan"},
      {"\"final.x\" = { below = inf }\n", "e.toml:1:23: final.x.below: got inf"},
      {"\"final.x\" = { equals = -inf }\n", "e.toml:1:24: final.x.equals: got -inf"},
      {"\"final.x\" = { above = 1, below = 0.5 }\n",
       "e.toml:1:34: final.x: above = 1 and below = 0.5 can never both hold; accepted: above < "
       "below"},
      {"", "e.toml:1:1: (expectations): the file holds no expectation"},
      {"# only a comment\n\n", "e.toml:1:1: (expectations): the file holds no expectation"},
  };
  for (const auto& [text, problem] : cases) {
    auto out = check_metrics(kMetrics, text, "e.toml");
    ASSERT_FALSE(out) << text;
    ASSERT_EQ(out.error().problems.size(), 1u) << out.error().message();
    EXPECT_EQ(out.error().problems[0].rfind(problem, 0), 0u) << out.error().problems[0];
  }
  // 2^53 itself is exact, and compares.
  auto exact = check_metrics(kMetrics, "\"final.x\" = { below = 9007199254740992 }\n", "e.toml");
  ASSERT_TRUE(exact) << exact.error().message();
  EXPECT_EQ(exact->passed.size(), 1u);
}

}  // namespace
}  // namespace boomsim::server
