// Tests server/outputs/trajectory_csv_derived.cc: each derived column against an independent
// reference (a brute-force distance to the densely sampled path; central differences of the
// samples), and the job's columns appended once, in its order.
#include "server/outputs/trajectory_csv_derived.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "server/job/job.h"
#include "sim/path.h"

namespace boomsim::server {
namespace {

// A three-segment platform path with a corner each way, 2 m/s² and 0.5 m/s, from its start.
constexpr const char* kPathJob = R"(
[reference]
kind = "platform-path"
waypoints = [[-4, 13], [-2, 12], [-1.5, 10.5], [-3, 9.5]]
max_speed = 0.5
max_accel = 2
[initial]
platform = [-4, 13]  # on the path: no transient to ring the booms' 74-300 Hz modes
[simulation]
duration = 3
sample_interval = 0.001
[csv]
columns = ["platform_speed", "platform_accel", "cross_track", "along_track", "platform_vx",
           "platform_ay", "platform_error", "joint2", "sway_x"]
)";

Job path_job() {
  auto job = parse_job(kPathJob, "path.toml");
  EXPECT_TRUE(job) << job.error().message();
  return *job;
}

const CsvColumn& column(const std::vector<CsvColumn>& columns, const std::string& name) {
  const auto it = std::find_if(columns.begin(), columns.end(),
                               [&](const CsvColumn& c) { return c.name == name; });
  EXPECT_NE(it, columns.end()) << name;
  return *it;
}

TEST(TrajectoryCsvDerived, TheJobsColumnsComeAfterTheOthersOnceInItsOrder) {
  const Job job = path_job();
  const std::vector<CsvColumn> columns = trajectory_csv_columns(job.scenario, job.csv_columns);
  const std::vector<CsvColumn>& own = trajectory_columns(csv_extras(job.scenario));
  ASSERT_EQ(columns.size(), own.size() + job.csv_columns.size());
  for (std::size_t i = 0; i < job.csv_columns.size(); ++i) {
    EXPECT_EQ(columns[own.size() + i].name, to_string(job.csv_columns[i]));
    EXPECT_FALSE(columns[own.size() + i].unit.empty());
    EXPECT_FALSE(columns[own.size() + i].meaning.empty());
  }
  // Clamped-free booms write sway_x anyway: asking for it adds nothing.
  sim::Scenario clamped = job.scenario;
  clamped.vehicle.modes = sim::ModeFamily::clamped_free;
  const auto with_sway = trajectory_csv_columns(clamped, {DerivedColumn::sway_x});
  EXPECT_EQ(std::count_if(with_sway.begin(), with_sway.end(),
                          [](const CsvColumn& c) { return c.name == "sway_x"; }),
            1);
  EXPECT_EQ(with_sway.size(), trajectory_columns(csv_extras(clamped)).size());
}

// The path as 200001 points a segment, each with its arc length from the start.
struct DensePath {
  std::vector<Eigen::Vector2d> points;
  std::vector<double> arcs;
  double spacing = 0;  // the largest distance between neighbours
  explicit DensePath(const std::vector<Eigen::Vector2d>& waypoints) {
    constexpr int kPerSegment = 200000;
    double before = 0;
    for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
      const double length = (waypoints[i + 1] - waypoints[i]).norm();
      spacing = std::max(spacing, length / kPerSegment);
      for (int k = 0; k <= kPerSegment; ++k) {
        const double u = static_cast<double>(k) / kPerSegment;
        points.push_back(waypoints[i] + u * (waypoints[i + 1] - waypoints[i]));
        arcs.push_back(before + u * length);
      }
      before += length;
    }
  }
  // The nearest point's distance and arc.
  std::pair<double, double> nearest(const Eigen::Vector2d& p) const {
    std::size_t best = 0;
    double best_distance = INFINITY;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double d = (points[i] - p).squaredNorm();
      if (d < best_distance) best_distance = d, best = i;
    }
    return {std::sqrt(best_distance), arcs[best]};
  }
};

