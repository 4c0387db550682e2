// Tests the real-vehicle features of the loop: the drives' limits and lag, sampled control with
// delay, the sensors, the wind and payload steps, each against an independent reference (the
// drive's closed form, the static offset the law predicts, the work-energy balance, the
// configured noise statistics).
#include <cmath>
#include <numbers>
#include <set>

#include <gtest/gtest.h>

#include "sim/actuators.h"
#include "sim/disturbance.h"
#include "sim/method_choice.h"
#include "sim/model.h"
#include "sim/sensors.h"
#include "sim/simulate.h"

namespace boomsim::sim {
namespace {

Scenario short_paper_job(double duration = 2.0) {
  Scenario s;
  s.controller.model = s.vehicle;
  s.solver.duration = duration;
  return s;
}

// Holding still at the initial pose: a ramp of zero rate from it.
Scenario holding_job(double duration) {
  Scenario s = short_paper_job(duration);
  s.reference.set_kind(ReferenceKind::ramp);
  Ramp& ramp = std::get<Ramp>(s.reference.form);
  ramp.theta1 = s.initial.x1[kTheta1];
  ramp.theta2 = s.initial.x1[kTheta2];
  ramp.theta1_rate = 0;
  ramp.theta2_rate = 0;
  return s;
}

Trajectory run(const Scenario& s) {
  auto traj = simulate(s);
  EXPECT_TRUE(traj.has_value()) << traj.error().message;
  return traj ? *traj : Trajectory{};
}

TEST(Drive, RampsAtTheRateLimitThenFollowsTheExponentialWithoutAJump) {
  Drive d(/*bandwidth=*/50, /*rate_limit=*/1000);
  d.start(1.0, 0.0, 100.0);  // b · gap = 5000 > R: a ramp until the gap is R / b = 20
  const double t_switch = 1.0 + (100.0 - 20.0) / 1000.0;
  EXPECT_DOUBLE_EQ(d.switch_time(), t_switch);
  EXPECT_NEAR(d.value(1.04), 40.0, 1e-12);  // R · 0.04
  EXPECT_TRUE(d.slewing(1.04));
  EXPECT_FALSE(d.slewing(t_switch + 1e-9));
  EXPECT_NEAR(d.value(t_switch - 1e-12), d.value(t_switch), 1e-6);
  const double dt = 0.2;  // then 100 − 20 e^{−b (t − t_switch)}
  EXPECT_NEAR(d.value(t_switch + dt), 100.0 - 20.0 * std::exp(-50 * dt), 1e-12);
  double previous = d.value(1.0);
  for (double t = 1.0; t < 1.5; t += 1e-4) {
    const double v = d.value(t);
    EXPECT_LE((v - previous) / 1e-4, 1000 * (1 + 1e-9) + 1e-6) << t;
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 100.0);
    previous = v;
  }
}

TEST(Actuators, TheAppliedTorqueNeverExceedsTheLimitAtAnySampleOrEvaluation) {
  Scenario s = short_paper_job();
  s.actuators.torque_limit = {8e4, 1.5e5};
  s.solver.sample_interval = 1e-3;
  // The unlimited modal forces then bend boom 2 past 10 % of its length: the run is about the
  // limit, not about the model's range, so the divergence check is off.
  s.solver.divergence_deflection = 0;
  const Trajectory t = run(s);
  bool bound = false;
  for (const Sample& x : t.samples) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_LE(std::abs(x.Q[j]), s.actuators.torque_limit[j]) << x.t;
      bound = bound || (x.limits & kSaturated[j]);
    }
  }
  EXPECT_TRUE(bound) << "the limits were chosen to bind";
  EXPECT_LE(t.stats.peak_applied[0], s.actuators.torque_limit[0]);
  EXPECT_LE(t.stats.peak_applied[1], s.actuators.torque_limit[1]);
}

