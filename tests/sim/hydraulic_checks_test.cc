// Tests sim/hydraulic_checks.cc through sim::compile: each unreachable geometry refused by the key
// that makes it so, at the initial pose and along the reference; the actuation; the default
// force gains resolved from the hydraulic modes and a job's gain kept.
#include "sim/hydraulic_checks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "sim/hydraulics.h"
#include "sim/integrators.h"
#include "sim/method_choice.h"

namespace boomsim::sim {
namespace {

constexpr double kTheta1 = 2.0936372497166453, kTheta2 = 0.42464397030290923;

Draft hydraulic_draft() {
  Draft d;
  Scenario& s = d.scenario;
  s.vehicle.model = ModelVariant::full;
  s.initial.x1 << kTheta1, kTheta2, 0, 0, 0, 0;
  Quintic hold;
  hold.theta1_start = hold.theta1_end = kTheta1;
  hold.theta2_start = hold.theta2_end = kTheta2;
  s.reference.form = hold;
  s.controller.kind = ControllerKind::pd;
  s.controller.actuation = Actuation::joints;
  s.controller.model = s.vehicle;
  s.actuators.kind = ActuatorKind::hydraulic;
  s.actuators.hydraulic.cylinders[0] = {{0.8, -0.6}, {2.5, -0.35}, 0.16, 0.09, {2.4, 4.0}};
  s.actuators.hydraulic.cylinders[1] = {{-1.2, 0.4}, {1.0, 0.35}, 0.125, 0.07, {1.4, 2.6}};
  s.solver.duration = 10;
  return d;
}

// The one problem of the hydraulic keys (or none).
std::string problem(const Compiled& c) {
  std::string out;
  for (const Problem& p : c.scenario_problems) out += p.section + "." + p.key + ": " + p.message;
  return out;
}

TEST(HydraulicChecks, AReachableJobPassesAndGetsTheDefaultForceGains) {
  const Compiled c = compile(hydraulic_draft());
  ASSERT_TRUE(c.ok()) << problem(c);
  const HydraulicSettings& h = c.scenario.actuators.hydraulic;
  const auto modes = hydraulic_modes(c.scenario.vehicle, h, kTheta1, kTheta2);
  for (int j = 0; j < 2; ++j) {
    EXPECT_GT(h.force_gain[j], 0);
    EXPECT_EQ(h.force_gain[j], modes[j].force_gain);
  }
  Draft given = hydraulic_draft();
  given.scenario.actuators.hydraulic.supply.force_gain = 2e-6;
  const Compiled g = compile(given);
  EXPECT_EQ(g.scenario.actuators.hydraulic.force_gain[0], 2e-6);
  EXPECT_EQ(g.scenario.actuators.hydraulic.force_gain[1], 2e-6);
}

TEST(HydraulicChecks, AStrokeThatCannotHoldTheInitialPoseIsRefusedByItsKey) {
  Draft d = hydraulic_draft();
  d.scenario.actuators.hydraulic.cylinders[1].stroke = {1.4, 2.0};  // L2 is 2.036 m there
  const Compiled c = compile(d);
  ASSERT_EQ(c.scenario_problems.size(), 1u) << problem(c);
  EXPECT_EQ(c.scenario_problems[0].section, "actuators");
  EXPECT_EQ(c.scenario_problems[0].key, "cylinder2.stroke");
  EXPECT_NE(c.scenario_problems[0].message.find("at the initial pose"), std::string::npos);
}

TEST(HydraulicChecks, AReferenceThatLeavesTheStrokeIsRefusedWithTheTime) {
  Draft d = hydraulic_draft();
  Quintic move;
  move.theta1_start = move.theta1_end = kTheta1;
  move.theta2_start = kTheta2;
  move.theta2_end = kTheta2 + 0.5;  // folds boom 2 beyond cylinder 2's stroke
  d.scenario.actuators.hydraulic.cylinders[1].stroke = {1.95, 2.15};  // L2 is 2.036 m at start
  move.start_time = 1;
  move.end_time = 5;
  d.scenario.reference.form = move;
  const Compiled c = compile(d);
  ASSERT_EQ(c.scenario_problems.size(), 1u) << problem(c);
  EXPECT_EQ(c.scenario_problems[0].key, "cylinder2.stroke");
  EXPECT_NE(c.scenario_problems[0].message.find("of the reference"), std::string::npos)
      << c.scenario_problems[0].message;
}

TEST(HydraulicChecks, ACylinderInLineWithItsJointIsRefusedByItsPivot) {
  Draft d = hydraulic_draft();
  // Boom 1's rod end on the line from the pin through the base: no moment arm.
  Cylinder& c1 = d.scenario.actuators.hydraulic.cylinders[0];
  const double angle = std::atan2(c1.base[1], c1.base[0]) - kTheta1 + std::numbers::pi;
  c1.rod_end = {2.5 * std::cos(angle), 2.5 * std::sin(angle)};
  c1.stroke = {0.5, 6};
  const Compiled c = compile(d);
  ASSERT_EQ(c.scenario_problems.size(), 1u) << problem(c);
  EXPECT_EQ(c.scenario_problems[0].key, "cylinder1.rod_end");
}

TEST(HydraulicChecks, CylindersNeedJointsOnlyActuationAndSensibleValues) {
  Draft d = hydraulic_draft();
  d.scenario.controller.actuation = Actuation::full;
  d.scenario.actuators.hydraulic.cylinders[0].rod = 0.2;  // thicker than the bore
  const Compiled c = compile(d);
  ASSERT_EQ(c.scenario_problems.size(), 2u) << problem(c);
  EXPECT_EQ(c.scenario_problems[0].key, "cylinder1.rod");
  EXPECT_EQ(c.scenario_problems[1].section + "." + c.scenario_problems[1].key,
            "controller.actuation");
}

// shaper_frequency = "auto" reads the loop with the cylinders' states: the lowest lightly damped
// mode of its 18 eigenvalues at the start, the shaper left out.
TEST(HydraulicChecks, AnAutoShaperReadsTheLoopWithTheCylinders) {
  Draft d = hydraulic_draft();
  std::get<Quintic>(d.scenario.reference.form).shaping.shaper = Shaper::zv;
  d.shaper_frequency_auto = true;
  const Compiled c = compile(d);
  ASSERT_TRUE(c.ok()) << problem(c);
  Scenario unshaped = c.scenario;
  unshaped.reference.shaping()->shaper = Shaper::none;
  const LoopSpectrum spectrum = loop_spectrum(unshaped, ClosedLoop(unshaped));
  ASSERT_EQ(spectrum.eigenvalues.size(), 18u);
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& l : spectrum.eigenvalues)
    if (l.imag() > 0 && -l.real() / std::abs(l) < kLightDamping)
      lowest = std::min(lowest, std::abs(l));
  ASSERT_TRUE(std::isfinite(lowest));
  EXPECT_DOUBLE_EQ(c.scenario.reference.shaping()->frequency, lowest / (2 * std::numbers::pi));
}

}  // namespace
}  // namespace boomsim::sim
