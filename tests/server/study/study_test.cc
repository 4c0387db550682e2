// Tests server/study/study.cc: the variants a study gives (order, values, determinism), the
// sampling (Latin hypercube strata, moments, the inverse normal CDF), and every validation
// error kind with line and key.
#include "server/study/study.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "server/job/job_keys.h"
#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {

tl::expected<Study, JobError> parse(const std::string& text,
                                    const std::filesystem::path& path = "study.toml") {
  return parse_study(text, path);
}

// The one problem a study gives; fails the test if it parses or gives several.
std::string only_problem(const std::string& text) {
  auto s = parse(text);
  if (s) {
    ADD_FAILURE() << "accepted:\n" << text;
    return {};
  }
  EXPECT_EQ(s.error().problems.size(), 1u) << s.error().message();
  return s.error().problems.front();
}

void expect_problem(const std::string& text, const std::string& where, const std::string& what) {
  const std::string p = only_problem(text);
  EXPECT_EQ(p.rfind("study.toml:" + where + ": ", 0), 0u) << p;
  EXPECT_NE(p.find(what), std::string::npos) << p;
}

const std::string kGains =
    "name = \"gains\"\n"
    "[job.simulation]\nduration = 5.0\n"
    "[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 10, 20, 40]\n"
    "[[grid]]\nkey = \"controller.c2\"\nrange = { from = 5, to = 40, count = 8 }\n"
    "[random]\nsamples = 3\nseed = 7\n"
    "[random.vary]\n\"vehicle.load\" = { uniform = [100, 300] }\n";

TEST(Study, VariantsAreTheGridTimesTheSamplesInIndexOrder) {
  auto s = parse(kGains);
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->variant_count(), 4u * 8 * 3);
  // i = ((c1 index) · 8 + c2 index) · 3 + sample: the last grid axis fastest, samples innermost.
  const auto v = s->values(2 * 24 + 5 * 3 + 1);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0].second, 20);
  EXPECT_EQ(v[1].second, 5 + 5 * 5);  // 5, 10, ..., 40
  EXPECT_EQ(v[2].second, s->draws[0][1]);
  auto job = variant_job(*s, 2 * 24 + 5 * 3 + 1);
  ASSERT_TRUE(job) << job.error().message();
  EXPECT_EQ(job->scenario.controller.c1, 20);
  EXPECT_EQ(job->scenario.controller.c2, 30);
  EXPECT_EQ(job->scenario.vehicle.load, s->draws[0][1]);
  EXPECT_EQ(job->scenario.solver.duration, 5.0);  // the override
}

TEST(Study, TheSameSeedGivesTheSameVariantsAndAnotherSeedOthers) {
  auto a = parse(kGains), b = parse(kGains);
  std::string other = kGains;
  other.replace(other.find("seed = 7"), 8, "seed = 8");
  auto c = parse(other);
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ(a->draws, b->draws);
  EXPECT_NE(a->draws, c->draws);
}

TEST(Study, ALatinHypercubeHasOneSampleInEachStratumOfEveryAxis) {
  const int n = 500;
  auto s = parse("name = \"lhs\"\n[random]\nsamples = " + std::to_string(n) +
                 "\nseed = 3\n[random.vary]\n\"vehicle.load\" = { uniform = [100, 300] }\n"
                 "\"vehicle.EI2\" = { normal = [5e8, 2.5e7] }\n"
                 "\"vehicle.m2\" = { lognormal = [550, 0.1], max = 600 }\n");
  ASSERT_TRUE(s) << s.error().message();
  const auto cdf = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  const double top = cdf((std::log(600.0) - std::log(550.0)) / 0.1);
  // The axes in key order (a TOML table's), each its own stream.
  const auto axis = [&](const std::string& key) {
    for (std::size_t d = 0; d < s->random.size(); ++d)
      if (s->random[d].key == key) return d;
    ADD_FAILURE() << key;
    return std::size_t{0};
  };
  const std::size_t load = axis("vehicle.load"), stiffness = axis("vehicle.EI2"),
                    mass = axis("vehicle.m2");
  for (std::size_t d : {load, stiffness, mass}) {
    std::set<int> strata;
    for (double x : s->draws[d]) {
      const double u = d == load        ? (x - 100) / 200
                       : d == stiffness ? cdf((x - 5e8) / 2.5e7)
                                        : cdf((std::log(x) - std::log(550.0)) / 0.1) / top;
      strata.insert(static_cast<int>(std::floor(u * n)));
    }
    EXPECT_EQ(strata.size(), static_cast<std::size_t>(n)) << d;
    EXPECT_EQ(*strata.begin(), 0);
    EXPECT_EQ(*strata.rbegin(), n - 1);
  }
  for (double x : s->draws[mass]) EXPECT_LE(x, 600);  // truncated, not clamped
  // Moments of the normal axis within 5 standard errors.
  double sum = 0, sum2 = 0;
  for (double x : s->draws[stiffness]) sum += x, sum2 += x * x;
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 5e8, 5 * 2.5e7 / std::sqrt(n));
  EXPECT_NEAR(sd, 2.5e7, 5 * 2.5e7 / std::sqrt(2.0 * n));
}

