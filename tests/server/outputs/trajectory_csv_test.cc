// Tests server/outputs/trajectory_csv.cc: the header, every number reads back to the same double,
// and what is read back (trajectory and steps) is checked, not guessed.
#include "server/outputs/trajectory_csv.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "sim/simulate.h"
#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

std::vector<double> parse_row(const std::string& line) {
  std::vector<double> out;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) out.push_back(std::stod(cell));
  return out;
}

TEST(TrajectoryCsv, EveryColumnHasItsSiUnit) {
  const std::map<std::string, std::string> expected = {
      {"t", "s"},         {"theta1", "rad"},   {"q22", "m"},      {"theta2_dot", "rad/s"},
      {"q11_dot", "m/s"}, {"Q2", "N m"},       {"Q3", "N"},       {"r1", "rad"},
      {"r6", "m"},        {"e_theta2", "rad"}, {"x_ref", "m"},    {"e_y", "m"},
      {"energy", "J"},    {"lyapunov", ""},    {"Q1_cmd", "N m"}, {"wind_Fy", "N"},
      {"load", "kg"},     {"sway_x", "m"},     {"tip2", "m"},     {"R_front", "N"}};
  std::map<std::string, std::string> units;
  for (const CsvColumn& c : trajectory_columns(~0u)) units[c.name] = c.unit;
  for (const auto& [name, unit] : expected) EXPECT_EQ(units.at(name), unit) << name;
  for (const auto& [name, unit] : units) {
    if (name != "lyapunov") {
      EXPECT_FALSE(unit.empty()) << name;
    }
  }
}

TEST(TrajectoryCsv, RoundTripsEveryNumberExactly) {
  sim::Scenario s;
  s.solver.duration = 0.5;
  s.initial.x1[sim::kQ11] = 1e-3;
  auto traj = sim::simulate(s);
  ASSERT_TRUE(traj);
  const fs::path path = fs::temp_directory_path() / ("boomsim-csv-" + std::to_string(getpid()));
  ASSERT_TRUE(write_trajectory_csv(*traj, path));
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, trajectory_csv_header());
  // The documented header (README), spelt out: the columns are a published format.
  EXPECT_EQ(header,
            "t,theta1,theta2,q11,q12,q21,q22,theta1_dot,theta2_dot,q11_dot,q12_dot,q21_dot,"
            "q22_dot,Q1,Q2,Q3,Q4,Q5,Q6,r1,r2,r3,r4,r5,r6,e_theta1,e_theta2,x,y,x_ref,y_ref,e_x,"
            "e_y,energy,lyapunov");
  std::string line;
  std::size_t k = 0;
  while (std::getline(in, line)) {
    const std::vector<double> row = parse_row(line);
    ASSERT_EQ(row.size(), 35u);
    const sim::Sample& sample = traj->samples.at(k++);
    EXPECT_EQ(row[0], sample.t);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(row[1 + i], sample.x1[i]);
      EXPECT_EQ(row[7 + i], sample.x2[i]);
      EXPECT_EQ(row[13 + i], sample.Q[i]);
      EXPECT_EQ(row[19 + i], sample.r[i]);
    }
    EXPECT_EQ(row[26], sample.x1[1] - sample.r[1]);
    EXPECT_EQ(row[31], sample.platform.x() - sample.platform_ref.x());
    EXPECT_EQ(row[33], sample.energy);
    EXPECT_EQ(row[34], sample.lyapunov);
  }
  EXPECT_EQ(k, traj->samples.size());
  fs::remove(path);
}

