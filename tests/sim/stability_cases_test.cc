// Tests sim/stability_cases.cc: each load case's reactions against the closed-form statics of the
// whole vehicle about its rear pad (weights, the manual force and the basket's drag at the
// platform's height) on stiff booms; the static sag of soft booms where their potential energy
// is least; the cases a job's keys give; the poses' times.
#include "sim/stability_cases.h"

#include <cmath>
#include <tuple>

#include <gtest/gtest.h>

#include "sim/model.h"

namespace boomsim::sim {
namespace {

Scenario stiff_vehicle() {
  Scenario s;
  s.vehicle.EI1 = s.vehicle.EI2 = 1e16;  // the static deflection far below 1e-9 m
  s.chassis.mass = 2500;
  s.chassis.cog = {-1.0, -1.0};
  s.chassis.supports = {-2.2, 2.2};
  s.solver.duration = 4;
  s.envelope.stability_step = 0.5;
  return s;
}

// Moments about the rear pad (x_r, ground) of the whole vehicle: the weights at their x, the
// horizontal forces at the platform's height; the front pad's reaction balances them.
SupportReactions by_hand(const Scenario& s, const StabilityCase& c, double t) {
  const VehicleParameters& p = s.vehicle;
  const ReferenceSample ref = evaluate(s.reference, t);
  const double t1 = ref.r[kTheta1], t2 = ref.r[kTheta2], g = p.g, ground = s.envelope.ground;
  const double x_k = p.l1 * std::cos(t1), x_p = x_k + p.l2 * std::cos(t2);
  const double y_p = p.l1 * std::sin(t1) + p.l2 * std::sin(t2);
  const double load = p.load * c.load_factor;
  const double xr = s.chassis.supports[0], xf = s.chassis.supports[1];
  const double wind = 0.5 * s.disturbance.air_density * s.disturbance.drag_coefficient *
                      s.disturbance.basket_area * c.wind_speed * std::abs(c.wind_speed);
  const double horizontal = c.manual_force + wind;
  const double weight_moment =
      s.chassis.mass * g * (s.chassis.cog[0] - xr) + p.m1 * g * (p.l1 / 2 * std::cos(t1) - xr) +
      p.m2 * g * (x_k + p.l2 / 2 * std::cos(t2) - xr) + load * g * (x_p - xr);
  SupportReactions r;
  r.front = (weight_moment + horizontal * (y_p - ground)) / (xf - xr);
  const double total = (s.chassis.mass + p.m1 + p.m2 + load) * g;
  r.rear = total - r.front;
  r.margin = std::min(r.rear, r.front) / total;
  return r;
}

TEST(StabilityCases, EachCaseHasTheClosedFormStaticsOfTheWholeVehicle) {
  const Scenario s = stiff_vehicle();
  const std::vector<StabilityCase> cases = stability_cases(s);
  ASSERT_EQ(cases.size(), 6u);
  for (const StabilityCase& c : cases) {
    for (double t : {0.0, 0.7, 1.5, 4.0}) {
      const StabilityPoint point = static_point(s, c, t);
      const SupportReactions want = by_hand(s, c, t);
      const double total =
          (s.chassis.mass + s.vehicle.m1 + s.vehicle.m2 + s.vehicle.load * c.load_factor) *
          s.vehicle.g;
      EXPECT_NEAR(point.reactions.front, want.front, 1e-9 * total) << c.name << " t = " << t;
      EXPECT_NEAR(point.reactions.rear, want.rear, 1e-9 * total) << c.name << " t = " << t;
      EXPECT_NEAR(point.reactions.margin, want.margin, 1e-9) << c.name << " t = " << t;
    }
  }
}

TEST(StabilityCases, TheCasesFollowTheEnvelopesKeysAndTheWorstIsTheSmallestMargin) {
  Scenario s = stiff_vehicle();
  std::vector<StabilityCase> cases = stability_cases(s);
  EXPECT_EQ(cases[0].name, "rated");
  EXPECT_EQ(cases[1].name, "overload");
  EXPECT_DOUBLE_EQ(cases[1].load_factor, 1.25);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_EQ(cases[2].name, "rated+front");
  EXPECT_DOUBLE_EQ(cases[2].load_factor, 1);
  EXPECT_EQ(cases[3].name, "rated+rear");
  EXPECT_EQ(cases[4].name, "overload+front");
  EXPECT_DOUBLE_EQ(cases[4].load_factor, 1.25);
  EXPECT_DOUBLE_EQ(cases[4].manual_force, 200);
  EXPECT_DOUBLE_EQ(cases[4].wind_speed, 12.5);
  EXPECT_EQ(cases[5].name, "overload+rear");
  EXPECT_DOUBLE_EQ(cases[5].manual_force, -200);
  EXPECT_DOUBLE_EQ(cases[5].wind_speed, -12.5);
  s.envelope.overload_factor = 1;
  s.envelope.manual_force = 0;
  cases = stability_cases(s);
  ASSERT_EQ(cases.size(), 3u);
  EXPECT_EQ(cases[1].name, "rated+front");
  EXPECT_DOUBLE_EQ(cases[1].manual_force, 0);
  s.envelope.case_wind_speed = 0;
  EXPECT_EQ(stability_cases(s).size(), 1u);

  s = stiff_vehicle();
  const StabilityStudy study = evaluate_stability_cases(s).value();
  ASSERT_EQ(study.cases.size(), 6u);
  double smallest = INFINITY;
  for (const StabilityCaseResult& c : study.cases) {
    ASSERT_EQ(c.points.size(), 9u);  // 0, 0.5, …, 4
    EXPECT_DOUBLE_EQ(c.points.back().t, 4.0);
    for (const StabilityPoint& p : c.points) {
      EXPECT_GE(p.reactions.margin, c.points[c.worst].reactions.margin);
      smallest = std::min(smallest, p.reactions.margin);
    }
  }
  const StabilityCaseResult& worst = study.cases[study.worst_case];
  EXPECT_EQ(worst.points[worst.worst].reactions.margin, smallest);
}

// A step that does not divide the duration still ends at the duration; one that does, even where
// its multiple rounds just below the duration (3 × 0.3 = 0.8999999999999999), ends there once.
TEST(StabilityCases, TheLastPoseIsTheEndOfTheRunOnce) {
  Scenario s = stiff_vehicle();
  s.envelope.stability_step = 0.3;
  const StabilityStudy study = evaluate_stability_cases(s).value();
  const auto& points = study.cases.front().points;
  ASSERT_EQ(points.size(), 15u);  // 0, 0.3, …, 3.9, 4
  EXPECT_NEAR(points[13].t, 3.9, 1e-12);
  EXPECT_DOUBLE_EQ(points.back().t, 4.0);
  for (const auto& [duration, step, count] : {std::tuple{0.9, 0.3, 4u},
                                              {2.1, 0.7, 4u},
                                              {0.33, 0.03, 12u},
                                              {4.0, 0.3, 15u},
                                              {1.0, 1.0, 2u}}) {
    const std::vector<double> times = stability_times(duration, step);
    EXPECT_EQ(times.size(), count) << duration << " / " << step;
    EXPECT_EQ(times.back(), duration);
    EXPECT_EQ(stability_pose_count(duration, step), static_cast<double>(times.size()));
    for (std::size_t i = 1; i < times.size(); ++i) EXPECT_GT(times[i] - times[i - 1], 1e-6 * step);
  }
}

// Soft booms held at a pose sag where their potential energy (gravity and bending) is least:
// the Newton solution of the modal equations against the energy's own gradient and curvature.
TEST(StabilityCases, TheStaticSagIsWhereThePotentialEnergyIsLeast) {
  for (ModeFamily modes : {ModeFamily::pinned_pinned, ModeFamily::clamped_free}) {
    Scenario s;
    s.vehicle.model = ModelVariant::full;
    s.vehicle.modes = modes;
    s.vehicle.EI1 = 2e7;
    s.vehicle.EI2 = 5e6;
    s.vehicle.load = 200;
    s.chassis.mass = 2500;
    const BoomModel model(s.vehicle);
    for (double t : {0.0, 1.0, 3.0}) {
      const Vector6 q = static_point(s, {"rated", "", 1, 0, 0}, t).pose;
      ASSERT_GT(q.tail<4>().cwiseAbs().maxCoeff(), 1e-3) << "a sag worth the name";
      // Central differences of V at the solution: its gradient vanishes to the differences'
      // truncation, against the gradient at the undeflected pose.
      Vector6 undeflected = q;
      undeflected.tail<4>().setZero();
      const double h = 1e-5;
      auto gradient = [&](const Vector6& at, int k) {
        Vector6 up = at, down = at;
        up[kQ11 + k] += h;
        down[kQ11 + k] -= h;
        return (model.potential_energy(up) - model.potential_energy(down)) / (2 * h);
      };
      double scale = 0;
      for (int k = 0; k < 4; ++k) scale = std::max(scale, std::abs(gradient(undeflected, k)));
      for (int k = 0; k < 4; ++k) {
        EXPECT_LT(std::abs(gradient(q, k)), 1e-6 * scale) << to_string(modes) << " t = " << t;
        Vector6 off = q;
        off[kQ11 + k] += 1e-3;
        EXPECT_GT(model.potential_energy(off), model.potential_energy(q));
      }
    }
  }
}

}  // namespace
}  // namespace boomsim::sim
