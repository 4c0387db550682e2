// Tests sim/envelope.cc and the envelope in simulate(): the lowest point of the bent booms
// against closed-form and brute-force references, the platform's velocity and acceleration
// against differences of its sampled positions, and a falling run stopped within one sample of
// its crossing (or, told to warn, run to its end with the same crossing listed).
#include "sim/envelope.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sim/model.h"
#include "sim/simulate.h"

namespace boomsim::sim {
namespace {

TEST(Envelope, TheLowestPointOfRigidBoomsIsTheLowestOfFootKnuckleAndPlatform) {
  const VehicleParameters p;
  for (double t1 : {0.3, 1.2, 2.1, 2.9}) {
    for (double t2 : {-1.4, -0.5, 0.2, 1.0}) {
      Vector6 x1 = Vector6::Zero();
      x1[kTheta1] = t1;
      x1[kTheta2] = t2;
      const double knuckle = p.l1 * std::sin(t1), platform = knuckle + p.l2 * std::sin(t2);
      const double expected = std::min({0.0, knuckle, platform});
      EXPECT_NEAR(lowest_point(p, x1).y, expected, 1e-12) << t1 << " " << t2;
    }
  }
}

// Bent booms (both mode families): against 20000 points per boom, to 1e-4 of the deflection.
TEST(Envelope, TheLowestPointOfBentBoomsMatchesAFineSearch) {
  for (ModeFamily modes : {ModeFamily::pinned_pinned, ModeFamily::clamped_free}) {
    VehicleParameters p;
    p.model = ModelVariant::full;
    p.modes = modes;
    Vector6 x1;
    x1 << 0.15, -0.2, -0.3, 0.1, -0.25, 0.08;  // booms nearly level, sagging hard
    double fine = INFINITY;
    for (int boom = 1; boom <= 2; ++boom) {
      const double l = boom == 1 ? p.l1 : p.l2;
      for (int k = 0; k <= 20000; ++k)
        fine = std::min(fine, boom_point(p, boom, x1, l * k / 20000).y());
    }
    const LowestPoint low = lowest_point(p, x1);
    EXPECT_NEAR(low.y, fine, 1e-4 * 0.3) << to_string(modes);
    EXPECT_LE(fine, low.y + 1e-15);  // the fine search is the lower bound
    // The bent point lies off the straight line between the boom's ends.
    EXPECT_NE(low.s, 0.0);
  }
}

// The samples' velocity and acceleration against central differences of the positions of a run
// sampled finely (second-order differences: error ~ h² |p'''|), clamped-free booms swaying.
TEST(Envelope, ThePlatformsVelocityAndAccelerationMatchDifferencesOfItsPositions) {
  Scenario s;
  s.vehicle.model = ModelVariant::full;
  s.vehicle.modes = ModeFamily::clamped_free;
  s.controller.model = s.vehicle;
  s.solver.duration = 1.0;
  s.solver.sample_interval = 1e-4;
  s.solver.rtol = 1e-11;
  s.solver.atol = 1e-13;
  s.initial.x1[kQ21] = 0.02;  // boom 2 starts bent: the platform sways
  s.envelope.on_violation = OnViolation::warn;
  auto traj = simulate(s);
  ASSERT_TRUE(traj) << traj.error().message;
  const auto& x = traj->samples;
  const double h = s.solver.sample_interval;
  double v_err = 0, a_err = 0, v_max = 0, a_max = 0;
  for (std::size_t k = 1; k + 1 < x.size(); k += 97) {
    const Eigen::Vector2d v = (x[k + 1].platform - x[k - 1].platform) / (2 * h);
    const Eigen::Vector2d a = (x[k + 1].platform - 2 * x[k].platform + x[k - 1].platform) / (h * h);
    v_err = std::max(v_err, (v - x[k].platform_velocity).norm());
    a_err = std::max(a_err, (a - x[k].platform_acceleration).norm());
    v_max = std::max(v_max, v.norm());
    a_max = std::max(a_max, a.norm());
  }
  EXPECT_GT(a_max, 1.0);  // a motion worth checking
  EXPECT_LT(v_err, 1e-4 * v_max);
  EXPECT_LT(a_err, 1e-3 * a_max);
}

// Torque limits far below gravity: the booms fall. Stopped, the run ends at the first sample whose
// lowest point is below the ground; told to warn, it runs on and lists the same crossing.
TEST(Envelope, AFallingRunStopsAtTheFirstSampleBelowTheGroundOrWarnsAndRunsOn) {
  Scenario s;
  s.controller.actuation = Actuation::joints;
  s.actuators.torque_limit = {20000, 20000};  // N m, against ~40 kN m of gravity
  s.solver.duration = 6;
  auto stopped = simulate(s);
  ASSERT_TRUE(stopped) << stopped.error().message;
  const EnvelopeOutcome& e = stopped->envelope;
  ASSERT_TRUE(e.stopped);
  ASSERT_EQ(e.violations.size(), 1u);
  EXPECT_EQ(e.violations[0].key, "envelope.ground");
  const auto& x = stopped->samples;
  ASSERT_GE(x.size(), 2u);
  EXPECT_EQ(e.stopped_at, x.back().t);
  EXPECT_LT(lowest_point(s.vehicle, x.back().x1).y, s.envelope.ground);
  EXPECT_GE(lowest_point(s.vehicle, x[x.size() - 2].x1).y, s.envelope.ground);
  EXPECT_LT(e.stopped_at, s.solver.duration);

  s.envelope.on_violation = OnViolation::warn;
  auto warned = simulate(s);
  ASSERT_TRUE(warned) << warned.error().message;
  EXPECT_FALSE(warned->envelope.stopped);
  EXPECT_EQ(warned->samples.back().t, s.solver.duration);
  ASSERT_FALSE(warned->envelope.violations.empty());
  const EnvelopeViolation& v = warned->envelope.violations[0];
  EXPECT_EQ(v.first_time, e.stopped_at);
  double outside = 0, worst = INFINITY;
  for (std::size_t k = 1; k < warned->samples.size(); ++k) {
    const double y = lowest_point(s.vehicle, warned->samples[k].x1).y;
    if (y < s.envelope.ground) outside += warned->samples[k].t - warned->samples[k - 1].t;
    worst = std::min(worst, y);
  }
  EXPECT_NEAR(v.time_outside, outside, 1e-9);
  EXPECT_EQ(v.worst_value, worst);
}

// The joint ranges and the platform's speed: each crossing is listed under its own key, with the
// side it crossed; the paper's move (14.5 m/s at its peak) crosses a 0.4 m/s limit at once.
TEST(Envelope, EveryLimitIsListedUnderItsKeyWithTheSideItCrossed) {
  Scenario s;
  s.solver.duration = 2;
  s.joint_ranges.theta2 = std::array<double, 2>{0.4, 1.0};  // the reference goes to 0.349
  s.joint_ranges.joint2 = std::array<double, 2>{-1.6, 0};   // θ2 − θ1 starts at −1.57
  s.envelope.platform_speed = 0.4;
  s.envelope.on_violation = OnViolation::warn;
  auto traj = simulate(s);
  ASSERT_TRUE(traj) << traj.error().message;
  std::map<std::string, EnvelopeViolation> by_key;
  for (const EnvelopeViolation& v : traj->envelope.violations) by_key[v.key] = v;
  ASSERT_TRUE(by_key.count("vehicle.theta2_range"));
  EXPECT_TRUE(by_key["vehicle.theta2_range"].below);
  EXPECT_LT(by_key["vehicle.theta2_range"].worst_value, 0.349);  // at or past the reference
  ASSERT_TRUE(by_key.count("envelope.platform_speed"));
  EXPECT_FALSE(by_key["envelope.platform_speed"].below);
  EXPECT_GT(by_key["envelope.platform_speed"].worst_value, 10);
  ASSERT_TRUE(by_key.count("vehicle.joint2_range"));  // θ2 − θ1 from −1.57 to about −1.75
  EXPECT_TRUE(by_key["vehicle.joint2_range"].below);
  EXPECT_NEAR(by_key["vehicle.joint2_range"].limit, -1.6, 0);
}

}  // namespace
}  // namespace boomsim::sim