TEST(Actuators, LimitsFarAboveThePeakGiveTheSameRunBitForBit) {
  Scenario s = short_paper_job();
  const Trajectory plain = run(s);
  s.actuators.torque_limit = {1e9, 1e9};
  const Trajectory limited = run(s);
  ASSERT_EQ(plain.samples.size(), limited.samples.size());
  for (std::size_t k = 0; k < plain.samples.size(); ++k) {
    ASSERT_EQ(plain.samples[k].x1, limited.samples[k].x1) << k;
    ASSERT_EQ(plain.samples[k].Q, limited.samples[k].Q) << k;
  }
  // A lagged drive with a rate limit that never binds equals the lag alone.
  Scenario lag = short_paper_job(0.5);
  lag.controller.timing = sim::SampledTiming{1e-3};
  lag.controller.actuation = Actuation::joints;
  lag.actuators.bandwidth = {300, 300};
  const Trajectory lag_only = run(lag);
  lag.actuators.rate_limit = {1e12, 1e12};
  const Trajectory lag_and_rate = run(lag);
  ASSERT_EQ(lag_only.samples.size(), lag_and_rate.samples.size());
  for (std::size_t k = 0; k < lag_only.samples.size(); ++k)
    ASSERT_EQ(lag_only.samples[k].x1, lag_and_rate.samples[k].x1) << k;
}

TEST(Actuators, TheRateLimitBoundsTheSlopeOfTheAppliedTorque) {
  Scenario s = short_paper_job(0.5);
  s.controller.timing = sim::SampledTiming{2e-3};
  s.controller.actuation = Actuation::joints;
  s.actuators.torque_limit = {2e5, 2e5};
  s.actuators.bandwidth = {200, 200};
  s.actuators.rate_limit = {2e6, 1e6};
  s.solver.sample_interval = 1e-4;
  const Trajectory t = run(s);
  bool slewed = false;
  for (std::size_t k = 1; k < t.samples.size(); ++k) {
    const Sample &a = t.samples[k - 1], &b = t.samples[k];
    for (int j = 0; j < 2; ++j) {
      const double slope = std::abs(b.Q[j] - a.Q[j]) / (b.t - a.t);
      EXPECT_LE(slope, s.actuators.rate_limit[j] * (1 + 1e-9)) << j << " at " << b.t;
      EXPECT_LE(std::abs(b.Q[j]), s.actuators.torque_limit[j]);
      slewed = slewed || (b.limits & kRateLimited[j]);
    }
  }
  EXPECT_TRUE(slewed) << "the rate limit was chosen to bind";
  EXPECT_LE(t.stats.peak_applied[0], s.actuators.torque_limit[0]);
}

TEST(SampledControl, TheTorqueIsHeldAndChangesOnlyAtTicksPlusTheDelay) {
  Scenario s = short_paper_job(0.3);
  const sim::SampledTiming timing{0.01, 0.0037};
  s.controller.timing = timing;
  s.solver.sample_interval = 2.5e-4;
  const Trajectory t = run(s);
  EXPECT_EQ(t.stats.controller_ticks, 30);
  int changes = 0;
  for (std::size_t k = 1; k < t.samples.size(); ++k) {
    const Sample &a = t.samples[k - 1], &b = t.samples[k];
    if (a.Q == b.Q) continue;
    ++changes;
    // The arrival kT + delay (k >= 1) must lie in (a.t, b.t].
    const double k_arrival = std::ceil((a.t - timing.delay) / timing.period - 1e-9);
    const double arrival = k_arrival * timing.period + timing.delay;
    EXPECT_GT(arrival, a.t - 1e-12) << b.t;
    EXPECT_LE(arrival, b.t + 1e-12) << b.t;
  }
  EXPECT_GE(changes, 25);  // nearly every command differs from the last
}

TEST(SampledControl, ConvergesToTheContinuousRunAtFirstOrderInThePeriod) {
  const Trajectory continuous = run(short_paper_job(1.0));
  std::vector<double> errors;
  for (double period : {4e-3, 2e-3, 1e-3}) {
    Scenario s = short_paper_job(1.0);
    s.controller.timing = sim::SampledTiming{period};
    const Trajectory t = run(s);
    double worst = 0;
    for (std::size_t k = 0; k < t.samples.size(); ++k)
      worst =
          std::max(worst, std::abs(t.samples[k].x1[kTheta2] - continuous.samples[k].x1[kTheta2]));
    errors.push_back(worst);
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double ratio = errors[i - 1] / errors[i];
    EXPECT_GT(ratio, 1.7) << "halving the period should halve the error (zero-order hold)";
    EXPECT_LT(ratio, 2.3);
  }
}

