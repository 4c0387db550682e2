// Tests sim/chassis.cc: the support reactions of a held pose against the closed-form statics of
// chassis, booms and load; the wind's moment against its generalized forces (a rotation of the
// whole boom system about the foot); during a move, the reactions against the momentum balance of
// the centres of mass differenced from the sampled positions.
#include "sim/chassis.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sim/disturbance.h"
#include "sim/model.h"
#include "sim/simulate.h"

namespace boomsim::sim {
namespace {

ChassisParameters truck() {
  ChassisParameters c;
  c.mass = 6000;
  c.cog = {-0.8, -1.0};
  c.supports = {-2.2, 2.4};
  return c;
}

// Rigid booms held at rest: Σ of moments about the front pad by hand.
TEST(Chassis, AHeldPoseHasTheClosedFormStatics) {
  const VehicleParameters p;
  const ChassisParameters c = truck();
  for (double t1 : {0.4, 1.0, 2.1}) {
    for (double t2 : {-0.6, 0.3, 1.2}) {
      Vector6 x1 = Vector6::Zero();
      x1[kTheta1] = t1;
      x1[kTheta2] = t2;
      const double x_c1 = p.l1 / 2 * std::cos(t1), x_k = p.l1 * std::cos(t1);
      const double x_c2 = x_k + p.l2 / 2 * std::cos(t2), x_p = x_k + p.l2 * std::cos(t2);
      const double xr = c.supports[0], xf = c.supports[1], g = p.g;
      const double rear = (c.mass * g * (xf - c.cog[0]) + p.m1 * g * (xf - x_c1) +
                           p.m2 * g * (xf - x_c2) + p.load * g * (xf - x_p)) /
                          (xf - xr);
      const double total = (c.mass + p.m1 + p.m2 + p.load) * g;
      const SupportReactions r =
          support_reactions(c, g, -2.0, p.m1 + p.m2 + p.load,
                            boom_loads(p, x1, Vector6::Zero(), Vector6::Zero(), {}));
      EXPECT_NEAR(r.rear, rear, 1e-9 * total) << t1 << " " << t2;
      EXPECT_NEAR(r.front, total - rear, 1e-9 * total);
      EXPECT_NEAR(r.margin, std::min(rear, total - rear) / total, 1e-12);
    }
  }
}

// Bent booms at rest, both mode families: the centres of mass by a 20000-point midpoint sum.
TEST(Chassis, BentBoomsAtRestMatchAFineSumOfTheirWeight) {
  for (ModeFamily modes : {ModeFamily::pinned_pinned, ModeFamily::clamped_free}) {
    VehicleParameters p;
    p.model = ModelVariant::full;
    p.modes = modes;
    Vector6 x1;
    x1 << 1.9, 0.4, -0.2, 0.05, 0.15, -0.04;
    double moment = 0;
    for (int boom = 1; boom <= 2; ++boom) {
      const double l = boom == 1 ? p.l1 : p.l2, m = boom == 1 ? p.m1 : p.m2;
      for (int k = 0; k < 20000; ++k)
        moment += m / 20000 * boom_point(p, boom, x1, l * (k + 0.5) / 20000).x();
    }
    moment += p.load * platform_position(p, x1).x();
    const BoomLoads loads = boom_loads(p, x1, Vector6::Zero(), Vector6::Zero(), {});
    EXPECT_NEAR(loads.force.y(), -(p.m1 + p.m2 + p.load) * p.g, 1e-9);
    EXPECT_NEAR(loads.force.x(), 0, 1e-9);
    EXPECT_NEAR(loads.moment, -p.g * moment, 1e-6 * std::abs(p.g * moment)) << to_string(modes);
  }
}

// Turning θ1 and θ2 together turns the whole boom system about the foot: the wind's generalized
// forces on them add up to its moment about the foot.
TEST(Chassis, TheWindsMomentIsItsWorkOnARotationAboutTheFoot) {
  for (ModeFamily modes : {ModeFamily::pinned_pinned, ModeFamily::clamped_free}) {
    VehicleParameters p;
    p.model = ModelVariant::full;
    p.modes = modes;
    DisturbanceSettings d;
    d.wind_speed = 12.5;
    d.boom_area_per_length = 0.4;
    Vector6 x1, x2;
    x1 << 1.9, 0.4, -0.05, 0.01, 0.04, -0.01;
    x2 << 0.1, -0.2, 0.01, 0, -0.02, 0;
    const Vector6 Q = wind_forces(d, p, 1.0, x1, x2);
    const WindResultant w = wind_resultant(d, p, 1.0, x1, x2);
    EXPECT_NEAR(w.moment, Q[kTheta1] + Q[kTheta2], 1e-9 * std::abs(w.moment)) << to_string(modes);
    EXPECT_GT(std::abs(w.moment), 100.0);
  }
}

// During a move (clamped-free booms swaying, no wind): R_rear + R_front − the total weight is
// Σ m ÿ of the boom system, here from second differences of its centre of mass's sampled height.
TEST(Chassis, DuringAMoveTheReactionsCarryTheMomentumRateOfTheBooms) {
  Scenario s;
  s.vehicle.model = ModelVariant::full;
  s.vehicle.modes = ModeFamily::clamped_free;
  s.controller.model = s.vehicle;
  s.chassis = truck();
  s.solver.duration = 1.0;
  s.solver.sample_interval = 1e-4;
  s.solver.rtol = 1e-11;
  s.solver.atol = 1e-13;
  s.initial.x1[kQ21] = 0.02;
  s.envelope.on_violation = OnViolation::warn;
  auto traj = simulate(s);
  ASSERT_TRUE(traj) << traj.error().message;
  const VehicleParameters& p = s.vehicle;
  const double mass = p.m1 + p.m2 + p.load;
  auto height_moment = [&](const Vector6& x1) {  // Σ m y
    double sum = p.load * platform_position(p, x1).y();
    for (int boom = 1; boom <= 2; ++boom) {
      const double l = boom == 1 ? p.l1 : p.l2, m = boom == 1 ? p.m1 : p.m2;
      for (int k = 0; k < 400; ++k)
        sum += m / 400 * boom_point(p, boom, x1, l * (k + 0.5) / 400).y();
    }
    return sum;
  };
  const auto& x = traj->samples;
  const double h = s.solver.sample_interval, weight = (s.chassis.mass + mass) * p.g;
  double worst = 0, largest = 0;
  for (std::size_t k = 1; k + 1 < x.size(); k += 97) {
    const double momentum_rate =
        (height_moment(x[k + 1].x1) - 2 * height_moment(x[k].x1) + height_moment(x[k - 1].x1)) /
        (h * h);
    const double sum = x[k].supports.sum();
    worst = std::max(worst, std::abs(sum - weight - momentum_rate));
    largest = std::max(largest, std::abs(momentum_rate));
  }
  EXPECT_GT(largest, 100.0);         // a motion worth checking [N]
  EXPECT_LT(worst, 1e-3 * largest);  // the sum's error against the differenced momentum rate
}

}  // namespace
}  // namespace boomsim::sim
