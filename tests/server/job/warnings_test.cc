// Tests server/job/warnings.cc: each warning at its key's line and column with its wording, the
// gravity torque against the closed form of rigid booms, and that clean jobs (the paper's default
// and every example in assets/jobs/) give none.
#include "server/job/warnings.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "server/job/job.h"
#include "sim/model.h"

namespace boomsim::server {
namespace {

std::vector<JobWarning> warnings_of(const std::string& text) {
  auto job = parse_job(text, "job.toml");
  if (!job) {
    ADD_FAILURE() << "not a valid job:\n" << job.error().message() << text;
    return {};
  }
  return job_warnings(text, "job.toml", *job);
}

// The one warning of `text`: its line as printed, which must start with "job.toml:WHERE: KEY:
// warning: " and hold `what`.
void expect_only_warning(const std::string& text, const std::string& where, const std::string& key,
                         const std::string& what) {
  const std::vector<JobWarning> w = warnings_of(text);
  ASSERT_EQ(w.size(), 1u) << warnings_text(w) << text;
  const std::string line = w.front().text();
  EXPECT_EQ(line.rfind("job.toml:" + where + ": " + key + ": warning: ", 0), 0u) << line;
  EXPECT_NE(line.find(what), std::string::npos) << line;
  EXPECT_EQ(w.front().key, key);
}

TEST(Warnings, AnAngleBeyondTwoPiIsDegrees) {
  expect_only_warning("[initial]\ntheta1 = 60\n", "2:10", "initial.theta1",
                      "60 rad is beyond ±2π, a whole number of tens: degrees? the unit is rad "
                      "(60° is 1.0472 rad)");
  expect_only_warning("[initial]\ntheta2 = 7.5\n", "2:10", "initial.theta2",
                      "degrees? the unit is rad");
  expect_only_warning("[reference]\nkind = \"quintic\"\ntheta2_end = 90\n", "3:14",
                      "reference.theta2_end", "degrees? the unit is rad");
  expect_only_warning("[reference]\nkind = \"ramp\"\ntheta1 = -30\n", "3:10", "reference.theta1",
                      "degrees? the unit is rad");
  expect_only_warning("[vehicle]\ntheta2_range = [-1, 90]\n", "2:21", "vehicle.theta2_range[1]",
                      "degrees? the unit is rad");
  expect_only_warning("[vehicle]\njoint2_range = [-90, 3]\n", "2:17", "vehicle.joint2_range[0]",
                      "degrees? the unit is rad");
  // Within ±2π, even a whole number, is an angle in rad.
  EXPECT_TRUE(warnings_of("[initial]\ntheta1 = 2\ntheta2 = -6\n").empty());
}

TEST(Warnings, AControllerPeriodOrDelayOfFiftyMillisecondsOrMoreIsMilliseconds) {
  expect_only_warning("[controller]\nsample_period = 1\n", "2:17", "controller.sample_period",
                      "1 s is 0.05 s or more, slow for a boom controller: ms? the unit is s (1 ms "
                      "is 0.001 s)");
  expect_only_warning("[controller]\nsample_period = 0.001\ndelay = 0.5\n", "3:9",
                      "controller.delay", "ms? the unit is s");
  EXPECT_TRUE(warnings_of("[controller]\nsample_period = 0.01\ndelay = 0.02\n").empty());
}

// The closed form of rigid booms at rest: (½ m1 + m2 + load) g l1 cos θ1 on joint 1 and
// (½ m2 + load) g l2 cos θ2 on joint 2, for every model variant.
TEST(Warnings, TheHoldingTorqueIsTheRigidBoomsGravity) {
  for (sim::ModelVariant model :
       {sim::ModelVariant::paper, sim::ModelVariant::consistent, sim::ModelVariant::full}) {
    sim::VehicleParameters p;
    p.model = model;
    const sim::Scenario sc;
    const double t1 = sc.initial.x1[0], t2 = sc.initial.x1[1];
    const Eigen::Vector2d hold = holding_torques(p, sc.initial.x1);
    const double g1 = (0.5 * p.m1 + p.m2 + p.load) * p.g * p.l1 * std::cos(t1);
    const double g2 = (0.5 * p.m2 + p.load) * p.g * p.l2 * std::cos(t2);
    EXPECT_NEAR(hold[0], g1, 1e-9 * std::abs(g1)) << to_string(model);
    EXPECT_NEAR(hold[1], g2, 1e-9 * std::abs(g2)) << to_string(model);
  }
}

TEST(Warnings, ATorqueLimitBelowGravityCannotHoldTheBooms) {
  // At the paper's start gravity needs 3.77e4 N m on joint 1 and 3.07e4 on joint 2.
  const std::string both = "[actuators]\ntorque_limit = [38, 31]\n";
  const std::vector<JobWarning> w = warnings_of(both);
  ASSERT_EQ(w.size(), 2u) << warnings_text(w);
  EXPECT_EQ(w[0].text().rfind("job.toml:2:17: actuators.torque_limit[0]: warning: joint 1's limit "
                              "38 N·m is below the ",
                              0),
            0u)
      << w[0].text();
  EXPECT_NE(w[0].text().find("cannot hold the booms: kN·m? the unit is N·m"), std::string::npos);
  EXPECT_EQ(w[1].key, "actuators.torque_limit[1]");
  EXPECT_EQ(w[1].column, 21);
  expect_only_warning("[actuators]\ntorque_limit = 35000\n", "2:16", "actuators.torque_limit",
                      "joint 1's limit 35000 N·m is below the 37669 N·m that gravity needs");
  EXPECT_TRUE(warnings_of("[actuators]\ntorque_limit = 40000\n").empty());
  EXPECT_TRUE(warnings_of("[actuators]\ntorque_limit = [0, 0]\n").empty());  // 0: none
}

const std::string kPath =
    "[reference]\nkind = \"platform-path\"\nwaypoints = [[4.0, 10.0], [5.0, 9.0]]\n";

TEST(Warnings, AStartMoreThanOneCentimetreFromThePathIsNamed) {
  // The paper's start is at about [3.65, 10.72]: the waypoint's position, named by it.
  expect_only_warning(kPath, "3:14", "reference.waypoints[0]",
                      "m from the path's first waypoint [4, 10]: the booms jump to the path at "
                      "the start (the unit is m");
  expect_only_warning("[initial]\nplatform = [4.0, 10.05]\n" + kPath, "2:12", "initial.platform",
                      "0.05 m from the path's first waypoint");
  EXPECT_TRUE(warnings_of("[initial]\nplatform = [4.0, 10.005]\n" + kPath).empty());
}

TEST(Warnings, ARunThatEndsBeforeItsMoveIsTooShort) {
  expect_only_warning(
      "[reference]\nkind = \"quintic\"\n[simulation]\nduration = 5\n", "4:12",
      "simulation.duration",
      "the run ends at 5 s, before the move does at 10 s: too short? the unit is s");
  // The shaper's delay is part of the move.
  expect_only_warning(
      "[reference]\nkind = \"quintic\"\nshaper = \"zv\"\nshaper_frequency = 0.5\n"
      "[simulation]\nduration = 10.5\n",
      "6:12", "simulation.duration", "before the move does at 11 s");
  expect_only_warning(
      "[initial]\nplatform = [4.0, 10.0]\n" + kPath + "[simulation]\nduration = 1\n", "7:12",
      "simulation.duration", "before the path does at");
  EXPECT_TRUE(
      warnings_of("[reference]\nkind = \"quintic\"\n[simulation]\nduration = 10\n").empty());
}

TEST(Warnings, ThePapersJobAndEveryExampleJobGiveNone) {
  EXPECT_TRUE(warnings_of(std::string(default_job_text())).empty());
  int jobs = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(
           std::filesystem::path(BOOMSIM_SOURCE_DIR) / "assets" / "jobs")) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".toml" || name.ends_with(".expect.toml")) continue;
    std::ifstream in(entry.path());
    std::ostringstream text;
    text << in.rdbuf();
    const std::vector<JobWarning> w = warnings_of(text.str());
    EXPECT_TRUE(w.empty()) << entry.path() << ":\n" << warnings_text(w);
    ++jobs;
  }
  EXPECT_GT(jobs, 10);
}

}  // namespace
}  // namespace boomsim::server