TEST(SampledControl, AutoPicksTheOneStepMethodAndSaysWhy) {
  Scenario s = short_paper_job(0.2);
  s.controller.timing = sim::SampledTiming{1e-3};
  const Trajectory t = run(s);
  EXPECT_EQ(t.method.method, IntegrationMethod::erk);
  EXPECT_NE(t.method.reason.find("sampled controller"), std::string::npos) << t.method.reason;
}

Scenario noisy_job(std::uint64_t seed) {
  Scenario s = short_paper_job(2.0);
  s.controller.timing = sim::SampledTiming{1e-3};
  s.solver.sample_interval = 1e-3;
  s.sensors.sigma_theta = 2e-4;
  s.sensors.sigma_theta_dot = 1e-3;
  s.sensors.seed = seed;
  return s;
}

TEST(Sensors, TheSameSeedGivesTheSameRunAndAnotherSeedAnother) {
  const Trajectory a = run(noisy_job(7)), b = run(noisy_job(7)), c = run(noisy_job(8));
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) ASSERT_EQ(a.samples[k].x1, b.samples[k].x1);
  EXPECT_NE(a.samples.back().x1, c.samples.back().x1);
  EXPECT_NE(a.measured[10].x1, c.measured[10].x1);
}

TEST(Sensors, TheMeasurementErrorHasTheConfiguredMeanAndDeviation) {
  const Scenario s = noisy_job(11);
  const Trajectory t = run(s);
  ASSERT_EQ(t.measured.size(), t.samples.size() - 1);  // every tick but none at the end
  for (auto [index, sigma] :
       {std::pair{0, s.sensors.sigma_theta}, {6, s.sensors.sigma_theta_dot}}) {
    double sum = 0, sum2 = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < t.measured.size(); ++k) {
      ASSERT_DOUBLE_EQ(t.measured[k].t, t.samples[k].t);
      for (int j = 0; j < 2; ++j) {
        const double e = index == 0 ? t.measured[k].x1[j] - t.samples[k].x1[j]
                                    : t.measured[k].x2[j] - t.samples[k].x2[j];
        sum += e;
        sum2 += e * e;
        ++n;
      }
    }
    const double mean = sum / n, deviation = std::sqrt(sum2 / n - mean * mean);
    // 5 standard errors: σ/√n for the mean, σ/√(2n) for the deviation.
    EXPECT_LT(std::abs(mean), 5 * sigma / std::sqrt(n)) << index;
    EXPECT_NEAR(deviation, sigma, 5 * sigma / std::sqrt(2.0 * n)) << index;
  }
}

TEST(Sensors, QuantisedAnglesAreWholeCountsWithinHalfAStep) {
  Scenario s = short_paper_job(0.5);
  s.controller.timing = sim::SampledTiming{1e-3};
  s.solver.sample_interval = 1e-3;
  s.sensors.counts_per_rev = 4096;
  const Trajectory t = run(s);
  const double step = 2 * std::numbers::pi / 4096;
  std::set<long> counts;
  for (std::size_t k = 0; k < t.measured.size(); ++k) {
    for (int j = 0; j < 2; ++j) {
      const double c = t.measured[k].x1[j] / step;
      EXPECT_NEAR(c, std::round(c), 1e-6);
      EXPECT_LE(std::abs(t.measured[k].x1[j] - t.samples[k].x1[j]), step / 2 * (1 + 1e-9));
      counts.insert(std::lround(c));
    }
  }
  EXPECT_GT(counts.size(), 10u);  // the paper ramp crosses many counts
}

TEST(Sensors, TheRootTangentIsTheChordAngleplusTheBoomsSlopeAtTheJoint) {
  Scenario s = short_paper_job(0.5);
  s.controller.actuation = Actuation::joints;  // so that the modes ring
  s.sensors.joint_angle = JointAngle::root_tangent;
  s.controller.c1 = s.controller.c2 = 2;
  const Trajectory t = run(s);
  ASSERT_EQ(t.measured.size(), t.samples.size());
  double leak = 0;
  for (std::size_t k = 0; k < t.samples.size(); ++k) {
    for (int j = 0; j < 2; ++j) {
      const double expected = t.samples[k].x1[j] + boom_slope(s.vehicle, j + 1, t.samples[k].x1, 0);
      EXPECT_NEAR(t.measured[k].x1[j], expected, 1e-12);
      leak = std::max(leak, std::abs(t.measured[k].x1[j] - t.samples[k].x1[j]));
    }
  }
  EXPECT_GT(leak, 1e-7) << "the modes should leak into the measured angle";
}