// A value that is -0 (a product with a zero, a negated zero reference) is written 0 in every CSV
// file of a run: trajectory.csv, steps.csv, measured.csv.
TEST(TrajectoryCsv, NegativeZeroIsWrittenAsZero) {
  boomsim::testing::TempFolder dir;
  sim::Trajectory traj;
  sim::Sample sample;
  sample.t = -0.0;
  sample.x1.setConstant(-0.0);
  sample.x2.setConstant(-0.0);
  sample.r.setConstant(-0.0);
  sample.platform << -0.0, -0.0;
  sample.energy = -0.0;
  traj.samples.push_back(sample);
  traj.steps.push_back({-0.0, -0.0, 1});
  traj.measured.push_back({-0.0, sample.x1, sample.x2});
  ASSERT_TRUE(write_trajectory_csv(traj, dir.path / "trajectory.csv"));
  ASSERT_TRUE(write_steps_csv(traj, dir.path / "steps.csv"));
  ASSERT_TRUE(write_measured_csv(traj, dir.path / "measured.csv"));
  for (const char* name : {"trajectory.csv", "steps.csv", "measured.csv"}) {
    std::ifstream in(dir.path / name);
    std::string header, row;
    std::getline(in, header);
    ASSERT_TRUE(std::getline(in, row)) << name;
    EXPECT_EQ(("," + row + ",").find(",-0,"), std::string::npos) << name << ": " << row;
    EXPECT_EQ(row.rfind("0,", 0), 0u) << name << ": " << row;
  }
}

// A 0.2 s paper run written into `dir` as a run writes it: trajectory.csv and steps.csv.
sim::Trajectory written_run(const fs::path& dir, sim::Scenario& s) {
  s.solver.duration = 0.2;
  auto traj = sim::simulate(s);
  EXPECT_TRUE(traj);
  EXPECT_TRUE(write_trajectory_csv(*traj, dir / "trajectory.csv"));
  EXPECT_TRUE(write_steps_csv(*traj, dir / "steps.csv"));
  return *traj;
}

TEST(TrajectoryCsv, ReadsBackTrajectoryAndStepsAndRefusesAForeignStepsFile) {
  boomsim::testing::TempFolder dir;
  sim::Scenario s;
  const auto traj = std::optional(written_run(dir.path, s));
  auto back = read_trajectory_csv(dir.path / "trajectory.csv", csv_bounds(s.solver));
  ASSERT_TRUE(back) << back.error();
  ASSERT_EQ(back->samples.size(), traj->samples.size());
  ASSERT_EQ(back->steps.size(), traj->steps.size());
  EXPECT_EQ(back->steps.back().h, traj->steps.back().h);
  EXPECT_EQ(back->samples.back().x1, traj->samples.back().x1);

  std::ofstream(dir.path / "steps.csv") << "time,step\n0,1\n";  // someone else's file
  auto foreign = read_trajectory_csv(dir.path / "trajectory.csv", csv_bounds(s.solver));
  ASSERT_FALSE(foreign);
  EXPECT_NE(foreign.error().find("steps.csv:1:"), std::string::npos) << foreign.error();

  fs::remove(dir.path / "steps.csv");
  fs::create_directory(dir.path / "steps.csv");  // there, but not readable as a file
  EXPECT_FALSE(read_trajectory_csv(dir.path / "trajectory.csv", csv_bounds(s.solver)));

  fs::remove(dir.path / "steps.csv");  // absent: the samples alone
  auto alone = read_trajectory_csv(dir.path / "trajectory.csv", csv_bounds(s.solver));
  ASSERT_TRUE(alone) << alone.error();
  EXPECT_TRUE(alone->steps.empty());
}