// Platforms up to 0.3 m off the reference at random times along the path (segments of 1.1 m or
// more, so the nearest point is on the reference's segment or a neighbour): cross-track is the
// brute-force distance to the dense path, along-track the arc of its nearest point less the
// reference's (the reference's own nearest point), each within the points' spacing.
TEST(TrajectoryCsvDerived, CrossAndAlongTrackAreTheBruteForceDistanceAndArcOnTheDensePath) {
  const Job job = path_job();
  const sim::PlatformPath& path = *job.scenario.reference.path();
  const DensePath dense(path.waypoints);
  const CsvColumn cross = derived_column(DerivedColumn::cross_track, job.scenario);
  const CsvColumn along = derived_column(DerivedColumn::along_track, job.scenario);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> time(0, path.plan.end + 0.5), offset(-0.3, 0.3);
  const double tolerance = dense.spacing;  // 1e-5 m here
  ASSERT_LT(tolerance, 2e-5);
  for (int k = 0; k < 40; ++k) {
    sim::Sample s;
    s.t = time(random);
    Eigen::Vector2d p, v, a;
    sim::platform_reference(path, s.t, p, v, a);
    s.platform = p + Eigen::Vector2d(offset(random), offset(random));
    const auto [distance, arc] = dense.nearest(s.platform);
    const double reference_arc = dense.nearest(p).second;
    EXPECT_NEAR(cross.get(s), distance, tolerance) << "t = " << s.t;
    EXPECT_NEAR(along.get(s), arc - reference_arc, 2 * tolerance) << "t = " << s.t;
  }
}

// On a simulated run of the path at 1 kHz: the speed and acceleration are the norms of the
// model's velocity and acceleration at the sample, and those agree with central differences of
// the samples (position for the velocity, the model's velocity for the acceleration) within
// 5e-6 m/s and 5e-6 m/s²: the differences' own error, O(dt²), and the solver's (rtol 1e-8).
TEST(TrajectoryCsvDerived, SpeedAndAccelerationAreTheModelsAndAgreeWithCentralDifferences) {
  const Job job = path_job();
  auto traj = sim::simulate(job.scenario);
  ASSERT_TRUE(traj) << traj.error().message;
  const std::vector<CsvColumn> columns = trajectory_csv_columns(job.scenario, job.csv_columns);
  const CsvColumn& speed = column(columns, "platform_speed");
  const CsvColumn& accel = column(columns, "platform_accel");
  const CsvColumn& vx = column(columns, "platform_vx");
  const CsvColumn& ay = column(columns, "platform_ay");
  const auto& samples = traj->samples;
  const double dt = job.scenario.solver.sample_interval;
  double peak_speed = 0, worst_speed = 0, worst_accel = 0;
  for (std::size_t k = 1; k + 1 < samples.size(); ++k) {
    const sim::Sample& s = samples[k];
    EXPECT_EQ(speed.get(s), s.platform_velocity.norm());
    EXPECT_EQ(accel.get(s), s.platform_acceleration.norm());
    EXPECT_EQ(vx.get(s), s.platform_velocity.x());
    EXPECT_EQ(ay.get(s), s.platform_acceleration.y());
    const Eigen::Vector2d v = (samples[k + 1].platform - samples[k - 1].platform) / (2 * dt);
    const Eigen::Vector2d a =
        (samples[k + 1].platform_velocity - samples[k - 1].platform_velocity) / (2 * dt);
    peak_speed = std::max(peak_speed, speed.get(s));
    worst_speed = std::max(worst_speed, std::abs(speed.get(s) - v.norm()));
    worst_accel = std::max(worst_accel, std::abs(accel.get(s) - a.norm()));
  }
  EXPECT_GT(peak_speed, 0.4);  // the path is travelled
  // Measured: 1.4e-6 m/s and 1.4e-6 m/s² at worst (of a peak 0.42 m/s and 0.18 m/s²).
  EXPECT_LT(worst_speed, 5e-6) << "m/s";
  EXPECT_LT(worst_accel, 5e-6) << "m/s^2";
}

TEST(TrajectoryCsvDerived, JointTwoPlatformErrorAndSwayAreTheSamplesOwn) {
  const Job job = path_job();
  sim::Sample s;
  s.x1[0] = 2.0;
  s.x1[1] = 0.5;
  s.platform = {3, 4};
  s.platform_ref = {0, 0};
  s.sway = {1e-3, -2e-3};
  EXPECT_EQ(derived_column(DerivedColumn::joint2, job.scenario).get(s), 0.5 - 2.0);
  EXPECT_EQ(derived_column(DerivedColumn::platform_error, job.scenario).get(s), 5.0);
  EXPECT_EQ(derived_column(DerivedColumn::sway_y, job.scenario).get(s), -2e-3);
}

}  // namespace
}  // namespace boomsim::server