// A truncation far in a tail is drawn by its own inverse CDF: every draw within [min, max] and
// one in each Latin hypercube stratum, the strata found with long double erfc (a second
// implementation, whose range reaches far past these tails), down to 37 standard deviations out.
TEST(Study, TruncatedDrawsFarInATailLieWithinTheirBoundsOneInEachStratum) {
  const int n = 16;
  auto s = parse("name = \"tails\"\n[random]\nsamples = " + std::to_string(n) +
                 "\nseed = 11\n[random.vary]\n"
                 "\"vehicle.EI1\" = { normal = [5e8, 2.5e7], min = 7.5e8 }\n"      // 10 sd out
                 "\"controller.c1\" = { normal = [0, 1], min = 37 }\n"             // 37 sd
                 "\"controller.c2\" = { normal = [100, 1], max = 70, min = 1 }\n"  // -30 sd
                 "\"vehicle.m2\" = { lognormal = [150, 0.3], min = 500, max = 600 }\n"
                 "\"vehicle.EI2\" = { normal = [5e8, 1e8], min = 4e8, max = 1e10 }\n");
  ASSERT_TRUE(s) << s.error().message();
  // P(Z < z) in long double, as a complement where that keeps its digits.
  const auto below = [](long double z) { return 0.5L * std::erfc(-z / std::sqrt(2.0L)); };
  const auto above = [](long double z) { return 0.5L * std::erfc(z / std::sqrt(2.0L)); };
  struct Case {
    std::string key;
    double lo, hi;                         // the bounds
    std::function<long double(double)> u;  // a draw's place in the truncated distribution
  };
  const std::vector<Case> cases = {
      {"vehicle.EI1", 7.5e8, INFINITY,
       [&](double x) { return 1 - above((x - 5e8L) / 2.5e7L) / above(10); }},
      {"controller.c1", 37, INFINITY, [&](double x) { return 1 - above(x) / above(37); }},
      {"controller.c2", 1, 70,
       [&](double x) { return (below(x - 100.0L) - below(-99)) / (below(-30) - below(-99)); }},
      {"vehicle.m2", 500, 600,
       [&](double x) {
         const auto z = [](long double y) { return (std::log(y) - std::log(150.0L)) / 0.3L; };
         return (above(z(500)) - above(z(x))) / (above(z(500)) - above(z(600)));
       }},
      {"vehicle.EI2", 4e8, 1e10,
       [&](double x) { return (below((x - 5e8L) / 1e8L) - below(-1)) / (1 - below(-1)); }},
  };
  for (const Case& c : cases) {
    std::size_t d = 0;
    while (d < s->random.size() && s->random[d].key != c.key) ++d;
    ASSERT_LT(d, s->random.size()) << c.key;
    std::set<int> strata;
    for (double x : s->draws[d]) {
      EXPECT_GE(x, c.lo) << c.key;
      EXPECT_LE(x, c.hi) << c.key;
      strata.insert(static_cast<int>(std::floor(c.u(x) * n)));
    }
    EXPECT_EQ(strata.size(), static_cast<std::size_t>(n)) << c.key;
    EXPECT_EQ(*strata.begin(), 0) << c.key;
    EXPECT_EQ(*strata.rbegin(), n - 1) << c.key;
  }
  // Only a truncation whose log-probability overflows a double is refused, with its line.
  expect_problem(
      "name = \"x\"\n[random]\nsamples = 2\n[random.vary]\n"
      "\"controller.c1\" = { normal = [0, 1e-300], min = 1 }\n",
      "5:19", "1e150 standard deviations");
}

