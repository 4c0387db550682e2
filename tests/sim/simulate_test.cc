// Tests sim/simulate.cc: the closed loop against the analytic solution of its linear error
// dynamics, energy conservation without control, independence from the sample rate, failures.
#include "sim/simulate.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sim/method_choice.h"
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

// Every method a job may name, with every table of erk.
struct NamedMethod {
  IntegrationMethod method;
  ErkTable table = ErkTable::fehlberg_13_7_8;
};
const NamedMethod kEveryMethod[] = {{IntegrationMethod::bdf},
                                    {IntegrationMethod::adams},
                                    {IntegrationMethod::erk, ErkTable::dormand_prince_7_4_5},
                                    {IntegrationMethod::erk, ErkTable::verner_8_5_6},
                                    {IntegrationMethod::erk, ErkTable::fehlberg_13_7_8}};

std::string name(const NamedMethod& m) {
  return std::string(to_string(m.method)) +
         (m.method == IntegrationMethod::erk ? std::string(" ") + to_string(m.table) : "");
}

Scenario with_method(Scenario s, const NamedMethod& m) {
  s.solver.method = m.method;
  s.solver.erk_table = m.table;
  return s;
}

// At the job's tolerances (rtol 1e-8, atol 1e-10), every method.
TEST(ClosedLoop, PaperJobFollowsTheAnalyticErrorDynamics) {
  for (ModelVariant m : {ModelVariant::paper, ModelVariant::consistent, ModelVariant::full}) {
    for (const NamedMethod& method : kEveryMethod) {
      Scenario s;
      s.vehicle.model = m;
      s.controller.model = s.vehicle;
      EXPECT_LT(worst_deviation_from_analytic(with_method(s, method)), 1e-7)
          << to_string(m) << ", " << name(method);
    }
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
  s.reference.set_kind(ReferenceKind::quintic);
  Quintic& move = std::get<Quintic>(s.reference.form);
  move.start_time = 1;
  move.end_time = 4;
  s.solver.duration = 6;
  EXPECT_LT(worst_deviation_from_analytic(s), 1e-7);

  s.controller.c1 = 3;
  s.controller.c2 = 1;  // d = 1: the critical branch
  EXPECT_LT(worst_deviation_from_analytic(s), 1e-7);
  for (const NamedMethod& method : kEveryMethod) {
    EXPECT_LT(worst_deviation_from_analytic(with_method(s, method)), 1e-7) << name(method);
  }
}

// The clamped-free model behind the same law: with all six Q and the controller's model equal to
// the plant, the error still obeys the linear dynamics (the law needs only M and h).
TEST(ClosedLoop, ClampedFreeBoomsFollowTheAnalyticErrorDynamics) {
  Scenario s;
  s.vehicle.model = ModelVariant::full;
  s.vehicle.modes = ModeFamily::clamped_free;
  s.vehicle.damping = {0.01, 0.02};
  s.controller.model = s.vehicle;
  s.initial.x1.tail<4>() << 0.01, -0.001, 0.015, 0.0005;
  s.initial.x2.tail<4>() << 0.0, 0.03, -0.1, 0.0;
  s.reference.set_kind(ReferenceKind::quintic);
  Quintic& move = std::get<Quintic>(s.reference.form);
  move.start_time = 0.5;
  move.end_time = 2;
  s.solver.duration = 3;
  for (const NamedMethod& method : {NamedMethod{IntegrationMethod::automatic}, kEveryMethod[1]}) {
    EXPECT_LT(worst_deviation_from_analytic(with_method(s, method)), 1e-7) << name(method);
  }
}

// The joints-only job: its four modes (74-300 Hz) ring undamped, 1426 periods in 2 s. The
// reference is Adams at rtol 1e-12, and erk (Fehlberg) at 1e-12 agrees with it to 2e-12 m (a
// second method). A tolerance-controlled method's global error on an oscillator grows with the
// number of periods it tracks (its phase error adds up), so the bound is
// 5 · rtol · periods · max|q|: 7.6e-7 here. Measured: bdf 3.6e-7 (the loosest), adams 2.8e-8,
// erk 1e-9 to 4e-9.
TEST(JointsOnly, EveryMethodMatchesAReferenceOfASecondMethodAtRtol1e12) {
  Scenario s;
  s.controller.actuation = Actuation::joints;
  s.solver.duration = 2;
  Scenario reference = s;
  reference.solver.method = IntegrationMethod::adams;
  reference.solver.rtol = 1e-12;
  reference.solver.atol = 1e-14;
  auto ref = simulate(reference);
  Scenario second = reference;
  second.solver.method = IntegrationMethod::erk;
  auto check = simulate(second);
  ASSERT_TRUE(ref && check);
  double amplitude = 0;
  for (const Sample& x : ref->samples)
    amplitude = std::max(amplitude, x.x1.tail<4>().cwiseAbs().maxCoeff());
  const auto worst = [&](const Trajectory& t) {
    double w = 0;
    for (std::size_t k = 0; k < t.samples.size(); ++k)
      w = std::max(w, (t.samples[k].x1 - ref->samples[k].x1).cwiseAbs().maxCoeff());
    return w;
  };
  EXPECT_LT(worst(*check), 1e-9 * amplitude);  // the reference's own error, 1000x below the bound
  const ClosedLoop loop(s);
  const double periods = loop_spectrum(s, loop).ringing_periods;
  EXPECT_NEAR(periods, 1426, 10);
  const double bound = 5 * s.solver.rtol * periods * amplitude;
  for (const NamedMethod& method : kEveryMethod) {
    auto run = simulate(with_method(s, method));
    ASSERT_TRUE(run) << name(method) << ": " << run.error().message;
    ASSERT_EQ(run->samples.size(), ref->samples.size());
    EXPECT_LT(worst(*run), bound) << name(method);
  }
}

// Uncontrolled, undamped, no gravity: the Lagrangian variants keep their energy, the paper's
// printed equations do not (the power test of docs/MODEL.md). Adams, since BDF's numerical
// dissipation of the 74-300 Hz modes (drift 2.6e-7 at rtol 1e-11, scaling with rtol) would hide the
// model.
double relative_energy_drift(ModelVariant m,
                             const NamedMethod& method = {IntegrationMethod::adams}) {
  Scenario s;
  s.vehicle.model = m;
  s.vehicle.g = 0;
  s.controller.kind = ControllerKind::none;
  s.initial.x1 << 2.0, 0.5, 0.002, -0.001, 0.003, 0.0005;
  s.initial.x2 << 0.4, -0.6, 0.05, 0.0, 0.08, -0.02;
  s.solver.duration = 3;
  s.solver.rtol = 1e-11;
  s.solver.atol = 1e-13;
  s.solver.method = method.method;
  s.solver.erk_table = method.table;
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

// Adams and erk claim it (every erk table); BDF does not (see above).
TEST(Energy, ConsistentAndFullModelsConserveIt) {
  for (const NamedMethod& method : kEveryMethod) {
    if (method.method == IntegrationMethod::bdf) continue;
    EXPECT_LT(relative_energy_drift(ModelVariant::consistent, method), 1e-8) << name(method);
    EXPECT_LT(relative_energy_drift(ModelVariant::full, method), 1e-8) << name(method);
  }
}

TEST(Energy, ThePapersPrintedModelDoesNot) {
  EXPECT_GT(relative_energy_drift(ModelVariant::paper), 1e-4);
}

TEST(Sampling, ResultsDoNotDependOnTheSampleInterval) {
  for (const NamedMethod& method : kEveryMethod) {
    Scenario coarse;
    coarse.controller.actuation = Actuation::joints;  // excites the modes: a demanding case
    coarse.initial.x1[kQ11] = 0.001;
    coarse.solver.duration = 2;
    coarse = with_method(coarse, method);
    Scenario fine = coarse;
    fine.solver.sample_interval = 0.001;
    auto a = simulate(coarse), b = simulate(fine);
    ASSERT_TRUE(a && b) << name(method);
    ASSERT_EQ(a->samples.size(), 201u);
    ASSERT_EQ(b->samples.size(), 2001u);
    EXPECT_EQ(a->stats.steps, b->stats.steps) << name(method);
    for (std::size_t k = 0; k < a->samples.size(); ++k) {
      const Sample &x = a->samples[k], &y = b->samples[10 * k];
      ASSERT_EQ(x.t, y.t);
      EXPECT_LT((x.x1 - y.x1).norm(), 1e-14) << name(method) << " at t = " << x.t;
      EXPECT_LT((x.x2 - y.x2).norm(), 1e-12) << name(method) << " at t = " << x.t;
    }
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

TEST(Failures, ErkReportsANonFiniteRightHandSideAndTheStepBudget) {
  Scenario s;
  s.solver.method = IntegrationMethod::erk;
  s.controller.kind = ControllerKind::none;
  s.initial.x2[kTheta1] = 1e160;
  auto overflow = simulate(s);
  ASSERT_FALSE(overflow);
  EXPECT_NE(overflow.error().message.find("not finite"), std::string::npos)
      << overflow.error().message;
  Scenario budget;
  budget.solver.method = IntegrationMethod::erk;
  budget.controller.actuation = Actuation::joints;
  budget.solver.max_steps = 50;
  auto short_of_steps = simulate(budget);
  ASSERT_FALSE(short_of_steps);
  EXPECT_NE(short_of_steps.error().message.find("max_steps"), std::string::npos);
  EXPECT_GT(short_of_steps.error().time_reached, 0.0);
}

// A plant softer than the controller's model is unstable under full actuation (the law puts back
// more modal stiffness than boom 2 has): the run ends as diverged within a fraction of a second,
// in a few hundred steps, where without the check it grinds on to max_steps.
TEST(Failures, AnUnstableLoopEndsAsDivergedOnceABoomDeflectsPastTheLimit) {
  Scenario s;
  s.controller.model = s.vehicle;
  s.vehicle.EI2 = 4.8e8;  // the model keeps 5e8
  auto diverged = simulate(s);
  ASSERT_FALSE(diverged);
  const std::string& why = diverged.error().message;
  EXPECT_EQ(why.rfind("diverged: boom 2 deflects ", 0), 0u) << why;
  EXPECT_NE(why.find("simulation.divergence_deflection = 0.1 of its 8.5 m length"),
            std::string::npos)
      << why;
  EXPECT_LT(diverged.error().time_reached, 0.5);
  // The reported deflection is past 10 % of l2 = 0.85 m.
  const double reported = std::stod(why.substr(std::string("diverged: boom 2 deflects ").size()));
  EXPECT_GT(reported, 0.85);
  EXPECT_LT(reported, 2.0);  // caught at the first step past the limit, not long after

  Scenario unchecked = s;
  unchecked.solver.divergence_deflection = 0;
  unchecked.solver.max_steps = 20000;
  unchecked.envelope.on_violation = sim::OnViolation::warn;  // it soon goes through the ground
  auto ground_on = simulate(unchecked);
  ASSERT_FALSE(ground_on);
  EXPECT_NE(ground_on.error().message.find("max_steps"), std::string::npos)
      << ground_on.error().message;
}

// The check uses the boom's exact peak deflection: against the peak of the run's own samples
// (joints only, where the modes ring), a limit at half that peak ends the run as diverged and one
// at twice it lets the run finish.
TEST(Failures, TheDivergenceLimitIsTheBoomsPeakDeflection) {
  Scenario s;
  s.controller.actuation = Actuation::joints;
  s.solver.duration = 2.0;
  auto free = simulate(s);
  ASSERT_TRUE(free);
  double peak = 0;  // as a fraction of the boom's length, the larger of the two
  for (const Sample& sample : free->samples) {
    peak = std::max({peak, peak_boom_deflection(s.vehicle, 1, sample.x1).value / s.vehicle.l1,
                     peak_boom_deflection(s.vehicle, 2, sample.x1).value / s.vehicle.l2});
  }
  ASSERT_GT(peak, 1e-6);
  ASSERT_LT(peak, 0.1);  // the default limit lets it run, as above

  Scenario tight = s;
  tight.solver.divergence_deflection = peak / 2;
  auto stopped = simulate(tight);
  ASSERT_FALSE(stopped);
  EXPECT_EQ(stopped.error().message.rfind("diverged: boom ", 0), 0u) << stopped.error().message;
  Scenario loose = s;
  loose.solver.divergence_deflection = 2 * peak;
  EXPECT_TRUE(simulate(loose));
}

// auto: bdf where nothing rings (the paper job: the controller pins every mode), erk where the
// four modes ring through the run (joints only), and the figures behind the pick in the reason.
TEST(Methods, AutoPicksByTheRingingOfTheModesAndSaysWhy) {
  Scenario paper;
  auto p = simulate(paper);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->method.method, IntegrationMethod::bdf);
  EXPECT_EQ(p->method.max_order, 5);
  EXPECT_NE(p->method.reason.find("ring for 0 periods"), std::string::npos) << p->method.reason;
  Scenario joints;
  joints.controller.actuation = Actuation::joints;
  joints.solver.duration = 1;
  auto j = simulate(joints);
  ASSERT_TRUE(j);
  EXPECT_EQ(j->method.method, IntegrationMethod::erk);
  EXPECT_EQ(j->method.erk_table, ErkTable::fehlberg_13_7_8);
  EXPECT_NE(j->method.reason.find("1887 1/s"), std::string::npos) << j->method.reason;
  EXPECT_EQ(j->steps.front().order, 8);
  // A named method is used as named, with the orders it allows.
  Scenario named = joints;
  named.solver.method = IntegrationMethod::bdf;
  named.solver.max_order = 3;
  auto n = simulate(named);
  ASSERT_TRUE(n);
  EXPECT_EQ(n->method.method, IntegrationMethod::bdf);
  EXPECT_EQ(n->method.reason, "named by the job");
  int highest = 0;
  for (const StepRecord& step : n->steps) highest = std::max(highest, step.order);
  EXPECT_EQ(highest, 3);
}

// The paper job's linearised loop is its error dynamics: every eigenvalue at −c1/2−c2/2 ± i√(…),
// here −20 ± 1i (c1 = c2 = 20: e'' + 40 e' + 401 e = 0), whatever the model variant.
TEST(Methods, TheLoopSpectrumOfThePaperJobIsItsErrorDynamics) {
  Scenario s;
  const ClosedLoop loop(s);
  const LoopSpectrum spectrum = loop_spectrum(s, loop);
  ASSERT_TRUE(spectrum.valid);
  ASSERT_EQ(spectrum.eigenvalues.size(), 12u);
  for (const auto& l : spectrum.eigenvalues) {
    // Central differences put each within 3e-4 (forward ones, before, within 0.14): the
    // eigenvalue is six-fold, so it moves with the square root of J's error.
    EXPECT_NEAR(l.real(), -20, 1e-4);
    EXPECT_NEAR(std::abs(l.imag()), 1, 2e-3);
  }
  EXPECT_EQ(spectrum.ringing_periods, 0);
}

// A quintic move's third derivative jumps at its start and end: every method stops there and
// restarts (stepping across, Fehlberg's error estimate missed the jump: 2.2e-6 against the
// analytic solution where 1e-7 holds with the restarts).
TEST(Restarts, EveryMethodStopsAtTheReferencesBreakpoints) {
  Scenario s;
  s.reference.set_kind(ReferenceKind::quintic);
  Quintic& move = std::get<Quintic>(s.reference.form);
  move.start_time = 1.25;
  move.end_time = 3.5;
  s.solver.duration = 5;
  for (const NamedMethod& method : kEveryMethod) {
    auto run = simulate(with_method(s, method));
    ASSERT_TRUE(run) << name(method);
    EXPECT_EQ(run->stats.restarts, 2) << name(method);
    int hits = 0;
    for (const StepRecord& step : run->steps) hits += step.t == 1.25 || step.t == 3.5;
    EXPECT_EQ(hits, 2) << name(method);
    EXPECT_EQ(static_cast<long>(run->steps.size()), run->stats.steps) << name(method);
  }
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

TEST(Methods, EveryMethodAgreesWithBdf) {
  Scenario bdf;
  bdf.initial.x1[kQ11] = 0.002;
  bdf.solver.duration = 2;
  bdf.solver.method = IntegrationMethod::bdf;
  auto a = simulate(bdf);
  ASSERT_TRUE(a);
  for (const NamedMethod& method : kEveryMethod) {
    auto b = simulate(with_method(bdf, method));
    ASSERT_TRUE(b);
    for (std::size_t k = 0; k < a->samples.size(); ++k) {
      EXPECT_LT((a->samples[k].x1 - b->samples[k].x1).norm(), 1e-7) << name(method);
    }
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
