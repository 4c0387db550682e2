// Tests server/outputs/csv_metadata.cc: the CSVW metadata beside each of a run's CSV files has an
// entry for every header cell, in order, with the unit of the column tables that wrote it.
#include "server/outputs/csv_metadata.h"

#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/job/job.h"
#include "server/outputs/trajectory_csv_derived.h"
#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> header_of(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> cells;
  std::stringstream cells_in(line);
  while (std::getline(cells_in, cell, ',')) cells.push_back(cell);
  return cells;
}

nlohmann::json metadata_of(const fs::path& csv) {
  std::ifstream in(csv_metadata_path(csv));
  return nlohmann::json::parse(in);
}

// Every header cell has its column, in order: the cell as `titles` and `name`, a datatype, the
// unit `units` gives as schema:unitText (absent where it gives none).
void expect_described(const fs::path& csv, const std::map<std::string, std::string>& units) {
  const nlohmann::json meta = metadata_of(csv);
  EXPECT_EQ(meta["@context"], "http://www.w3.org/ns/csvw");
  EXPECT_EQ(meta["url"], csv.filename().string());
  const std::vector<std::string> header = header_of(csv);
  const nlohmann::json& columns = meta["tableSchema"]["columns"];
  ASSERT_EQ(columns.size(), header.size()) << csv;
  for (std::size_t i = 0; i < header.size(); ++i) {
    const nlohmann::json& c = columns[i];
    EXPECT_EQ(c["titles"], header[i]);
    EXPECT_EQ(c["name"], header[i]);  // every name boomsim writes is a CSVW variable as it is
    EXPECT_TRUE(c["datatype"] == "double" || c["datatype"] == "integer") << header[i];
    EXPECT_FALSE(c.value("dc:description", "").empty()) << header[i];
    const std::string unit = units.at(header[i]);
    if (unit.empty()) {
      EXPECT_FALSE(c.contains("schema:unitText")) << header[i];
    } else {
      EXPECT_EQ(c.value("schema:unitText", ""), unit) << header[i];
    }
  }
}

// A platform-path job that asks for every derived column.
Job every_column_job() {
  std::string columns;
  for (const auto& [value, name] : EnumNames<DerivedColumn>::names)
    columns += (columns.empty() ? "\"" : ", \"") + std::string(name) + "\"";
  auto job = parse_job(
      "[reference]\nkind = \"platform-path\"\nwaypoints = [[-4, 13], [-2, 12]]\n"
      "[simulation]\nduration = 0.05\n[csv]\ncolumns = [" +
          columns + "]\n",
      "every.toml");
  EXPECT_TRUE(job) << job.error().message();
  return *job;
}

TEST(CsvMetadata, TheTrajectorysEveryColumnInOrderWithTheColumnTablesUnit) {
  testing::TempFolder dir;
  const Job job = every_column_job();
  auto traj = sim::simulate(job.scenario);
  ASSERT_TRUE(traj);
  // Every extra column too: the table of all of them, then the derived ones.
  std::vector<CsvColumn> columns = trajectory_columns(~0u);
  for (const auto& [value, name] : EnumNames<DerivedColumn>::names) {
    if (value != DerivedColumn::sway_x && value != DerivedColumn::sway_y)
      columns.push_back(derived_column(value, job.scenario));
  }
  const fs::path csv = dir.path / "trajectory.csv";
  ASSERT_TRUE(write_trajectory_csv(*traj, csv, columns));
  ASSERT_TRUE(write_csv_metadata(csv, "a trajectory", describe_columns(columns)));
  std::map<std::string, std::string> units;
  for (const CsvColumn& c : trajectory_columns(~0u)) units[c.name] = c.unit;
  // The derived columns' units, spelt out.
  const std::map<std::string, std::string> derived = {
      {"cross_track", "m"},      {"along_track", "m"},
      {"platform_speed", "m/s"}, {"platform_accel", "m/s^2"},
      {"platform_vx", "m/s"},    {"platform_vy", "m/s"},
      {"platform_ax", "m/s^2"},  {"platform_ay", "m/s^2"},
      {"platform_error", "m"},   {"joint2", "rad"}};
  units.insert(derived.begin(), derived.end());
  expect_described(csv, units);
  EXPECT_EQ(header_of(csv).size(), trajectory_columns(~0u).size() + derived.size());
  EXPECT_EQ(metadata_of(csv)["tableSchema"]["columns"][0]["dc:description"], "time");
}

TEST(CsvMetadata, MeasuredAndStepsAreDescribedAsTheyAreWritten) {
  testing::TempFolder dir;
  sim::Trajectory traj;
  traj.samples.emplace_back();
  traj.steps.push_back({0.1, 0.01, 2});
  traj.measured.push_back({0, sim::Vector6::Zero(), sim::Vector6::Zero()});
  const fs::path measured = dir.path / "measured.csv", steps = dir.path / "steps.csv";
  ASSERT_TRUE(write_measured_csv(traj, measured));
  ASSERT_TRUE(write_csv_metadata(measured, "measured", measured_csv_columns()));
  ASSERT_TRUE(write_steps_csv(traj, steps));
  ASSERT_TRUE(write_csv_metadata(steps, "steps", steps_csv_columns()));
  std::map<std::string, std::string> units;
  for (const CsvColumn& c : trajectory_columns()) units[c.name] = c.unit;
  expect_described(measured, units);
  expect_described(steps, {{"t", "s"}, {"h", "s"}, {"order", ""}});
  EXPECT_EQ(metadata_of(steps)["tableSchema"]["columns"][2]["datatype"], "integer");
}

TEST(CsvMetadata, ANameOutsideCsvwsVariablesIsPercentEncodedItsTitleKept) {
  const auto meta = nlohmann::json::parse(csv_metadata_json(
      "summary.csv", "s",
      {{"vehicle.damping[0]", "", "double", "x", "job"}, {"_x", "", "string", "y", ""}}));
  EXPECT_EQ(meta["tableSchema"]["columns"][0]["name"], "vehicle.damping%5B0%5D");
  EXPECT_EQ(meta["tableSchema"]["columns"][0]["titles"], "vehicle.damping[0]");
  EXPECT_EQ(meta["tableSchema"]["columns"][0]["dc:source"], "job");
  EXPECT_EQ(meta["tableSchema"]["columns"][1]["name"], "%5Fx");
}

}  // namespace
}  // namespace boomsim::server