// A run folder is another user's file: a FIFO is refused at once (not waited on), a link is not
// followed, and a file larger than the job's samples (or steps) can fill is refused before it is
// read.
TEST(TrajectoryCsv, AFifoALinkOrAFileLargerThanTheJobAllowsIsRefusedBeforeItIsRead) {
  boomsim::testing::TempFolder dir;
  sim::Scenario s;
  const sim::Trajectory traj = written_run(dir.path, s);
  const fs::path csv = dir.path / "trajectory.csv";
  const CsvBounds bounds = csv_bounds(s.solver);
  EXPECT_EQ(bounds.samples, traj.samples.size());
  ASSERT_TRUE(read_trajectory_csv(csv, bounds));

  // The job of a tenth of the samples: this file is larger than any it could write.
  CsvBounds small = bounds;
  small.samples /= 10;
  auto over = read_trajectory_csv(csv, small);
  ASSERT_FALSE(over);
  EXPECT_NE(over.error().find("is larger than"), std::string::npos) << over.error();
  CsvBounds few_steps = bounds;
  few_steps.steps = 1;
  EXPECT_FALSE(read_trajectory_csv(csv, few_steps));

  fs::rename(dir.path / "steps.csv", dir.path / "real_steps.csv");
  ASSERT_EQ(mkfifo((dir.path / "steps.csv").c_str(), 0600), 0);
  auto fifo = read_trajectory_csv(csv, bounds);  // returns at once: nothing writes the FIFO
  ASSERT_FALSE(fifo);
  EXPECT_NE(fifo.error().find("not a regular file"), std::string::npos) << fifo.error();
  fs::remove(dir.path / "steps.csv");

  fs::rename(csv, dir.path / "real.csv");
  fs::create_symlink(dir.path / "real.csv", csv);
  EXPECT_FALSE(read_trajectory_csv(csv, bounds));
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

TEST(TrajectoryCsv, TheFeatureColumnsAreAppendedOnlyWhereTheJobHasThemAndReadBack) {
  sim::Scenario s;
  s.solver.duration = 0.5;
  s.controller.timing = sim::SampledTiming{0.01};
  s.actuators.torque_limit = {2e5, 1e5};
  s.disturbance.wind_speed = 10;
  s.disturbance.payload_steps = {{0.25, 200}};
  auto traj = sim::simulate(s);
  ASSERT_TRUE(traj) << traj.error().message;
  const unsigned extras = csv_extras(s);
  EXPECT_EQ(extras, kCommandColumns | kWindColumns | kLoadColumn);
  EXPECT_EQ(csv_extras(sim::Scenario{}), 0u);
  EXPECT_TRUE(trajectory_csv_header(extras).ends_with(
      ",energy,lyapunov,Q1_cmd,Q2_cmd,wind_Fx,wind_Fy,load"));
  testing::TempFolder dir;
  ASSERT_TRUE(write_trajectory_csv(*traj, dir.path / "trajectory.csv", extras));
  auto back = read_trajectory_csv(dir.path / "trajectory.csv", csv_bounds(s.solver));
  ASSERT_TRUE(back) << back.error();
  ASSERT_EQ(back->samples.size(), traj->samples.size());
  for (std::size_t k = 0; k < traj->samples.size(); ++k) {
    EXPECT_EQ(back->samples[k].Q_cmd, traj->samples[k].Q_cmd);
    EXPECT_EQ(back->samples[k].wind_force, traj->samples[k].wind_force);
    EXPECT_EQ(back->samples[k].load, traj->samples[k].load);
  }
  EXPECT_EQ(back->samples.back().load, 200);
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

// A job's derived columns ([csv] columns) follow the others; the reader skips them, and refuses a
// header that adds anything else, or a derived column twice.
TEST(TrajectoryCsv, DerivedColumnsAfterTheOthersAreSkippedOnReadingAnythingElseRefused) {
  testing::TempFolder dir;
  sim::Scenario s;
  const sim::Trajectory traj = written_run(dir.path, s);
  std::vector<CsvColumn> columns = trajectory_columns();
  columns.push_back({"joint2", "rad", [](const sim::Sample& x) { return x.x1[1] - x.x1[0]; },
                     nullptr, "theta2 - theta1"});
  columns.push_back({"platform_speed", "m/s",
                     [](const sim::Sample& x) { return x.platform_velocity.norm(); }, nullptr,
                     "speed"});
  const fs::path csv = dir.path / "trajectory.csv";
  ASSERT_TRUE(write_trajectory_csv(traj, csv, columns));
  auto back = read_trajectory_csv(csv, csv_bounds(s.solver));
  ASSERT_TRUE(back) << back.error();
  ASSERT_EQ(back->samples.size(), traj.samples.size());
  EXPECT_EQ(back->samples.back().x1, traj.samples.back().x1);
  for (const char* other : {"wind_speed", "joint2"}) {
    columns.push_back({other, "", [](const sim::Sample&) { return 0.0; }, nullptr, ""});
    ASSERT_TRUE(write_trajectory_csv(traj, csv, columns));
    EXPECT_FALSE(read_trajectory_csv(csv, csv_bounds(s.solver))) << other;
    columns.pop_back();
  }
}

}  // namespace
}  // namespace boomsim::server
