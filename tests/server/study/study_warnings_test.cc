// Tests server/study/study_warnings.cc: an axis whose every value gives its key a warning is a
// warning at the axis's line and column; one with a value that does not, or a clean study, none.
#include "server/study/study_warnings.h"

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

std::vector<JobWarning> warnings_of(const std::string& text) {
  auto study = parse_study(text, "study.toml");
  if (!study) {
    ADD_FAILURE() << study.error().message();
    return {};
  }
  return study_warnings(*study);
}

TEST(StudyWarnings, AGridAxisWhoseEveryValueWarnsIsAWarningAtTheAxis) {
  const std::vector<JobWarning> w = warnings_of(
      "name = \"periods\"\n[job.simulation]\nduration = 20.0\n"
      "[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 10]\n"
      "[[grid]]\nkey = \"controller.sample_period\"\nvalues = [1, 2, 5]\n");
  ASSERT_EQ(w.size(), 1u) << warnings_text(w);
  EXPECT_EQ(w[0].text().rfind("study.toml:9:10: grid[1].values: warning: every one of its 3 "
                              "values of controller.sample_period gives a warning, e.g. 1 s is",
                              0),
            0u)
      << w[0].text();
  EXPECT_NE(w[0].message.find("ms? the unit is s"), std::string::npos);
}

TEST(StudyWarnings, ARandomAxisWhoseSmallestAndLargestDrawsWarnIsAWarning) {
  const std::vector<JobWarning> w = warnings_of(
      "name = \"angles\"\n[random]\nsamples = 4\n"
      "[random.vary]\n\"initial.theta1\" = { uniform = [20, 90] }\n");
  ASSERT_EQ(w.size(), 1u) << warnings_text(w);
  EXPECT_EQ(w[0].key, "random.vary.\"initial.theta1\"");
  EXPECT_EQ(w[0].line, 5);
  EXPECT_NE(w[0].message.find("degrees? the unit is rad"), std::string::npos);
}

TEST(StudyWarnings, AnAxisWithAValueThatDoesNotWarnIsNoWarning) {
  EXPECT_TRUE(warnings_of("name = \"periods\"\n[job.simulation]\nduration = 2.0\n"
                          "[[grid]]\nkey = \"controller.sample_period\"\nvalues = [0.001, 1]\n")
                  .empty());
  EXPECT_TRUE(warnings_of("name = \"gains\"\n[[grid]]\nkey = \"controller.c1\"\n"
                          "values = [5, 10]\n")
                  .empty());
}

}  // namespace
}  // namespace boomsim::server
