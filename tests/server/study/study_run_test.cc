// Tests server/study/study_run.cc in-process: a gains grid against the closed-form error
// dynamics, summaries independent of the worker count, the folder's identity and refusals,
// failed variants, what counts as a result, and resume.
#include "server/study/study_run.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/base/atomic_file.h"
#include "server/base/number_format.h"
#include "server/study/study_answers.h"
#include "server/study/study_check.h"
#include "server/study/study_report.h"
#include "sim/reference.h"
#include "tests/study_folder.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::read_text;

// Parses `text` as DIR/../NAME.toml and opens DIR for it.
tl::expected<StudyFolder, std::string> open_folder(const std::string& text, const fs::path& dir) {
  auto study = parse_study(text, dir.parent_path() / "study.toml");
  if (!study) return tl::unexpected(study.error().message());
  return open_study_folder(*study, text, dir);
}

// Runs every variant the folder lacks and writes the summary; the counts.
VariantCounts run_all(const StudyFolder& folder, int jobs) {
  auto outcome = run_variants(folder, variants_to_run(folder, true), jobs, false);
  EXPECT_TRUE(outcome) << (outcome ? "" : outcome.error());
  auto counts = write_summary(folder);
  EXPECT_TRUE(counts) << (counts ? "" : counts.error());
  return counts ? *counts : VariantCounts{};
}

// summary.csv as rows of fields (no quoting in these tests' columns).
std::vector<std::vector<std::string>> csv_rows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

const std::string kGrid =
    "name = \"gains\"\n"
    "metrics = [\"settling_time.theta2\", \"peak_joint_torque.Q2\"]\n"
    "[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 10, 20]\n"
    "[[grid]]\nkey = \"controller.c2\"\nvalues = [5, 12, 40]\n";

// The error of the matched, fully actuated loop solves e'' + (c1 + c2) e' + (1 + c1 c2) e = 0
// (z1 = e, z2 = e' + c1 e, z2' = -c2 z2 - z1): its closed form, from e(0) and e'(0).
double error_closed_form(double c1, double c2, double e0, double v0, double t) {
  const double b = c1 + c2, k = 1 + c1 * c2;
  const double disc = b * b - 4 * k;  // (c1 - c2)^2 - 4
  if (std::abs(disc) < 1e-12) {
    const double l = -b / 2;
    return (e0 + (v0 - l * e0) * t) * std::exp(l * t);
  }
  const std::complex<double> s = std::sqrt(std::complex<double>(disc));
  const std::complex<double> l1 = (-b + s) / 2.0, l2 = (-b - s) / 2.0;
  // e = A exp(l1 t) + B exp(l2 t), A + B = e0, l1 A + l2 B = v0.
  const std::complex<double> a = (v0 - l2 * e0) / (l1 - l2), bb = e0 - a;
  return (a * std::exp(l1 * t) + bb * std::exp(l2 * t)).real();
}

TEST(StudyRun, EveryGainVariantSettlesWhenTheClosedFormOfItsErrorDynamicsDoes) {
  testing::TempFolder tmp;
  auto folder = open_folder(kGrid, tmp.path / "gains");
  ASSERT_TRUE(folder) << folder.error();
  const VariantCounts counts = run_all(*folder, 2);
  ASSERT_EQ(counts.completed, 9u);
  const auto rows = csv_rows(tmp.path / "gains" / "summary.csv");
  ASSERT_EQ(rows.size(), 10u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"index", "status", "controller.c1", "controller.c2",
                                               "settling_time.theta2", "peak_joint_torque.Q2"}));
  // The settling time's definition (docs/MODEL.md): the last time |e| is above 2 % of its peak
  // (or 100 atol), here on the closed form sampled every 10 us.
  auto job = variant_job(folder->study, 0);
  ASSERT_TRUE(job);
  const sim::Scenario& sc = job->scenario;
  const sim::ReferenceSample r0 = sim::evaluate(sc.reference, 0.0);
  const double e0 = sc.initial.x1[1] - r0.r[1], v0 = sc.initial.x2[1] - r0.r_dot[1];
  ASSERT_GT(std::abs(e0), 0.1);
  const double duration = sc.solver.duration, dt = 1e-5;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i][1], "ok");
    const double c1 = std::stod(rows[i][2]), c2 = std::stod(rows[i][3]);
    double peak = 0;
    for (double t = 0; t <= duration; t += dt)
      peak = std::max(peak, std::abs(error_closed_form(c1, c2, e0, v0, t)));
    const double band = std::max(0.02 * peak, 100 * sc.solver.atol);
    double last_out = 0;
    for (double t = 0; t <= duration; t += dt)
      if (std::abs(error_closed_form(c1, c2, e0, v0, t)) > band) last_out = t;
    EXPECT_NEAR(std::stod(rows[i][4]), last_out, sc.solver.sample_interval)
        << "c1 = " << c1 << ", c2 = " << c2;
  }
}