TEST(Study, MonteCarloSamplesHaveTheUniformsMoments) {
  const int n = 20000;
  auto s = parse(
      "name = \"mc\"\n[random]\nsamples = 20000\nmethod = \"monte-carlo\"\n"
      "[random.vary]\n\"vehicle.load\" = { uniform = [0, 1] }\n");
  ASSERT_TRUE(s) << s.error().message();
  double sum = 0, sum2 = 0;
  for (double x : s->draws[0]) sum += x, sum2 += x * x;
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(var, 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));
}

TEST(Study, TheInverseNormalCdfInvertsTheCdf) {
  for (double p : {1e-300, 1e-12, 1e-3, 0.02, 0.3, 0.5, 0.77, 0.99, 1 - 1e-10}) {
    const double x = inverse_normal_cdf(p);
    EXPECT_NEAR(0.5 * std::erfc(-x / std::sqrt(2.0)), p, 1e-14 * std::max(p, 1e-2)) << p;
  }
}

TEST(Study, AVariantThatIsNotAJobIsAStudyErrorNamingTheAxisVariantAndValue) {
  std::string text = kGains;
  text.replace(text.find("from = 5"), 8, "from = -5");
  const std::string p = only_problem(text);
  EXPECT_EQ(p,
            "study.toml:9:9: grid[1].range: variant 0 sets controller.c2 = -5; accepted: a "
            "finite number > 0 and <= 1e+12");
  expect_problem("name = \"x\"\n[[grid]]\nkey = \"vehicle.mass\"\nvalues = [1]\n", "4:10",
                 "variant 0 sets vehicle.mass = 1: unknown key");
  expect_problem("name = \"x\"\n[job.vehicle]\nl1 = -1\n", "2:1",
                 "the base job with these overrides is not valid: vehicle.l1: got -1");
}

TEST(Study, EveryKindOfStudyErrorNamesItsLineAndKey) {
  expect_problem("[[grid]]\nkey = \"controller.c1\"\nvalues = [1]\n", "1:1", "name: is missing");
  expect_problem("name = \"x\"\nvideo = 3\n", "2:1", "video: unknown key");
  expect_problem("name = \"x\"\n[[grid]]\nkey = \"controller.c1\"\nvalues = []\n", "4:10",
                 "grid[0].values: is empty");
  expect_problem("name = \"x\"\n[[grid]]\nkey = \"controller.c1\"\n", "2:1",
                 "grid[0]: has neither values nor range");
  expect_problem(
      "name = \"x\"\n[[grid]]\nkey = \"controller.c1\"\nvalues = [1]\n[[grid]]\n"
      "key = \"controller.c1\"\nvalues = [2]\n",
      "7:10", "grid[1].values: sets controller.c1 as an axis before it does");
  expect_problem(
      "name = \"x\"\n[random]\nsamples = 2\n[random.vary]\n\"vehicle.load\" = { "
      "gamma = [1, 2] }\n",
      "5:20", "gamma: unknown key");
  expect_problem(
      "name = \"x\"\n[random]\nsamples = 2\n[random.vary]\n\"vehicle.load\" = { "
      "normal = [1, -2] }\n",
      "5:29", "[mean, sd] with sd > 0");
  expect_problem(
      "name = \"x\"\n[[grid]]\nkey = \"controller.c1\"\nrange = { from = 1, to = "
      "2, count = 1000 }\n[[grid]]\nkey = \"controller.c2\"\nrange = { from = 1, to "
      "= 2, count = 1001 }\n",
      "1:1", "(variants): the axes give 1001000 variants");
  expect_problem("name = \"x\"\nbase = \"missing.toml\"\n", "2:8", "base: ");
  // A refused value is one problem (a step of 0 no longer also "gives inf values"), and a
  // distribution's parameters are shown as written, a NaN said to be one.
  expect_problem(
      "name = \"x\"\n[[grid]]\nkey = \"controller.c1\"\n"
      "range = { from = 1, to = 5, step = 0 }\n",
      "4:36", "grid[0].range.step: got 0");
  expect_problem(
      "name = \"x\"\n[random]\nsamples = 2\n[random.vary]\n\"vehicle.load\" = { "
      "normal = [nan, 1] }\n",
      "5:29", "got [nan, 1] (not a finite number)");
  expect_problem(
      "name = \"x\"\n[random]\nsamples = 2\n[random.vary]\n\"vehicle.load\" = { "
      "normal = [1, -2] }\n",
      "5:29", "got [1, -2]; accepted: [mean, sd] with sd > 0");
}

