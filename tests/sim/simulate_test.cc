// Tests sim/simulate.cc: the closed loop against the analytic solution of its linear error
// dynamics, energy conservation without control, independence from the sample rate, failures.
#include "sim/simulate.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sim/model.h"

namespace boomsim::sim {
namespace {

// With the controller's model equal to the plant, law (6) gives for every coordinate
// ż1 = −c1 z1 + z2, ż2 = −z1 − c2 z2. Writing A = −σI + B with σ = (c1+c2)/2,
// B = [[−d, 1], [−1, d]], d = (c1−c2)/2, B² = (d² − 1) I, so e^{At} = e^{−σt} f(B t) in closed
// form.
Eigen::Matrix2d error_propagator(double c1, double c2, double t) {
  const double sigma = (c1 + c2) / 2, d = (c1 - c2) / 2, disc = d * d - 1;
  Eigen::Matrix2d B;
  B << -d, 1, -1, d;
  Eigen::Matrix2d E;
  if (disc < 0) {
    const double w = std::sqrt(-disc);
    E = std::cos(w * t) * Eigen::Matrix2d::Identity() + std::sin(w * t) / w * B;
  } else if (disc > 0) {
    const double k = std::sqrt(disc);
    E = std::cosh(k * t) * Eigen::Matrix2d::Identity() + std::sinh(k * t) / k * B;
  } else {
    E = Eigen::Matrix2d::Identity() + t * B;
  }
  return std::exp(-sigma * t) * E;
}

// The largest deviation of any coordinate (angle or deflection) from the analytic solution.
double worst_deviation_from_analytic(const Scenario& s) {
  auto traj = simulate(s);
  EXPECT_TRUE(traj.has_value()) << traj.error().message;
  if (!traj) return INFINITY;
  const double c1 = s.controller.c1, c2 = s.controller.c2;
  const ReferenceSample r0 = evaluate(s.reference, 0);
  const Vector6 z1_0 = s.initial.x1 - r0.r;
  const Vector6 z2_0 = s.initial.x2 + c1 * z1_0 - r0.r_dot;
  double worst = 0;
  for (const Sample& sample : traj->samples) {
    const Eigen::Matrix2d P = error_propagator(c1, c2, sample.t);
    const ReferenceSample r = evaluate(s.reference, sample.t);
    for (int i = 0; i < 6; ++i) {
      const Eigen::Vector2d z = P * Eigen::Vector2d(z1_0[i], z2_0[i]);
      worst = std::max(worst, std::abs(sample.x1[i] - (r.r[i] + z[0])));
      const double rate = z[1] + r.r_dot[i] - c1 * z[0];
      worst = std::max(worst, std::abs(sample.x2[i] - rate) / std::max(c1, 1.0));
    }
  }
  return worst;
}

TEST(ClosedLoop, PaperJobFollowsTheAnalyticErrorDynamics) {
  for (ModelVariant m : {ModelVariant::paper, ModelVariant::consistent, ModelVariant::full}) {
    Scenario s;
    s.vehicle.model = m;
    s.controller.model = s.vehicle;
    EXPECT_LT(worst_deviation_from_analytic(s), 1e-7) << to_string(m);
  }
}

TEST(ClosedLoop, NonZeroDeflectionsAndUnequalGainsFollowTheAnalyticSolution) {
  Scenario s;
  s.vehicle.model = ModelVariant::full;
  s.vehicle.damping = {0.01, 0.02};
  s.controller.model = s.vehicle;
  s.controller.c1 = 5;
  s.controller.c2 = 1;  // d = 2: the real-exponential branch
  s.initial.x1.tail<4>() << 0.01, -0.002, 0.015, 0.001;
  s.initial.x2.tail<4>() << 0.0, 0.3, -0.1, 0.0;
  s.reference.kind = ReferenceKind::quintic;
  s.reference.start_time = 1;
  s.reference.end_time = 4;
  s.solver.duration = 6;
  EXPECT_LT(worst_deviation_from_analytic(s), 1e-7);

  s.controller.c1 = 3;
  s.controller.c2 = 1;  // d = 1: the critical branch
  EXPECT_LT(worst_deviation_from_analytic(s), 1e-7);
}

// Uncontrolled, undamped, no gravity: the Lagrangian variants keep their energy, the paper's
// printed equations do not (the power test of docs/MODEL.md). Adams, since BDF's numerical
// dissipation of the 74-300 Hz modes (drift 2.6e-7 at rtol 1e-11, scaling with rtol) would hide the
// model.
double relative_energy_drift(ModelVariant m) {
  Scenario s;
  s.vehicle.model = m;
  s.vehicle.g = 0;
  s.controller.kind = ControllerKind::none;
  s.initial.x1 << 2.0, 0.5, 0.002, -0.001, 0.003, 0.0005;
  s.initial.x2 << 0.4, -0.6, 0.05, 0.0, 0.08, -0.02;
  s.solver.duration = 3;
  s.solver.rtol = 1e-11;
  s.solver.atol = 1e-13;
  s.solver.method = IntegrationMethod::adams;
  auto traj = simulate(s);
  EXPECT_TRUE(traj.has_value());
  if (!traj) return INFINITY;
  const double e0 = traj->samples.front().energy;
  double worst = 0;
  for (const Sample& sample : traj->samples) {
    worst = std::max(worst, std::abs(sample.energy - e0) / e0);
  }
  return worst;
}

TEST(Energy, ConsistentAndFullModelsConserveIt) {
  EXPECT_LT(relative_energy_drift(ModelVariant::consistent), 1e-8);
  EXPECT_LT(relative_energy_drift(ModelVariant::full), 1e-8);
}

TEST(Energy, ThePapersPrintedModelDoesNot) {
  EXPECT_GT(relative_energy_drift(ModelVariant::paper), 1e-4);
}

TEST(Sampling, ResultsDoNotDependOnTheSampleInterval) {
  Scenario coarse;
  coarse.controller.actuation = Actuation::joints;  // excites the modes: a demanding case
  coarse.initial.x1[kQ11] = 0.001;
  coarse.solver.duration = 2;
  Scenario fine = coarse;
  fine.solver.sample_interval = 0.001;
  auto a = simulate(coarse), b = simulate(fine);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->samples.size(), 201u);
  ASSERT_EQ(b->samples.size(), 2001u);
  EXPECT_EQ(a->stats.steps, b->stats.steps);
  for (std::size_t k = 0; k < a->samples.size(); ++k) {
    const Sample &x = a->samples[k], &y = b->samples[10 * k];
    ASSERT_EQ(x.t, y.t);
    EXPECT_LT((x.x1 - y.x1).norm(), 1e-14);
    EXPECT_LT((x.x2 - y.x2).norm(), 1e-12);
  }
}

TEST(Sampling, EndsExactlyAtTheDurationOffTheGrid) {
  Scenario s;
  s.solver.duration = 0.105;
  s.solver.sample_interval = 0.01;
  EXPECT_EQ(sample_count(s.solver), 12u);
  auto traj = simulate(s);
  ASSERT_TRUE(traj);
  ASSERT_EQ(traj->samples.size(), 12u);
  EXPECT_EQ(traj->samples.back().t, 0.105);
  EXPECT_EQ(traj->samples[10].t, 0.1);
}

TEST(Failures, AStepBudgetThatIsTooSmallIsReportedWithTheTimeReached) {
  Scenario s;
  s.solver.max_steps = 20;
  auto traj = simulate(s);
  ASSERT_FALSE(traj);
  EXPECT_NE(traj.error().message.find("max_steps"), std::string::npos) << traj.error().message;
  EXPECT_GT(traj.error().time_reached, 0.0);
  EXPECT_LT(traj.error().time_reached, s.solver.duration);
}

TEST(Failures, ANonFiniteRightHandSideIsReportedWithCvodesMessage) {
  Scenario s;
  s.controller.kind = ControllerKind::none;
  s.initial.x2[kTheta1] = 1e160;  // θ̇1² overflows in the velocity terms
  auto traj = simulate(s);
  ASSERT_FALSE(traj);
  EXPECT_NE(traj.error().message.find("CV_"), std::string::npos) << traj.error().message;
  EXPECT_NE(traj.error().message.find("not finite"), std::string::npos) << traj.error().message;
}

TEST(Statistics, AreReportedAndProgressReachesTheEnd) {
  double last = -1;
  int calls = 0;
  auto traj = simulate(Scenario{}, [&](double f) {
    EXPECT_GE(f, last);
    last = f;
    ++calls;
  });
  ASSERT_TRUE(traj);
  EXPECT_DOUBLE_EQ(last, 1.0);
  EXPECT_LE(calls, 101);
  EXPECT_GT(traj->stats.steps, 10);
  EXPECT_GE(traj->stats.rhs_evals, traj->stats.steps);
  EXPECT_GT(traj->stats.jacobian_evals, 0);
  EXPECT_EQ(static_cast<long>(traj->steps.size()), traj->stats.steps);
  EXPECT_EQ(traj->samples.size(), 2001u);
}

TEST(Methods, AdamsAndBdfAgree) {
  Scenario bdf;
  bdf.initial.x1[kQ11] = 0.002;
  bdf.solver.duration = 2;
  Scenario adams = bdf;
  adams.solver.method = IntegrationMethod::adams;
  auto a = simulate(bdf), b = simulate(adams);
  ASSERT_TRUE(a && b);
  for (std::size_t k = 0; k < a->samples.size(); ++k) {
    EXPECT_LT((a->samples[k].x1 - b->samples[k].x1).norm(), 1e-7);
  }
}

TEST(ModelMismatch, TracksWithAResidualError) {
  Scenario s;
  s.vehicle.load = 200;  // the plant carries more than the controller believes (150 kg)
  s.solver.duration = 5;
  auto traj = simulate(s);
  ASSERT_TRUE(traj);
  const double e = traj->samples.back().x1[kTheta2] - traj->samples.back().r[kTheta2];
  EXPECT_GT(std::abs(e), 1e-6);  // gravity is under-compensated: a steady offset
  EXPECT_LT(std::abs(e), 0.05);
}

}  // namespace
}  // namespace boomsim::sim