TEST(StudyRun, TheSummaryIsTheSameForOneWorkerAndForFour) {
  testing::TempFolder tmp;
  auto one = open_folder(kGrid, tmp.path / "one");
  auto four = open_folder(kGrid, tmp.path / "four");
  ASSERT_TRUE(one && four);
  run_all(*one, 1);
  run_all(*four, 4);
  const std::string a = read_text(tmp.path / "one" / "summary.csv");
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 10);
  EXPECT_EQ(a, read_text(tmp.path / "four" / "summary.csv"));
  EXPECT_EQ(read_text(tmp.path / "one" / "variants.csv"),
            read_text(tmp.path / "four" / "variants.csv"));
}

// A value -0 (here a grid's) is written 0 in variants.csv and summary.csv.
TEST(StudyRun, NoCsvFileWritesNegativeZero) {
  testing::TempFolder tmp;
  auto folder = open_folder(
      "name = \"signs\"\nmetrics = [\"peak_joint_torque.Q2\"]\n"
      "[[grid]]\nkey = \"initial.theta1_dot\"\nvalues = [-0.0, 0.001]\n",
      tmp.path / "signs");
  ASSERT_TRUE(folder) << folder.error();
  EXPECT_EQ(run_all(*folder, 2).completed, 2u);
  for (const char* name : {"summary.csv", "variants.csv"}) {
    const std::string text = read_text(tmp.path / "signs" / name);
    EXPECT_EQ(text.find(",-0\n"), std::string::npos) << name << ":\n" << text;
    EXPECT_EQ(text.find(",-0,"), std::string::npos) << name << ":\n" << text;
  }
  EXPECT_NE(read_text(tmp.path / "signs" / "variants.csv").find("\n0,0\n"), std::string::npos);
}

TEST(StudyRun, TheResolvedStudyBesideItsBaseGivesTheSameStudyAndVariants) {
  testing::TempFolder tmp;
  const std::string text =
      "name = \"mixed\"\n[job.simulation]\nduration = 0.5\n"
      "[[grid]]\nkey = \"controller.c1\"\nrange = { from = 1, to = 30, count = 7, log = true }\n"
      "[random]\nsamples = 5\nseed = 11\n"
      "[random.vary]\n\"vehicle.load\" = { normal = [150, 30], min = 100 }\n"
      "\"vehicle.EI2\" = { lognormal = [5e8, 0.1] }\n";
  auto study = parse_study(text, tmp.path / "s.toml");
  ASSERT_TRUE(study);
  auto folder = open_study_folder(*study, text, tmp.path / "out");
  ASSERT_TRUE(folder) << folder.error();
  ASSERT_EQ(folder->study.variant_count(), study->variant_count());
  for (std::size_t i = 0; i < study->variant_count(); ++i) {
    EXPECT_EQ(folder->study.values(i), study->values(i)) << i;
    EXPECT_EQ(folder->study.variant_text(i), study->variant_text(i)) << i;
  }
  EXPECT_EQ(resolved_study_toml(folder->study), resolved_study_toml(*study));
  // Opening it again with the same study file is the same folder.
  auto again = open_study_folder(*study, text, tmp.path / "out");
  ASSERT_TRUE(again) << again.error();
  EXPECT_EQ(again->identity, folder->identity);
}