// Clamped-free booms are clamped at their roots at θ_j: the root tangent is θ_j itself.
TEST(Sensors, TheRootTangentOfClampedFreeBoomsIsTheirAngle) {
  VehicleParameters p;
  p.model = ModelVariant::full;
  p.modes = ModeFamily::clamped_free;
  const Vector6 x1 = (Vector6() << 1.1, 0.4, 0.01, -0.002, 0.02, 0.003).finished();
  const Vector6 x2 = (Vector6() << 0.2, -0.1, 0.3, 0.1, -0.2, 0.05).finished();
  Vector6 y1 = x1, y2 = x2;
  root_tangent(p, y1, y2);
  EXPECT_EQ(y1, x1);
  EXPECT_EQ(y2, x2);
  EXPECT_EQ(boom_slope(p, 1, x1, 0), 0);
  EXPECT_EQ(boom_slope(p, 2, x1, 0), 0);
}

TEST(Wind, TheBasketForceIsTheDragOfTheWindAndBacksteppingHoldsThePredictedOffset) {
  Scenario s = holding_job(3.0);
  s.disturbance.wind_speed = 12.5;
  const Trajectory t = run(s);
  const Sample& end = t.samples.back();
  const DisturbanceSettings& d = s.disturbance;
  const double drag = 0.5 * d.air_density * d.drag_coefficient * d.basket_area * 12.5 * 12.5;
  EXPECT_NEAR(end.wind_force.x(), drag, 1e-6 * drag);  // at rest: ½ ρ Cd A v², along +x
  EXPECT_NEAR(end.wind_force.y(), 0.0, 1e-6 * drag);
  // At rest under law (6) with the exact model: (1 + c1 c2) M̄ e = Q_wind.
  const BoomModel plant(s.vehicle);
  const double k = 1 + s.controller.c1 * s.controller.c2;
  const Vector6 predicted = plant.mass_matrix(end.x1).ldlt().solve(end.Q_disturbance) / k;
  const Vector6 offset = end.x1 - end.r;
  EXPECT_GT(std::abs(offset[kTheta1]), 1e-6) << "the wind should move the booms";
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(offset[i], predicted[i], 1e-3 * predicted.cwiseAbs().maxCoeff()) << i;
}

TEST(Payload, AStepGivesTheStaticOffsetTheControllersModelPredicts) {
  Scenario s = holding_job(4.0);
  s.disturbance.payload_steps = {{1.0, 230.0}};
  const Trajectory t = run(s);
  const Sample& end = t.samples.back();
  EXPECT_DOUBLE_EQ(end.load, 230.0);
  EXPECT_DOUBLE_EQ(t.samples.front().load, 150.0);
  // At rest: Q = h_plant(x) from the plant, Q = −(1 + c1 c2) M̄_c e + h_c(x) from the law.
  VehicleParameters heavier = s.vehicle;
  heavier.load = 230;
  const BoomModel plant(heavier), model(s.controller.model);
  const double k = 1 + s.controller.c1 * s.controller.c2;
  const Vector6 zero = Vector6::Zero();
  const Vector6 predicted = model.mass_matrix(end.x1).ldlt().solve(
                                model.bias_forces(end.x1, zero) - plant.bias_forces(end.x1, zero)) /
                            k;
  const Vector6 offset = end.x1 - end.r;
  EXPECT_GT(std::abs(offset[kTheta2]), 1e-5) << "the step should be visible";
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(offset[i], predicted[i], 1e-3 * std::abs(predicted[i])) << i;
  // And the transient: before the step the booms held still; after it they sag, then settle.
  double before = 0, after = 0;
  for (const Sample& x : t.samples) {
    const double e = (x.platform - x.platform_ref).norm();
    (x.t < 1.0 ? before : after) = std::max(x.t < 1.0 ? before : after, e);
  }
  EXPECT_LT(before, 1e-9);
  EXPECT_GT(after, 1e-4);
}

