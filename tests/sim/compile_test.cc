// Tests sim/compile.cc: what compile derives (the IK's start pose, the path's plan, the baselines'
// gains, "auto" shapers) against references written out here, and its problems by key.
#include "sim/compile.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "sim/path.h"

namespace boomsim::sim {
namespace {

// A platform path from [4, 10] to [6, 11] with the paper's vehicle, as a reader leaves it.
Draft path_draft(std::vector<Eigen::Vector2d> waypoints = {{4, 10}, {6, 11}}) {
  Draft draft;
  draft.scenario.reference.set_kind(ReferenceKind::platform_path);
  draft.scenario.reference.path()->waypoints = std::move(waypoints);
  return draft;
}

// The forward kinematics of the rigid booms, written out: p = l1 e(θ1) + l2 e(θ2).
Eigen::Vector2d forward(const VehicleParameters& v, const Vector6& x1) {
  return {v.l1 * std::cos(x1[0]) + v.l2 * std::cos(x1[1]),
          v.l1 * std::sin(x1[0]) + v.l2 * std::sin(x1[1])};
}

bool has_problem(const std::vector<Problem>& problems, const std::string& section,
                 const std::string& key, const std::string& words) {
  for (const Problem& p : problems) {
    if (p.section == section && p.key == key && p.message.find(words) != std::string::npos)
      return true;
  }
  return false;
}

TEST(Compile, TheStartPoseFromThePathReachesItsFirstWaypoint) {
  for (Elbow elbow : {Elbow::up, Elbow::down}) {
    Draft draft = path_draft();
    draft.scenario.reference.path()->elbow = elbow;
    draft.elbow_given = true;
    draft.initial_platform = Eigen::Vector2d(4, 10);
    const Compiled c = compile(draft);
    ASSERT_TRUE(c.ok()) << c.value_problems.size() << " " << c.scenario_problems.size();
    const Scenario& s = c.scenario;
    EXPECT_LT((forward(s.vehicle, s.initial.x1) - Eigen::Vector2d(4, 10)).norm(), 1e-12);
    // In the path's elbow: the knuckle above the line to the platform is sin(θ1 − θ2) > 0.
    EXPECT_EQ(std::sin(s.initial.x1[0] - s.initial.x1[1]) > 0, elbow == Elbow::up);
    EXPECT_EQ(s.reference.path()->l1, s.vehicle.l1);
    EXPECT_EQ(s.reference.path()->l2, s.vehicle.l2);
  }
}

TEST(Compile, TheElbowDefaultsToTheInitialPoses) {
  Draft draft = path_draft();
  draft.scenario.initial.x1[0] = 0.3;  // θ1 < θ2: the knuckle below
  draft.scenario.initial.x1[1] = 1.2;
  EXPECT_EQ(compile(draft).scenario.reference.path()->elbow, Elbow::down);
  draft.scenario.reference.path()->elbow = Elbow::up;
  draft.elbow_given = true;
  EXPECT_EQ(compile(draft).scenario.reference.path()->elbow, Elbow::up);
}

TEST(Compile, AnUnreachablePathPointComesBackByItsKey) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // [12, 12] is 16.97 m from the foot (16 m at most); item 1 was refused by the reader (NaN).
  Draft draft = path_draft({{4, 10}, {nan, nan}, {12, 12}, {6, 11}});
  draft.initial_platform = Eigen::Vector2d(40, 1);
  const Compiled c = compile(draft);
  ASSERT_EQ(c.value_problems.size(), 2u);
  const Problem& p = c.value_problems[0];
  EXPECT_EQ(p.section, "reference");
  EXPECT_EQ(p.key, "waypoints[2]");
  EXPECT_EQ(p.at, "");
  EXPECT_NE(p.message.find("outside the reach annulus"), std::string::npos) << p.message;
  EXPECT_EQ(p.accepted, waypoint_accepted(7.5, 8.5));
  EXPECT_NE(p.accepted.find("(1 to 16 m from the boom foot)"), std::string::npos) << p.accepted;
  EXPECT_TRUE(has_problem(c.value_problems, "initial", "platform", "out of reach"));
  // The accepted waypoints remain; a path with problems is not planned.
  const PlatformPath& path = *c.scenario.reference.path();
  ASSERT_EQ(path.waypoints.size(), 2u);
  EXPECT_EQ(path.waypoints[1], Eigen::Vector2d(6, 11));
  EXPECT_TRUE(path.plan.segments.empty());
}

TEST(Compile, SingularPosesRepeatsAndFastSegmentsAreRefused) {
  EXPECT_TRUE(has_problem(compile(path_draft({{4, 10}, {15.99, 0}})).value_problems, "reference",
                          "waypoints[1]", "too near a singular pose"));
  EXPECT_TRUE(has_problem(compile(path_draft({{4, 10}, {4, 10}})).value_problems, "reference",
                          "waypoints[1]", "repeats the waypoint"));
  EXPECT_TRUE(has_problem(compile(path_draft({{1.5, 1}, {-1.5, 1}})).value_problems, "reference",
                          "waypoints[1]", "passes too near a singular pose"));
  Draft fast = path_draft();
  fast.scenario.reference.path()->segment_times = {2};
  EXPECT_TRUE(has_problem(compile(fast).value_problems, "reference", "segment_times[0]",
                          "above max_speed = 0.4"));
}

TEST(Compile, ThePlanTakesEachSegmentAsFastAsTheLimitsAllow) {
  Draft draft = path_draft({{4, 10}, {6, 11}, {6, 12}});
  draft.scenario.reference.path()->dwell = 2;
  draft.scenario.reference.path()->start_time = 1;
  const Compiled c = compile(draft);
  ASSERT_TRUE(c.ok());
  const PathPlan& plan = c.scenario.reference.path()->plan;
  ASSERT_EQ(plan.segments.size(), 2u);
  // The quintic's peak speed is 15/8 L/T and its peak acceleration 10/√3 L/T²: with 0.4 m/s and
  // 0.5 m/s², the speed binds on both segments (√5 m and 1 m).
  const double t1 = 15.0 / 8.0 * std::sqrt(5.0) / 0.4, t2 = 15.0 / 8.0 * 1.0 / 0.4;
  EXPECT_NEAR(plan.segments[0].start, 1, 1e-12);
  EXPECT_NEAR(plan.segments[0].law.duration, t1, 1e-12);
  EXPECT_NEAR(plan.segments[1].start, 1 + t1 + 2, 1e-12);
  EXPECT_NEAR(plan.end, 1 + t1 + 2 + t2, 1e-12);
  EXPECT_EQ(plan.segments[1].to, Eigen::Vector2d(6, 12));
}

TEST(Compile, TheBaselinesDefaultGainsAreTheRigidInertiaTimesTheErrorDynamics) {
  Draft draft;
  draft.scenario.controller.kind = ControllerKind::pd;
  draft.scenario.controller.kd = {1000, 2000};
  draft.kd_given = true;
  const VehicleParameters& v = draft.scenario.controller.model;
  const Compiled c = compile(draft);
  // ë + 40 ė + 401 e = 0 scaled by the inertia each joint sees: (m1/3 + m2 + load) l1², ...
  EXPECT_NEAR(c.scenario.controller.kp[0], 401 * (v.m1 / 3 + v.m2 + v.load) * v.l1 * v.l1, 1e-6);
  EXPECT_NEAR(c.scenario.controller.kp[1], 401 * (v.m2 / 3 + v.load) * v.l2 * v.l2, 1e-6);
  EXPECT_EQ(c.scenario.controller.kd[1], 2000);  // given: kept
  Draft ct;
  ct.scenario.controller.kind = ControllerKind::computed_torque;
  EXPECT_EQ(compile(ct).scenario.controller.kp[0], 401);
  EXPECT_EQ(compile(ct).scenario.controller.kd[1], 40);
  EXPECT_EQ(compile(Draft{}).scenario.controller.kp[0], 0);  // backstepping has none
}

TEST(Compile, CombinationsComeBackByKeyWithThePlaceToPointAt) {
  Draft draft;
  Scenario& s = draft.scenario;
  draft.sample_period = 25;  // longer than the 20 s run
  s.actuators.rate_limit = {1e6, 0};
  s.disturbance.payload_steps = {{5, 200}, {4, 100}};
  s.initial.x1[4] = 0.9;  // q21: past 10 % of l2
  const Compiled c = compile(draft);
  EXPECT_TRUE(c.value_problems.empty());
  const auto& p = c.scenario_problems;
  ASSERT_GE(p.size(), 4u);
  EXPECT_EQ(p[0].section + "." + p[0].key, "initial.q21");
  EXPECT_TRUE(has_problem(p, "controller", "sample_period", "got 25"));
  EXPECT_TRUE(has_problem(p, "disturbance", "payload_steps[1].time", "got 4"));
  bool rate = false;
  for (const Problem& q : p) rate = rate || (q.key == "rate_limit[0]" && q.at == "rate_limit");
  EXPECT_TRUE(rate);
}

TEST(Compile, JointRangesAreCheckedAlongTheWholePath) {
  Draft draft = path_draft();
  draft.scenario.joint_ranges.theta1 = std::array<double, 2>{0, 0.1};
  const Compiled c = compile(draft);
  EXPECT_TRUE(has_problem(c.scenario_problems, "reference", "waypoints[1]",
                          "outside vehicle.theta1_range [0, 0.1]"));
}

TEST(Compile, AnAutoShaperTakesTheLoopsLowestLightlyDampedMode) {
  Draft draft;
  Scenario& s = draft.scenario;
  s.reference.set_kind(ReferenceKind::quintic);
  s.reference.shaping()->shaper = Shaper::zvd;
  s.controller.actuation = Actuation::joints;
  draft.shaper_frequency_auto = true;
  const Compiled c = compile(draft);
  ASSERT_TRUE(c.ok());
  EXPECT_GT(c.scenario.reference.shaping()->frequency, 1.0);
  EXPECT_GE(c.scenario.reference.shaping()->damping, 0.0);
  EXPECT_LT(c.scenario.reference.shaping()->damping, 0.2);
  // Left unresolved where the reader found problems already.
  EXPECT_EQ(compile(draft, {.resolve_auto = false}).scenario.reference.shaping()->frequency,
            s.reference.shaping()->frequency);
  // A shaper needs a damping below 1; pointed at shaper when shaper_damping is not given.
  Draft damped;
  damped.scenario.reference.set_kind(ReferenceKind::quintic);
  damped.scenario.reference.shaping()->shaper = Shaper::zv;
  damped.scenario.reference.shaping()->damping = 5;
  const Compiled d = compile(damped);
  ASSERT_EQ(d.scenario_problems.size(), 1u);
  EXPECT_EQ(d.scenario_problems[0].key, "shaper_damping");
  EXPECT_EQ(d.scenario_problems[0].at, "shaper");
}

TEST(Compile, TimeScalesTheRunCannotHonourAreRefused) {
  // A ZV shaper at 1e-9 Hz puts its second impulse 5e8 s out: the move would stop short.
  Draft slow;
  slow.scenario.reference.set_kind(ReferenceKind::quintic);
  slow.scenario.reference.shaping()->shaper = Shaper::zv;
  slow.scenario.reference.shaping()->frequency = 1e-9;
  const Compiled s = compile(slow);
  ASSERT_EQ(s.scenario_problems.size(), 1u);
  EXPECT_EQ(s.scenario_problems[0].key, "shaper_frequency");
  EXPECT_NE(s.scenario_problems[0].message.find("last impulse at 5e+08 s"), std::string::npos)
      << s.scenario_problems[0].message;
  // Within a 20 s run from t = 0 the undamped ZV delay 1 / (2 f) is below 20 s: above 0.025 Hz.
  EXPECT_NE(s.scenario_problems[0].accepted.find("above 0.025 Hz"), std::string::npos)
      << s.scenario_problems[0].accepted;
  slow.scenario.reference.shaping()->frequency = 0.03;
  EXPECT_TRUE(compile(slow).ok());
  // ZVD's last impulse is a whole damped period out, after the move's start.
  slow.scenario.reference.shaping()->shaper = Shaper::zvd;
  EXPECT_TRUE(has_problem(compile(slow).scenario_problems, "reference", "shaper_frequency",
                          "last impulse at 33.3"));
  // A move that starts after the run.
  Draft late = path_draft();
  late.scenario.reference.path()->start_time = 25;
  EXPECT_TRUE(has_problem(compile(late).scenario_problems, "reference", "start_time",
                          "at or after the run's end"));
  // A gust faster than 4 sample intervals (0.04 s at 0.01 s) is seen only at the steps.
  Draft gusty;
  gusty.scenario.disturbance.gust_amplitude = 3;
  gusty.scenario.disturbance.gust_period = 1e-300;
  const Compiled g = compile(gusty);
  ASSERT_EQ(g.scenario_problems.size(), 1u);
  EXPECT_EQ(g.scenario_problems[0].key, "gust_period");
  EXPECT_NE(g.scenario_problems[0].accepted.find("at least 0.04 s"), std::string::npos)
      << g.scenario_problems[0].accepted;
  gusty.scenario.disturbance.gust_period = 0.04;
  EXPECT_TRUE(compile(gusty).ok());
}

TEST(Compile, NumbersAreWrittenShortestRoundTrip) {
  EXPECT_EQ(number_text(0.1), "0.1");
  EXPECT_EQ(number_text(1e-6), "1e-06");
  EXPECT_EQ(number_text(20), "20");
  EXPECT_EQ(number_text(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(number_text(-std::numeric_limits<double>::infinity()), "-inf");
}

}  // namespace
}  // namespace boomsim::sim