TEST(StudyRun, AFolderHoldingAnotherStudyOrAnythingElseIsRefused) {
  testing::TempFolder tmp;
  ASSERT_TRUE(open_folder(kGrid, tmp.path / "a"));
  std::string other = kGrid;
  other.replace(other.find("[5, 12, 40]"), 11, "[5, 12, 41]");
  auto refused = open_folder(other, tmp.path / "a");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("holds another study ('gains'"), std::string::npos)
      << refused.error();
  fs::create_directories(tmp.path / "b");
  std::ofstream(tmp.path / "b" / "notes.txt") << "mine\n";
  refused = open_folder(kGrid, tmp.path / "b");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("holds no boomsim study"), std::string::npos);
  fs::create_directory_symlink(tmp.path / "a", tmp.path / "link");
  refused = open_folder(kGrid, tmp.path / "link");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("is a symbolic link"), std::string::npos);
  // An edited study.resolved.toml no longer matches the identity in study.json.
  std::ofstream(tmp.path / "a" / "study.resolved.toml", std::ios::app)
      << "# edited\nmetrics = [\"x.y\"]\n";
  auto loaded = load_study_folder(tmp.path / "a");
  EXPECT_FALSE(loaded);
}

TEST(StudyRun, FailingVariantsAreFailedRowsWithTheirMessageAndTheOthersComplete) {
  testing::TempFolder tmp;
  // 250 internal steps are enough for 2 s of the paper job, not for 5 s or 20 s.
  const std::string text =
      "name = \"partly\"\n[job.simulation]\nmax_steps = 250\n"
      "[[grid]]\nkey = \"simulation.duration\"\nvalues = [2, 20, 1, 5]\n";
  auto folder = open_folder(text, tmp.path / "p");
  ASSERT_TRUE(folder) << folder.error();
  const VariantCounts counts = run_all(*folder, 2);
  EXPECT_EQ(counts.completed, 2u);
  EXPECT_EQ(counts.failed, 2u);
  const auto rows = csv_rows(tmp.path / "p" / "summary.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[1][1], "ok");
  EXPECT_EQ(rows[2][1], "FAILED");
  EXPECT_EQ(rows[3][1], "ok");
  EXPECT_EQ(rows[4][1], "FAILED");
  for (std::size_t k = 3; k < rows[2].size(); ++k) EXPECT_EQ(rows[2][k], "") << k;
  EXPECT_NE(rows[1][3], "");
  const json summary = json::parse(read_text(tmp.path / "p" / "summary.json"));
  EXPECT_EQ(summary["failed"], 2);
  EXPECT_NE(summary["rows"][1]["message"].get<std::string>().find("max_steps = 250"),
            std::string::npos);
  std::string message;
  EXPECT_EQ(variant_state(*folder, 3, &message), VariantState::failed);
  EXPECT_NE(message.find("simulation failed at t ="), std::string::npos) << message;
  EXPECT_TRUE(fs::exists(tmp.path / "p" / "runs" / "3" / "job.toml"));
}

// The grid study run into dir.
StudyFolder completed_grid(const fs::path& dir) {
  auto folder = open_folder(kGrid, dir);
  EXPECT_TRUE(folder) << (folder ? "" : folder.error());
  run_all(*folder, 2);
  return *folder;
}

TEST(StudyRun, OnlyAWholeFolderOfThisStudyAndIndexIsAResult) {
  testing::TempFolder tmp;
  const StudyFolder folder = completed_grid(tmp.path / "g");
  const fs::path runs = tmp.path / "g" / "runs";
  for (std::size_t i = 0; i < 9; ++i) ASSERT_EQ(variant_state(folder, i), VariantState::completed);
  // Truncated metrics.json (as after a crash that lost its bytes): not a result.
  fs::resize_file(runs / "1" / "metrics.json", 10);
  // Variant 2's folder copied into 3's place: it names index 2.
  fs::remove_all(runs / "3");
  fs::copy(runs / "2", runs / "3");
  // A link in place of a variant's folder is not followed.
  fs::remove_all(runs / "4");
  fs::create_directory_symlink(runs / "5", runs / "4");
  // A folder with nothing in it.
  fs::remove_all(runs / "6");
  fs::create_directory(runs / "6");
  EXPECT_EQ(variant_state(folder, 1), VariantState::missing);
  EXPECT_EQ(variant_state(folder, 3), VariantState::missing);
  EXPECT_EQ(variant_state(folder, 4), VariantState::missing);
  EXPECT_EQ(variant_state(folder, 6), VariantState::missing);
  EXPECT_EQ(variants_to_run(folder, true), (std::vector<std::size_t>{1, 3, 4, 6}));
  // What a runner killed after publishing variant 5 (its lock) or while building it leaves.
  std::ofstream(runs / ".5.boomsim-lock");
  fs::create_directory(runs / ".5.boomsim-a1b2c3");
  // Run again, each is replaced whole; the link is replaced, not followed.
  const std::string five = read_text(runs / "5" / "manifest.json");
  EXPECT_EQ(run_all(folder, 2).completed, 9u);
  EXPECT_FALSE(fs::is_symlink(runs / "4"));
  EXPECT_EQ(read_text(runs / "5" / "manifest.json"), five);
  for (const auto& e : fs::directory_iterator(runs))
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path() << " left";
}

TEST(StudyRun, ResumeRunsExactlyTheVariantsWithoutAResult) {
  testing::TempFolder tmp;
  completed_grid(tmp.path / "g");
  const fs::path runs = tmp.path / "g" / "runs";
  std::map<std::size_t, std::string> started;
  for (std::size_t i = 0; i < 9; ++i)
    started[i] = json::parse(read_text(runs / std::to_string(i) / "manifest.json"))["started"];
  const std::string summary = read_text(tmp.path / "g" / "summary.csv");
  fs::remove_all(runs / "2");
  fs::resize_file(runs / "7" / "manifest.json", 3);
  fs::remove(tmp.path / "g" / "summary.csv");
  usleep(5000);  // a rerun's start time differs by at least its resolution (1 ms)
  auto reopened = load_study_folder(tmp.path / "g");
  ASSERT_TRUE(reopened) << reopened.error();
  ASSERT_EQ(variants_to_run(*reopened, true), (std::vector<std::size_t>{2, 7}));
  EXPECT_EQ(run_all(*reopened, 3).completed, 9u);
  for (std::size_t i = 0; i < 9; ++i) {
    const std::string now =
        json::parse(read_text(runs / std::to_string(i) / "manifest.json"))["started"];
    if (i == 2 || i == 7)
      EXPECT_NE(now, started[i]) << i;
    else
      EXPECT_EQ(now, started[i]) << i << " ran again";
  }
  EXPECT_EQ(read_text(tmp.path / "g" / "summary.csv"), summary);
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

TEST(StudyCheck, QuantilesInterpolateBetweenOrderStatistics) {
  // numpy.quantile([1, 2, 3, 4], q): 1, 1.75, 2.5, 3.85, 4.
  const std::vector<double> x = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(quantile(x, 0), 1);
  EXPECT_DOUBLE_EQ(quantile(x, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile(x, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile(x, 0.95), 3.85);
  EXPECT_DOUBLE_EQ(quantile(x, 1), 4);
  EXPECT_EQ(quantile({1, 2, INFINITY}, 1), INFINITY);
  EXPECT_DOUBLE_EQ(quantile({7}, 0.3), 7);
}

TEST(StudyCheck, BoundsOverAllVariantsNameTheWorstVariantAndCountFailures) {
  testing::TempFolder tmp;
  const StudyFolder folder = completed_grid(tmp.path / "g");
  // The largest settling time, read from the summary (an independent path to the numbers).
  const auto rows = csv_rows(tmp.path / "g" / "summary.csv");
  double largest = 0;
  std::size_t at = 0;
  std::vector<double> all;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const double x = std::stod(rows[r][4]);
    all.push_back(x);
    if (x > largest) largest = x, at = r - 1;
  }
  auto check = [&](const std::string& text) {
    auto o = check_study(folder, text, "e.toml");
    EXPECT_TRUE(o) << (o ? "" : o.error().message());
    return o ? *o : CheckOutcome{};
  };
  auto above = check("\"settling_time.theta2\" = { all_below = " + format_number(largest * 1.001) +
                     " }\nvariants = { failed = 0, missing = 0 }\n");
  EXPECT_EQ(above.failed.size(), 0u);
  EXPECT_EQ(above.passed.size(), 3u);
  auto below =
      check("\"settling_time.theta2\" = { all_below = " + format_number(largest * 0.999) + " }\n");
  ASSERT_EQ(below.failed.size(), 1u);
  EXPECT_NE(below.failed[0].find("(variant " + std::to_string(at) + ")"), std::string::npos)
      << below.failed[0];
  std::sort(all.begin(), all.end());
  const double median = all[4];  // of 9 values, the 5th
  auto q = check(
      "\"settling_time.theta2\" = { quantile = 0.5, below = " + format_number(median * 1.0001) +
      " }\n\"peak_joint_torque.Q2\" = { quantile = "
      "0.5, above = 0 }\n\"lyapunov_check.passed\" = { all_equal = true }\n");
  EXPECT_EQ(q.failed.size(), 0u) << (q.failed.empty() ? "" : q.failed[0]);
  auto q_low = check("\"settling_time.theta2\" = { quantile = 0.5, below = " +
                     format_number(median * 0.9999) + " }\n");
  EXPECT_EQ(q_low.failed.size(), 1u);
  // A missing variant counts.
  fs::remove_all(tmp.path / "g" / "runs" / "4");
  auto counted = check("variants = { missing = 0 }\n");
  ASSERT_EQ(counted.failed.size(), 1u);
  EXPECT_EQ(counted.failed[0], "variants: 1 missing of 9, expected at most 0 (4)");
}

TEST(StudyCheck, WhoPassesIsEachVariantBelowTheBoundAndTheAxisValuesWhereAllOfThemAre) {
  testing::TempFolder tmp;
  const StudyFolder folder = completed_grid(tmp.path / "g");
  // From summary.csv (index, status, c1, c2, settling_time.theta2, ...): the pass set and, per
  // axis value, whether every variant with it passes, with the median as the bound.
  const auto rows = csv_rows(tmp.path / "g" / "summary.csv");
  std::vector<double> all;
  for (std::size_t r = 1; r < rows.size(); ++r) all.push_back(std::stod(rows[r][4]));
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  const double bound = sorted[4] * 1.0001;
  std::vector<std::size_t> passing;
  std::map<std::string, bool> c1_holds, c2_holds;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const bool ok = all[r - 1] < bound;
    if (ok) passing.push_back(r - 1);
    c1_holds.try_emplace(rows[r][2], true).first->second &= ok;
    c2_holds.try_emplace(rows[r][3], true).first->second &= ok;
  }
  const std::string text =
      "\"settling_time.theta2\" = { all_below = " + format_number(bound) + " }\n";
  auto checked = check_study_verdicts(folder, text, "e.toml");
  ASSERT_TRUE(checked) << checked.error().message();
  ASSERT_EQ(checked->verdicts.size(), 1u);
  const ConditionVerdict& v = checked->verdicts[0];
  EXPECT_EQ(v.passing, passing);
  EXPECT_EQ(v.passing.size() + v.failing.size(), 9u);
  const json j = study_check_json(folder, *checked);
  const json& e = j["expectations"][0];
  EXPECT_EQ(e["pass_count"], passing.size());
  ASSERT_EQ(e["passing"].size(), passing.size());
  EXPECT_EQ(e["passing"][0]["values"]["controller.c1"], std::stod(rows[passing[0] + 1][2]));
  for (const auto& [key, holds] :
       {std::pair{"controller.c1", &c1_holds}, {"controller.c2", &c2_holds}}) {
    std::vector<double> want;
    for (const auto& [value, all_pass] : *holds)
      if (all_pass) want.push_back(std::stod(value));
    std::sort(want.begin(), want.end());
    const std::size_t k = std::string(key) == "controller.c1" ? 0 : 1;
    EXPECT_EQ(e["axes"][k]["key"], key);
    EXPECT_EQ(e["axes"][k]["holds_at"].get<std::vector<double>>(), want) << key;
  }
  // Two grid axes and no samples: a cell is one variant, no pair is listed.
  EXPECT_TRUE(e["pairs"].empty());
  // The text lists the first `shown` of each, and says how many more.
  const std::string shown = study_check_text(folder, *checked, 2);
  EXPECT_NE(shown.find("pass variant " + std::to_string(passing[0]) + " (controller.c1 = "),
            std::string::npos)
      << shown;
  EXPECT_NE(shown.find("... and " + std::to_string(v.failing.size() - 2) + " more FAIL"),
            std::string::npos)
      << shown;
  // A metric path that no variant has gets the closest one, as an unknown job key does.
  auto typo = check_study(folder, "\"setling_time.theta2\" = { all_below = 1 }\n", "e.toml");
  ASSERT_FALSE(typo);
  EXPECT_NE(typo.error().message().find("(did you mean 'settling_time.theta2'?)"),
            std::string::npos)
      << typo.error().message();
}

TEST(StudyCheck, AVariantWithoutANumberFailsEveryBound) {
  testing::TempFolder tmp;
  // 0.2 s is too short for c1 = c2 = 1 to settle: its settling time is null.
  auto folder = open_folder(
      "name = \"short\"\n[job.simulation]\nduration = 0.2\n"
      "[[grid]]\nkey = \"controller.c1\"\nvalues = [1, 40]\n",
      tmp.path / "s");
  ASSERT_TRUE(folder);
  run_all(*folder, 1);
  auto o = check_study(*folder,
                       "\"settling_time.theta2\" = { all_below = 100 }\n"
                       "\"settling_time.x\" = { quantile = 0.9, below = 100 }\n",
                       "e.toml");
  ASSERT_TRUE(o) << o.error().message();
  ASSERT_EQ(o->failed.size(), 2u);
  // Key order: settling_time.theta2, then .x.
  EXPECT_NE(o->failed[0].find("no number (null: "), std::string::npos) << o->failed[0];
  EXPECT_NE(o->failed[0].find("in variants 0"), std::string::npos) << o->failed[0];
  EXPECT_NE(o->failed[1].find("1 without a number count as the worst"), std::string::npos)
      << o->failed[1];
}

TEST(StudyCheck, EveryExpectationsErrorNamesItsLineAndKey) {
  testing::TempFolder tmp;
  const StudyFolder folder = completed_grid(tmp.path / "g");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"\"nope.x\" = { all_below = 1 }\n",
       "e.toml:1:1: nope.x: is in no completed variant's metrics.json"},
      {"\"final.platform\" = { below = 1 }\n",
       "e.toml:1:20: final.platform: has below or above without a quantile"},
      {"\"final.platform\" = { quantile = 0.5 }\n",
       "e.toml:1:20: final.platform: has a quantile but no bound"},
      {"\"final.platform\" = { quantile = 1.5, below = 1 }\n",
       "e.toml:1:33: final.platform.quantile: got 1.5"},
      {"\"final.platform\" = { all_below = \"x\" }\n", "e.toml:1:34: final.platform.all_below"},
      {"\"final.platform\" = { all_under = 1 }\n", "e.toml:1:22: final.platform.all_under"},
      {"variants = { failed = -1 }\n", "e.toml:1:23: variants.failed"},
      {"variants = { lost = 0 }\n", "e.toml:1:14: variants.lost"},
      {"\"final.platform\" = 3\n", "e.toml:1:20: final.platform: is not a table"},
      // Bounds that leave nothing between them, as a run's checks refuse above >= below.
      {"\"final.platform\" = { all_below = 1, all_above = 2 }\n",
       "e.toml:1:34: final.platform: all_above = 2 and all_below = 1 can never both hold"},
      {"\"final.platform\" = { quantile = 0.5, below = 1, above = 1 }\n",
       "e.toml:1:46: final.platform: above = 1 and below = 1 can never both hold"},
      {"", "e.toml:1:1: (expectations): the file holds no expectation"},
  };
  for (const auto& [text, want] : cases) {
    auto o = check_study(folder, text, "e.toml");
    ASSERT_FALSE(o) << text;
    EXPECT_EQ(o.error().problems.size(), 1u) << o.error().message();
    EXPECT_EQ(o.error().problems[0].rfind(want, 0), 0u) << o.error().problems[0];
  }
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

TEST(StudyReport, SpearmanIsPearsonOfTheRanksWithTiesSharingTheirMeanRank) {
  // Monotone either way, whatever the spacing.
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 10}, {0.1, 5, 7, 8}), 1.0);
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 10}, {9, 5, 2, 1}), -1.0);
  // No ties: 1 - 6 sum(d^2) / (n (n^2 - 1)); x ranks 1..5, y ranks 2 1 4 3 5: sum d^2 = 4.
  EXPECT_NEAR(spearman({1, 2, 3, 4, 5}, {20, 10, 40, 30, 50}), 1 - 6.0 * 4 / (5 * 24), 1e-15);
  // Ties: x ranks 1.5 1.5 3 4, y ranks 1 2 3 4; Pearson of those by hand: 0.9486832980505138.
  EXPECT_NEAR(spearman({7, 7, 8, 9}, {1, 2, 3, 4}), 0.9486832980505138, 1e-15);
  // Pairs without a number are left out; too few or a constant side give no number.
  EXPECT_DOUBLE_EQ(spearman({1, NAN, 2, 3}, {1, 5, 2, 3}), 1.0);
  EXPECT_TRUE(std::isnan(spearman({1, 2}, {1, 2})));
  EXPECT_TRUE(std::isnan(spearman({1, 1, 1}, {1, 2, 3})));
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