TEST(Payload, TheWorkOfTheForcesEqualsTheChangeOfEnergyAcrossSteps) {
  Scenario s = holding_job(1.0);
  s.vehicle.model = ModelVariant::consistent;  // the model that conserves energy
  s.controller.model = s.vehicle;
  s.disturbance.wind_speed = 8;
  s.disturbance.gust_amplitude = 4;
  s.disturbance.gust_period = 0.7;
  s.disturbance.payload_steps = {{0.3, 260.0}, {0.6, 90.0}};
  s.solver.sample_interval = 2e-5;
  const Trajectory t = run(s);
  ASSERT_EQ(t.payload_changes.size(), 2u);
  double work = 0, scale = 0;
  for (std::size_t k = 1; k < t.samples.size(); ++k) {
    const Sample &a = t.samples[k - 1], &b = t.samples[k];
    const double pa = (a.Q + a.Q_disturbance).dot(a.x2), pb = (b.Q + b.Q_disturbance).dot(b.x2);
    // A payload step at b's time: b already holds the new load, with the same state.
    work += 0.5 * (pa + pb) * (b.t - a.t);
    scale += 0.5 * (std::abs(pa) + std::abs(pb)) * (b.t - a.t);
  }
  double jumps = 0;
  for (const PayloadChange& c : t.payload_changes) {
    jumps += c.energy_after - c.energy_before;
    // The added (removed) mass's energy: ½ Δm |v|² + Δm g y at the platform.
    const auto at = std::find_if(t.samples.begin(), t.samples.end(),
                                 [&](const Sample& x) { return x.t >= c.t; });
    ASSERT_NE(at, t.samples.end());
    const double dm = c.load_after - c.load_before;
    const double expected = 0.5 * dm * platform_velocity(s.vehicle, at->x1, at->x2).squaredNorm() +
                            dm * s.vehicle.g * at->platform.y();
    EXPECT_NEAR(c.energy_after - c.energy_before, expected, 1e-9 * std::abs(expected));
  }
  const double change = t.samples.back().energy - t.samples.front().energy - jumps;
  EXPECT_NEAR(change, work, 1e-5 * scale) << "work " << work << " over |work| " << scale;
}

TEST(Sensors, ARootTangentEncoderDestabilisesTheJointsOnlyLoop) {
  // A finding, checked on the linearisation, of the torques on the chord angles (the sim's
  // default map; a job's is the pins): feeding back the root tangent then puts the booms'
  // undamped modes into the joint loop, non-collocated; the loop at t = 0 has an eigenvalue in
  // the right half plane, while the chord-angle loop has none. With torques at the pins the
  // tangent is collocated and the loop stable (TheEncoderFindingWithEachInputMapSensorAndModeFamily).
  Scenario s = short_paper_job(1.0);
  s.controller.actuation = Actuation::joints;
  auto growth = [](const Scenario& sc) {
    ClosedLoop loop(sc);
    const LoopSpectrum spectrum = loop_spectrum(sc, loop);
    double most = -INFINITY;
    for (auto l : spectrum.eigenvalues) most = std::max(most, l.real());
    return most;
  };
  const double chord = growth(s);
  s.sensors.joint_angle = JointAngle::root_tangent;
  const double tangent = growth(s);
  // The chord loop's undamped modes sit on the imaginary axis (0.007 1/s here is the difference
  // quotients' error); the tangent loop grows at about 60 1/s, doubling every 11 ms.
  EXPECT_LT(chord, 0.1);
  EXPECT_GT(tangent, 10.0);
}

}  // namespace
}  // namespace boomsim::sim

