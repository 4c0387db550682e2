// Tests server/study/summary_columns.cc: a study's summary.csv and variants.csv are described
// column by column, in order, each with the unit of its job key row or metric and its source.
#include "server/study/summary_columns.h"

#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/study/study_run.h"
#include "tests/study_folder.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
using testing::read_text;

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  return out;
}

std::vector<std::vector<std::string>> rows_of(const fs::path& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(csv));
  for (std::string line; std::getline(in, line);) rows.push_back(cells(line));
  return rows;
}

TEST(SummaryColumns, EverySummaryColumnHasItsUnitAndSourceInOrder) {
  testing::TempFolder dir;
  const std::string text =
      "name = \"units\"\noutputs = [\"metrics\"]\n"
      "metrics = [\"settling_time.theta2\", \"peak_joint_torque.Q1\", \"lyapunov_check.passed\"]\n"
      "[job.simulation]\nduration = 0.5\n[[grid]]\nkey = \"controller.c1\"\nvalues = [10, 20]\n"
      "[[grid]]\nkey = \"vehicle.load\"\nvalues = [150]\n";
  auto study = parse_study(text, dir.path / "study.toml");
  ASSERT_TRUE(study) << study.error().message();
  auto folder = open_study_folder(*study, text, dir.path / "out");
  ASSERT_TRUE(folder) << folder.error();
  ASSERT_TRUE(run_variants(*folder, variants_to_run(*folder, true), 1, false));
  ASSERT_TRUE(write_summary(*folder));

  const std::vector<std::string> header = rows_of(dir.path / "out" / "summary.csv").front();
  const auto units = rows_of(dir.path / "out" / "summary.units.csv");
  ASSERT_EQ(units.size(), header.size() + 1);
  EXPECT_EQ(units[0], (std::vector<std::string>{"column", "unit", "source", "meaning"}));
  const std::vector<std::vector<std::string>> expected = {
      {"index", "", "study"},
      {"status", "", "study"},
      {"controller.c1", "1/s", "job:controller.c1"},
      {"vehicle.load", "kg", "job:vehicle.load"},
      {"settling_time.theta2", "s", "metrics.json:settling_time.theta2"},
      {"peak_joint_torque.Q1", "N m", "metrics.json:peak_joint_torque.Q1"},
      {"lyapunov_check.passed", "", "metrics.json:lyapunov_check.passed"}};
  ASSERT_EQ(header.size(), expected.size());
  for (std::size_t i = 0; i < header.size(); ++i) {
    EXPECT_EQ(header[i], expected[i][0]);
    EXPECT_EQ(units[i + 1][0], header[i]);
    EXPECT_EQ(units[i + 1][1], expected[i][1]) << header[i];
    EXPECT_EQ(units[i + 1][2], expected[i][2]) << header[i];
  }
  // The CSVW metadata says the same, with each column's datatype.
  const auto meta =
      nlohmann::json::parse(read_text(dir.path / "out" / "summary.csv-metadata.json"));
  EXPECT_EQ(meta["url"], "summary.csv");
  const auto& columns = meta["tableSchema"]["columns"];
  ASSERT_EQ(columns.size(), header.size());
  for (std::size_t i = 0; i < header.size(); ++i) {
    EXPECT_EQ(columns[i]["titles"], header[i]);
    EXPECT_EQ(columns[i].value("schema:unitText", ""), expected[i][1]);
    EXPECT_EQ(columns[i]["dc:source"], expected[i][2]);
  }
  EXPECT_EQ(columns[0]["datatype"], "integer");
  EXPECT_EQ(columns[1]["datatype"], "string");
  EXPECT_EQ(columns[4]["datatype"], "double");
  EXPECT_EQ(columns[6]["datatype"], "boolean");
  // variants.csv: index and the varied keys.
  const auto variants =
      nlohmann::json::parse(read_text(dir.path / "out" / "variants.csv-metadata.json"));
  ASSERT_EQ(variants["tableSchema"]["columns"].size(), 3u);
  EXPECT_EQ(variants["tableSchema"]["columns"][2]["schema:unitText"], "kg");
}

TEST(SummaryColumns, AFieldWithACommaOrAQuoteIsQuoted) {
  EXPECT_EQ(csv_field("m"), "m");
  EXPECT_EQ(csv_field("a, b"), "\"a, b\"");
  EXPECT_EQ(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
}

}  // namespace
}  // namespace boomsim::server