// The report shows every varied value exactly as variants.csv has it (shortest round trip).
TEST(StudyReport, TheReportsTableHoldsTheValuesAsTheyWereRun) {
  testing::TempFolder tmp;
  auto folder = open_folder(
      "name = \"r\"\n[job.simulation]\nduration = 0.3\n[random]\nsamples = 4\nseed = 3\n"
      "[random.vary]\n\"vehicle.EI2\" = { normal = [5.1e8, 1e7] }\n",
      tmp.path / "r");
  ASSERT_TRUE(folder);
  run_all(*folder, 2);
  ASSERT_TRUE(write_study_report(*folder));
  const std::string report = read_text(tmp.path / "r" / "report.html");
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string v = format_number(folder->study.values(i)[0].second);
    EXPECT_NE(report.find("<td class=num>" + v + "</td>"), std::string::npos) << v;
  }
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

// Errors that propagate: files that cannot be made durable, a result's metrics.json that cannot
// be read; and what a best-effort cleanup could not do, said once with its cause.

TEST(StudyRun, AStudyWhoseFolderCannotBeSyncedSaysSo) {
  testing::TempFolder tmp;
  auto folder = open_folder(kGrid, tmp.path / "gone");
  ASSERT_TRUE(folder) << folder.error();
  fs::remove_all(tmp.path / "gone");
  ::testing::internal::CaptureStderr();
  auto outcome = run_variants(*folder, {}, 1, false);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_FALSE(outcome);
  EXPECT_EQ(outcome.error(), "cannot open the study folder " + (tmp.path / "gone").string() +
                                 ": No such file or directory");
  // The cleanup before and after could not list runs/: said once.
  const std::string warning = "boomsim: warning: cannot list " +
                              (tmp.path / "gone" / "runs").string() +
                              " for what killed runners left in it: No such file or directory";
  EXPECT_NE(err.find(warning), std::string::npos) << err;
  EXPECT_EQ(err.find(warning), err.rfind(warning)) << err;
}