namespace boomsim::sim {
namespace {

// A set point 0.05 rad from the initial pose, held by a joint PD (paper model, joints only).
Scenario pd_set_point(bool gravity_compensation) {
  Scenario s = holding_job(8.0);
  Ramp& ramp = std::get<Ramp>(s.reference.form);
  ramp.theta1 += 0.05;
  ramp.theta2 -= 0.05;
  s.vehicle.damping = {0.02, 0.02};  // so that the ringing the step leaves dies out
  s.controller.model = s.vehicle;
  s.controller.kind = ControllerKind::pd;
  s.controller.actuation = Actuation::joints;
  s.controller.gravity_compensation = gravity_compensation;
  pd_gains(s.controller, s.controller.model, s.initial.x1.head<2>());
  return s;
}

TEST(Baselines, PdWithGravityCompensationHoldsASetPointWithZeroSteadyError) {
  const Trajectory t = run(pd_set_point(true));
  const Sample& end = t.samples.back();
  // The paper model's gravity on θ is the rigid model's exactly, and its modes carry none: the
  // equilibrium is θ = r, q = 0. What remains after 8 s is the decaying transient.
  EXPECT_LT(std::abs(end.x1[kTheta1] - end.r[kTheta1]), 1e-7);
  EXPECT_LT(std::abs(end.x1[kTheta2] - end.r[kTheta2]), 1e-7);
}

TEST(Baselines, PdWithoutGravityCompensationSagsByTheGravityTorqueOverTheGain) {
  const Scenario s = pd_set_point(false);
  const Trajectory t = run(s);
  const Sample& end = t.samples.back();
  // At rest kp (r − θ) = g(θ): solved for θ by fixed-point iteration (a contraction: g'/kp ≪ 1).
  const RigidTwoLink rigid(s.controller.model);
  Eigen::Vector2d theta = end.r.head<2>();
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d g = rigid.gravity(theta);
    theta = end.r.head<2>() - Eigen::Vector2d(g[0] / s.controller.kp[0], g[1] / s.controller.kp[1]);
  }
  for (int j = 0; j < 2; ++j) {
    const double predicted = theta[j] - end.r[j];
    EXPECT_GT(std::abs(predicted), 1e-4);
    EXPECT_NEAR(end.x1[j] - end.r[j], predicted, 1e-4 * std::abs(predicted)) << j;
  }
}

TEST(Baselines, PdUnderAConstantWindSettlesAtTheWindTorqueOverTheGain) {
  Scenario s = pd_set_point(true);
  Ramp& ramp = std::get<Ramp>(s.reference.form);
  ramp.theta1 = s.initial.x1[kTheta1];
  ramp.theta2 = s.initial.x1[kTheta2];
  s.disturbance.wind_speed = 12.5;
  const Trajectory t = run(s);
  const Sample& end = t.samples.back();
  // kp (r − θ) + Q_wind = 0 at rest (gravity is compensated).
  for (int j = 0; j < 2; ++j) {
    const double predicted = end.Q_disturbance[j] / s.controller.kp[j];
    EXPECT_GT(std::abs(predicted), 1e-6);
    EXPECT_NEAR(end.x1[j] - end.r[j], predicted, 2e-3 * std::abs(predicted)) << j;
  }
}

TEST(Baselines, ComputedTorqueGivesTheErrorDynamicsItsGainsChoose) {
  // Nearly rigid booms: the rigid model is then the plant, and e(t) solves ë + kd ė + kp e = 0.
  Scenario s = holding_job(1.0);
  s.vehicle.EI1 = s.vehicle.EI2 = 5e12;
  s.controller.model = s.vehicle;
  s.controller.kind = ControllerKind::computed_torque;
  s.controller.actuation = Actuation::joints;
  computed_torque_gains(s.controller);
  const double e0 = -0.05;
  std::get<Ramp>(s.reference.form).theta2 = s.initial.x1[kTheta2] - e0;
  const Trajectory t = run(s);
  // kp = 401, kd = 40: roots −20 ± i, e = e^{−20t} (e0 cos t + 20 e0 sin t) from rest.
  double worst = 0;
  for (const Sample& x : t.samples) {
    const double analytic = std::exp(-20 * x.t) * (e0 * std::cos(x.t) + 20 * e0 * std::sin(x.t));
    worst = std::max(worst, std::abs((x.x1[kTheta2] - x.r[kTheta2]) - analytic));
  }
  EXPECT_LT(worst, 1e-4 * std::abs(e0));
}

TEST(Baselines, ASampledPdIntegralRemovesTheSagAndItsClampBoundsIt) {
  Scenario s = pd_set_point(false);
  s.solver.duration = 20;
  s.controller.timing = sim::SampledTiming{1e-3};
  s.controller.ki = {0.5 * s.controller.kp[0], 0.5 * s.controller.kp[1]};
  const Trajectory integral = run(s);
  EXPECT_LT(std::abs(integral.samples.back().x1[kTheta2] - integral.samples.back().r[kTheta2]),
            1e-6);
  // A clamp below the gravity torque leaves the rest of the sag: kp e = g − limit.
  s.controller.integral_limit = {1e3, 1e3};
  const Trajectory clamped = run(s);
  const Sample& end = clamped.samples.back();
  const RigidTwoLink rigid(s.controller.model);
  const double g2 = rigid.gravity(end.x1.head<2>())[1];
  EXPECT_NEAR(end.r[kTheta2] - end.x1[kTheta2], (g2 - 1e3) / s.controller.kp[1],
              1e-3 * std::abs(g2 / s.controller.kp[1]));
}

}  // namespace
}  // namespace boomsim::sim