// A study's name, outputs and seed are read by a job's rules (server/job/job_keys.h): a name
// that is no string is one problem (it was two: the second for the empty name it left).
TEST(Study, ItsNameOutputsAndSeedAreReadByTheJobsRules) {
  EXPECT_EQ(only_problem("name = \".x\"\n"),
            "study.toml:1:8: name: got \".x\"; accepted: " + name_rule("the study's folder"));
  expect_problem("name = 5\n", "1:8", "name: got an integer; accepted: " + std::string(kNameRule));
  expect_problem("name = \"x\"\noutputs = [\"movie\"]\n", "2:11",
                 "outputs: got values outside the list, or one twice; accepted: distinct values "
                 "of \"metrics\", " +
                     enum_name_list<Output>());
  expect_problem(
      "name = \"x\"\n[random]\nsamples = 2\nseed = -1\n[random.vary]\n\"vehicle.load\" = { "
      "uniform = [100, 200] }\n",
      "4:8", "random.seed: got -1; accepted: " + kSeeds.describe());
}

TEST(Study, TheBaseJobIsReadBesideTheStudyAndALinkIsNotFollowed) {
  testing::TempFolder dir;
  std::ofstream(dir.path / "base.toml") << "name = \"b\"\n[controller]\nc1 = 7\n";
  std::filesystem::create_symlink(dir.path / "base.toml", dir.path / "link.toml");
  auto s = parse("name = \"x\"\nbase = \"base.toml\"\n", dir.path / "study.toml");
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(variant_job(*s, 0)->scenario.controller.c1, 7);
  auto linked = parse("name = \"x\"\nbase = \"link.toml\"\n", dir.path / "study.toml");
  ASSERT_FALSE(linked);
  EXPECT_NE(linked.error().message().find("base: "), std::string::npos);
}

// A base job goes through the job file's depth guard and parser: 35,000 dotted keys (which
// overflowed the stack in toml++) or text that is not TOML are the base file's problems, at its
// line and column; an axis key may not nest deeper than a job file.
TEST(Study, ABaseTooDeepOrNotTomlIsTheBaseFilesProblemAtItsLine) {
  testing::TempFolder dir;
  std::string deep = "[controller]\n";
  for (int i = 0; i < 35000; ++i) deep += "a.";
  std::ofstream(dir.path / "deep.toml") << deep << "b = 1\n";
  std::ofstream(dir.path / "bad.toml") << "[controller]\nc1 = = 5\n";
  const std::string arrays = std::string(300, '[') + std::string(300, ']');
  std::ofstream(dir.path / "arrays.toml") << "x = " << arrays << "\n";
  for (const auto& [file, where, what] :
       {std::tuple{"deep.toml", ":2:1: a.a.a.a", "nested 35002 levels deep"},
        {"bad.toml", ":2:", "(syntax)"},
        {"arrays.toml", ":1:", "levels deep"}}) {
    auto s = parse("name = \"x\"\nbase = \"" + std::string(file) + "\"\n", dir.path / "study.toml");
    ASSERT_FALSE(s) << file;
    ASSERT_EQ(s.error().problems.size(), 1u) << s.error().message();
    const std::string& p = s.error().problems[0];
    EXPECT_EQ(p.rfind((dir.path / file).string() + where, 0), 0u) << p;
    EXPECT_NE(p.find(what), std::string::npos) << p;
  }
  std::string key = "controller";
  for (int i = 0; i < 40; ++i) key += ".c1";
  expect_problem("name = \"x\"\n[[grid]]\nkey = \"" + key + "\"\nvalues = [1]\n", "3:7",
                 "at most 32 parts");
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

TEST(Study, TheExampleStudiesAreValid) {
  int studies = 0;
  for (const auto& e : std::filesystem::directory_iterator(BOOMSIM_SOURCE_DIR "/assets/studies")) {
    // A study's expectations file lies beside it, as a job's does (paper.expect.toml).
    if (e.path().filename().string().ends_with(".expect.toml")) continue;
    std::ifstream in(e.path());
    std::stringstream text;
    text << in.rdbuf();
    auto s = parse_study(text.str(), e.path());
    EXPECT_TRUE(s) << e.path() << "\n" << s.error().message();
    ++studies;
  }
  EXPECT_GE(studies, 2);
}

}  // namespace
}  // namespace boomsim::server