TEST(StudyRun, WhatAKilledRunnerLeftThatCannotBeRemovedIsAWarningNamingItOnce) {
  testing::TempFolder tmp;
  const StudyFolder folder = completed_grid(tmp.path / "g");
  const fs::path runs = tmp.path / "g" / "runs";
  // A folder where variant 3's lock file would be: RunFolder cannot open it to clean up.
  fs::create_directory(runs / ".3.boomsim-lock");
  ::testing::internal::CaptureStderr();
  auto outcome = run_variants(folder, {}, 1, false);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(outcome) << outcome.error();
  const std::string warning =
      "boomsim: warning: cannot remove what a killed runner left of "
      "variant 3 in " +
      runs.string() + ": cannot lock " + (runs / ".3.boomsim-lock").string() +
      ": Is a directory; left as it is\n";
  EXPECT_NE(err.find(warning), std::string::npos) << err;
  EXPECT_EQ(err.find(warning), err.rfind(warning)) << err;
  EXPECT_TRUE(fs::is_directory(runs / ".3.boomsim-lock"));
}

TEST(StudyRun, ACompletedVariantsMetricsThatCannotBeReadAreAnErrorNamingTheFile) {
  testing::TempFolder tmp;
  const StudyFolder folder = completed_grid(tmp.path / "g");
  const fs::path runs = tmp.path / "g" / "runs";
  ASSERT_TRUE(variant_metrics(folder, 1));
  EXPECT_FALSE(variant_metrics(folder, 1)->empty());
  // A variant without metrics.json has none (a failed or missing one).
  fs::remove_all(runs / "4");
  ASSERT_TRUE(variant_metrics(folder, 4));
  EXPECT_TRUE(variant_metrics(folder, 4)->empty());
  // Variant 0's metrics.json damaged in place, at its size: still a result by its manifest.
  const fs::path metrics = runs / "0" / "metrics.json";
  std::string bytes = read_text(metrics);
  bytes[0] = 'x';
  std::ofstream(metrics, std::ios::binary | std::ios::trunc) << bytes;
  ASSERT_EQ(variant_state(folder, 0), VariantState::completed);
  const std::string why = metrics.string() + " is not JSON";
  auto m = variant_metrics(folder, 0);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error(), why);
  // The summary, the check and a video pick read from it all fail with it.
  const std::string summary = read_text(tmp.path / "g" / "summary.json");
  auto counts = write_summary(folder);
  ASSERT_FALSE(counts);
  EXPECT_EQ(counts.error(), why);
  EXPECT_EQ(read_text(tmp.path / "g" / "summary.json"), summary);  // left as it was
  auto checked = check_study(folder, "\"final.platform\" = { all_below = 1 }\n", "e.toml");
  ASSERT_FALSE(checked);
  EXPECT_EQ(checked.error().problems, std::vector<std::string>{why});
  EXPECT_TRUE(checked.error().of_the_folder);  // boomsim check says it as such: exit 1
  // final.platform is not a summary column: the pick reads it from each variant.
  const VideoPick pick{VideoPick::Kind::best, 0, "final.platform", "best:final.platform"};
  auto picked = resolve_pick(folder, pick);
  ASSERT_FALSE(picked);
  EXPECT_EQ(picked.error(), why);
}

}  // namespace
}  // namespace boomsim::server
