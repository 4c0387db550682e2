// Tests server/job/validator.cc: jobs, the daemon's config and expectations files report their
// problems in the one format FILE:LINE:COL: KEY: what is wrong; accepted: what is accepted.
#include "server/job/validator.h"

#include <regex>

#include <gtest/gtest.h>

#include "server/job/job.h"
#include "server/outputs/check.h"
#include "server/spool/daemon.h"

namespace boomsim::server {
namespace {

const std::regex kFormat(R"(^[^:]+:\d+:\d+: [A-Za-z0-9_.\[\]"]+: .+; accepted: .+$)");

void expect_format(const std::vector<std::string>& problems, const std::string& what) {
  ASSERT_FALSE(problems.empty()) << what;
  for (const std::string& p : problems) {
    EXPECT_TRUE(std::regex_match(p, kFormat)) << what << ": " << p;
  }
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t nl; (nl = text.find('\n', start)) != std::string::npos; start = nl + 1) {
    out.push_back(text.substr(start, nl - start));
  }
  if (start < text.size()) out.push_back(text.substr(start));
  return out;
}

TEST(Validator, JobsDaemonConfigsAndExpectationsShareOneFormat) {
  auto job =
      parse_job("[vehicle]\nl1 = -1\nmass = 3\n[video]\nwidth = 641\ncamera = 3\n", "job.toml");
  ASSERT_FALSE(job);
  expect_format(job.error().problems, "job");
  EXPECT_EQ(job.error().problems.size(), 4u) << job.error().message();

  auto config = parse_daemon_config(
      "workers = 2.5\nwall_time = -1\nrequeue_on_signal = 1\nworker = 3\nwokers = 2\n",
      "boomsimd.toml");
  ASSERT_FALSE(config);
  expect_format(lines(config.error()), "daemon config");
  EXPECT_EQ(lines(config.error()).size(), 5u) << config.error();
  EXPECT_NE(config.error().find("boomsimd.toml:1:11: workers: got a float; accepted: an integer"),
            std::string::npos)
      << config.error();
  EXPECT_NE(config.error().find("did you mean 'workers'?"), std::string::npos);

  const nlohmann::json metrics = {{"final", {{"x", 0.0}}}};
  auto check = check_metrics(metrics, "\"final.y\" = { below = 1 }\n\"final.x\" = 3\n", "e.toml");
  ASSERT_FALSE(check);
  expect_format(check.error().problems, "expectations");
}

TEST(Validator, ASyntaxErrorNamesItsPosition) {
  Validator v("x.toml");
  EXPECT_FALSE(v.parse("a = = 1\n"));
  ASSERT_EQ(v.problems().size(), 1u);
  EXPECT_EQ(v.problems()[0].rfind("x.toml:1:5: (syntax): ", 0), 0u) << v.problems()[0];
}

TEST(Validator, AGoodDaemonConfigReadsBack) {
  auto config = parse_daemon_config(
      "workers = 3\nwall_time = 60\nrequeue_on_signal = false\nmax_pixels = 921600\n", "c.toml");
  ASSERT_TRUE(config) << config.error();
  EXPECT_EQ(config->workers, 3);
  EXPECT_EQ(config->wall_time, 60);
  EXPECT_FALSE(config->requeue_on_signal);
  EXPECT_EQ(config->max_pixels, 921600);
}

}  // namespace
}  // namespace boomsim::server
