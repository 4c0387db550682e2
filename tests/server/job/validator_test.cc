// Tests server/job/validator.cc: jobs, the daemon's config and expectations files report their
// problems in the one format FILE:LINE:COL: KEY: what is wrong; accepted: what is accepted.
#include "server/job/validator.h"

#include <regex>

#include <gtest/gtest.h>

#include "server/daemon/daemon.h"
#include "server/job/job.h"
#include "server/outputs/check.h"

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

std::string repeated(const std::string& unit, int times) {
  std::string out;
  for (int i = 0; i < times; ++i) out += unit;
  return out;
}

// 35,000 levels overflow the stack inside the parser; each shape is refused before it parses.
TEST(Validator, DeepNestingIsRefusedBeforeTheParserRuns) {
  const int n = 35000;
  const std::vector<std::pair<std::string, std::string>> shapes = {
      {"dotted key", "name = \"x\"\nx" + repeated(".a", n) + " = 1\n"},
      {"header", "[x" + repeated(".a", n) + "]\n"},
      {"array of tables", "[[x" + repeated(".a", n) + "]]\n"},
      {"header then dotted key",
       "[" + repeated("a.", 20) + "a]\n" + repeated("b.", 20) + "b = 1\n"},
      {"arrays", "x = " + repeated("[", n) + repeated("]", n) + "\n"},
      {"inline tables", "x = " + repeated("{a = ", n) + "1" + repeated("}", n) + "\n"},
      {"dotted keys in inline tables", "x = {" + repeated("a.", n) + "a = 1}\n"},
  };
  for (const auto& [what, text] : shapes) {
    Validator v("deep.toml");
    EXPECT_FALSE(v.parse(text)) << what;
    ASSERT_EQ(v.problems().size(), 1u) << what;
    EXPECT_TRUE(std::regex_match(v.problems()[0], kFormat)) << what << ": " << v.problems()[0];
    EXPECT_NE(v.problems()[0].find("levels deep; accepted: at most 32 levels"), std::string::npos)
        << what << ": " << v.problems()[0];
  }
  // The position is that of the key or bracket that went too deep.
  Validator v("deep.toml");
  EXPECT_FALSE(v.parse("name = \"x\"\n\nx" + repeated(".a", 40) + " = 1\n"));
  ASSERT_EQ(v.problems().size(), 1u);
  EXPECT_EQ(v.problems()[0].rfind("deep.toml:3:1: x.a.a.a", 0), 0u) << v.problems()[0];
}

TEST(Validator, NestingUpToTheLimitAndDotsInStringsAndNumbersAreAccepted) {
  Validator v("ok.toml");
  // 32 levels exactly: 31 segments of header and one array.
  EXPECT_TRUE(v.parse(std::string("[") + repeated("a.", 30) + "a]\nx = [1.5, 2.5, 3.5]\n"))
      << v.message();
  EXPECT_FALSE(Validator("x").parse(std::string("[") + repeated("a.", 31) + "a]\nx = [1]\n"));
  // Dots and brackets inside strings, literal strings, multi-line strings and comments.
  const std::string dots = repeated(".", 100), brackets = repeated("[", 100);
  EXPECT_TRUE(v.parse("\"" + dots + "\" = 1\ns = \"" + brackets + "\"\nt = '" + brackets +
                      "'\nu = \"\"\"\n" + brackets + "\n\"\"\"\n# " + brackets + "\nv = [" +
                      repeated("1.0, ", 200) + "1.0]\nw = { a = 1.5, b.c = 2.5 }\n"))
      << v.message();
  EXPECT_TRUE(v.ok()) << v.message();
}

TEST(Validator, ControlCharactersInKeysAndValuesAreEscaped) {
  // An unknown key and a wrong choice, both carrying terminal escapes.
  auto job = parse_job("[simulation]\nmethod = \"\\u001b[2J\"\n\"k\\u0007\" = 1\n", "c.toml");
  ASSERT_FALSE(job);
  ASSERT_EQ(job.error().problems.size(), 2u) << job.error().message();
  for (const std::string& p : job.error().problems) {
    for (const char c : p) EXPECT_GE(static_cast<unsigned char>(c), 0x20u) << p;
  }
  EXPECT_NE(job.error().message().find("\\x1b[2J"), std::string::npos) << job.error().message();
  EXPECT_NE(job.error().message().find("simulation.k\\x07"), std::string::npos)
      << job.error().message();
  EXPECT_EQ(printable("ok\t\x7f\n"), "ok\\x09\\x7f\\x0a");
}

TEST(Validator, AGoodDaemonConfigReadsBack) {
  auto config = parse_daemon_config(
      "workers = 3\nwall_time = 60\nrequeue_on_signal = false\nmax_pixels = 921600\n", "c.toml");
  ASSERT_TRUE(config) << config.error();
  EXPECT_EQ(config->workers, 3);
  EXPECT_EQ(config->wall_time, 60);
  EXPECT_FALSE(config->requeue_on_signal);
  EXPECT_EQ(config->limits.max_pixels, 921600);
}

TEST(Validator, ASharedSpoolsGroupIsANameOrAGid) {
  auto by_name = parse_daemon_config("group = \"root\"\nshare_results = true\n", "c.toml");
  ASSERT_TRUE(by_name) << by_name.error();
  EXPECT_EQ(by_name->access.group, 0);
  EXPECT_TRUE(by_name->access.share_results);
  auto by_gid = parse_daemon_config("group = 4242\n", "c.toml");
  ASSERT_TRUE(by_gid) << by_gid.error();
  EXPECT_EQ(by_gid->access.group, 4242);
  EXPECT_FALSE(parse_daemon_config("", "c.toml")->access.shared());
  auto unknown = parse_daemon_config("group = \"no-such-group-here\"\n", "c.toml");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().rfind("c.toml:1:9: group: no group \"no-such-group-here\"", 0), 0u)
      << unknown.error();
  EXPECT_FALSE(parse_daemon_config("group = -1\n", "c.toml"));
  EXPECT_FALSE(parse_daemon_config("group = 1.5\n", "c.toml"));
}

}  // namespace
}  // namespace boomsim::server