namespace boomsim::sim {
namespace {

// The encoder finding redone with each input map (torques at the pins or on the chord angles),
// each joint sensor (chord angle or the tangent at the pin) and each mode family, for joints-only
// backstepping and PD holding the paper vehicle's initial pose: the largest real part of the loop
// linearised there (loop_spectrum, difference quotients).
TEST(Sensors, TheEncoderFindingWithEachInputMapSensorAndModeFamily) {
  auto growth = [](ModeFamily modes, ControllerKind kind, TorqueMap map, JointAngle sensor) {
    Scenario s = holding_job(1.0);
    s.vehicle.modes = modes;
    if (modes == ModeFamily::clamped_free) s.vehicle.model = ModelVariant::full;
    s.controller.model = s.vehicle;
    s.controller.kind = kind;
    s.controller.actuation = Actuation::joints;
    s.controller.torque_map = map;
    s.sensors.joint_angle = sensor;
    if (kind == ControllerKind::pd)
      pd_gains(s.controller, s.controller.model, s.initial.x1.head<2>());
    ClosedLoop loop(s);
    double most = -INFINITY;
    for (auto l : loop_spectrum(s, loop).eigenvalues) most = std::max(most, l.real());
    return most;
  };
  const auto pp = ModeFamily::pinned_pinned, cf = ModeFamily::clamped_free;
  const auto bs = ControllerKind::backstepping, pd = ControllerKind::pd;
  const auto pins = TorqueMap::pins, chord_map = TorqueMap::chord;
  const auto tangent = JointAngle::root_tangent, chord = JointAngle::chord;
  // Measured (docs/VEHICLE.md's table); each bound well clear of its value. The physical pair,
  // torques at the pins read at the pins, is collocated: stable on pinned-pinned booms. Feeding
  // back the chord angle with pin torques (PD), or the tangent with chord torques, is not.
  struct Expect {
    ModeFamily modes;
    ControllerKind kind;
    TorqueMap map;
    JointAngle sensor;
    double measured, lo, hi;
  };
  for (const Expect& e : std::vector<Expect>{
           {pp, bs, pins, tangent, -16.67, -INFINITY, -10},
           {pp, bs, pins, chord, 0.0002, -0.1, 0.1},
           {pp, bs, chord_map, tangent, 60.59, 10, INFINITY},
           {pp, bs, chord_map, chord, 0, -0.1, 0.1},
           {pp, pd, pins, tangent, -16.78, -INFINITY, -10},
           {pp, pd, pins, chord, 51.27, 10, INFINITY},
           {pp, pd, chord_map, tangent, 50.92, 10, INFINITY},
           {pp, pd, chord_map, chord, -1.045, -INFINITY, -0.5},
           // Clamped-free: the tangent at the root is θ itself, so both sensors are one.
           {cf, bs, pins, tangent, 0.4918, 0.2, 1},
           {cf, bs, chord_map, tangent, 0.0072, -0.1, 0.1},
           {cf, pd, pins, tangent, -15.42, -INFINITY, -10},
           {cf, pd, chord_map, tangent, -15.83, -INFINITY, -10},
       }) {
    const double most = growth(e.modes, e.kind, e.map, e.sensor);
    std::printf("%s %s, torques %s, sensor %s: max Re = %.4g 1/s\n", to_string(e.modes),
                to_string(e.kind), to_string(e.map), to_string(e.sensor), most);
    EXPECT_GT(most, e.lo) << to_string(e.modes) << " " << to_string(e.kind) << " "
                          << to_string(e.map) << " " << to_string(e.sensor);
    EXPECT_LT(most, e.hi) << to_string(e.modes) << " " << to_string(e.kind) << " "
                          << to_string(e.map) << " " << to_string(e.sensor);
    if (e.modes == cf) {
      EXPECT_EQ(most, growth(e.modes, e.kind, e.map, chord));  // the same loop
    }
  }
}

}  // namespace
}  // namespace boomsim::sim
