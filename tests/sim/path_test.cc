// Tests sim/path.cc: the inverse kinematics against the forward kinematics, the reference's
// derivatives against central differences of itself, the time laws' peaks against their limits,
// and a platform-path job tracking its path.
#include "sim/path.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include <complex>
#include <cstdio>
#include <utility>

#include "sim/disturbance.h"
#include "sim/integrators.h"
#include "sim/method_choice.h"
#include "sim/model.h"
#include "sim/reference.h"
#include "sim/simulate.h"

namespace boomsim::sim {
namespace {

TEST(InverseKinematics, ForwardOfInverseIsThePointInBothConfigurations) {
  const VehicleParameters p;
  int checked = 0;
  for (double x = -15; x <= 15; x += 0.37) {
    for (double y = -15; y <= 15; y += 0.41) {
      const Eigen::Vector2d target(x, y);
      if (elbow_sine(p.l1, p.l2, target.norm()) < 1e-3) continue;
      for (Elbow elbow : {Elbow::up, Elbow::down}) {
        const auto theta = inverse_kinematics(p.l1, p.l2, elbow, target);
        if (target.norm() >= p.l1 + p.l2 || target.norm() <= std::abs(p.l1 - p.l2)) {
          EXPECT_FALSE(theta) << x << ", " << y;
          continue;
        }
        ASSERT_TRUE(theta) << x << ", " << y;
        EXPECT_LT((platform_position(p, (*theta)[0], (*theta)[1]) - target).norm(), 1e-12);
        EXPECT_EQ(elbow_of((*theta)[0], (*theta)[1]), elbow);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 2000);
}

PlatformPath test_path(PathProfile profile) {
  PlatformPath path;
  path.waypoints = {{4.0, 10.0}, {6.0, 11.0}, {6.0, 8.0}, {9.0, 6.0}};
  path.profile = profile;
  path.dwell = 0.5;
  path.start_time = 0.3;
  path.plan = plan_path(path);
  return path;
}

TEST(PlatformPath, TheJointReferenceDerivativesAreThoseOfTheReferenceItself) {
  for (PathProfile profile : {PathProfile::quintic, PathProfile::trapezoid}) {
    const Reference ref{PathReference{.path = test_path(profile)}};
    const std::vector<double> kinks = breakpoints(ref, 100);
    const double h = 1e-5;
    for (double t = 0.05; t < ref.path()->plan.end + 1; t += 0.137) {
      // Central differences need the reference smooth over [t − h, t + h].
      bool smooth = true;
      for (double k : kinks) smooth = smooth && std::abs(k - t) > 2 * h;
      if (!smooth) continue;
      const ReferenceSample s = evaluate(ref, t), a = evaluate(ref, t - h),
                            b = evaluate(ref, t + h);
      for (int j = 0; j < 2; ++j) {
        EXPECT_NEAR(s.r_dot[j], (b.r[j] - a.r[j]) / (2 * h), 1e-8) << t;
        EXPECT_NEAR(s.r_ddot[j], (b.r_dot[j] - a.r_dot[j]) / (2 * h), 1e-6) << t;
      }
      // And the joint reference puts the platform on the planned point.
      Eigen::Vector2d p, v, acc;
      platform_reference(*ref.path(), t, p, v, acc);
      EXPECT_LT((platform_position(VehicleParameters{}, s.r[0], s.r[1]) - p).norm(), 1e-12);
    }
  }
}

TEST(PlatformPath, TheFastestLawsReachTheirLimitsAndNoMore) {
  for (PathProfile profile : {PathProfile::quintic, PathProfile::trapezoid}) {
    for (double length : {0.05, 0.3, 3.0}) {
      const SegmentLaw law = fastest_law(profile, length, 0.4, 0.5);
      double top_v = 0, top_a = 0, s = 0, v = 0, a = 0;
      for (double tau = 0; tau <= law.duration; tau += law.duration / 20000) {
        law.at(tau, s, v, a);
        top_v = std::max(top_v, v);
        top_a = std::max(top_a, std::abs(a));
      }
      law.at(law.duration, s, v, a);
      EXPECT_NEAR(s, length, 1e-12);
      EXPECT_LE(top_v, 0.4 * (1 + 1e-9));
      EXPECT_LE(top_a, 0.5 * (1 + 1e-9));
      // One of the two limits binds.
      EXPECT_TRUE(std::abs(top_v - 0.4) < 1e-3 || std::abs(top_a - 0.5) < 1e-3)
          << to_string(profile) << " " << length << ": " << top_v << ", " << top_a;
      EXPECT_NEAR(law.peak_speed(), top_v, 1e-3);
    }
  }
}

// A closed path (it ends where it starts) near its start: the platform 1 mm off is projected on
// the first segment, where the reference is (along-track 0), not on the last pass through the
// same point (along-track the whole path's length, as the nearest point of the polyline gave).
TEST(PlatformPath, AClosedPathIsFollowedWhereTheReferenceIsNotAtItsNearestPass) {
  PlatformPath path;
  path.waypoints = {{4, 10}, {7, 11}, {7, 8.5}, {4, 10}};
  double length = 0;
  for (std::size_t i = 0; i + 1 < path.waypoints.size(); ++i)
    length += (path.waypoints[i + 1] - path.waypoints[i]).norm();
  // Just off the start, on the side of the closing segment: nearest to it.
  const Eigen::Vector2d e = (path.waypoints[2] - path.waypoints[3]).normalized();
  const Eigen::Vector2d p = path.waypoints[0] + 1e-3 * e + 1e-4 * Eigen::Vector2d(-e.y(), e.x());
  const PathProjection start = project_on_path(path, p, 0);
  EXPECT_LT(start.arc, 1.1e-3);
  EXPECT_LT(start.distance, 1.1e-3);
  // At the end of the path the same point is the last segment's end.
  const PathProjection end = project_on_path(path, p, length);
  EXPECT_NEAR(end.arc, length - 1e-3, 1e-6);
  EXPECT_NEAR(end.distance, 1e-4, 1e-9);
}

TEST(PlatformPath, AFullyActuatedJobTracksThePathAndMeetsEachWaypointOnTime) {
  Scenario s;
  s.reference.set_kind(ReferenceKind::platform_path);
  *s.reference.path() = test_path(PathProfile::trapezoid);
  s.initial.x1.head<2>() =
      *inverse_kinematics(s.vehicle.l1, s.vehicle.l2, Elbow::up, Eigen::Vector2d(4.2, 9.8));
  s.controller.model = s.vehicle;
  s.solver.duration = s.reference.path()->plan.end + 1;
  const auto t = simulate(s);
  ASSERT_TRUE(t) << t.error().message;
  const PlatformPath& path = *s.reference.path();
  for (const Sample& x : t->samples) {
    if (x.t < 1.0) continue;
    EXPECT_LT(project_on_path(path, x.platform, reference_arc(path.plan, x.t)).distance, 1e-3)
        << x.t;
  }
  for (const PathPlan::Segment& seg : path.plan.segments) {
    const double due = seg.start + seg.law.duration;
    const auto at = std::find_if(t->samples.begin(), t->samples.end(),
                                 [&](const Sample& x) { return x.t >= due - 1e-12; });
    ASSERT_NE(at, t->samples.end());
    // Within the distance the platform can travel in one sample interval.
    EXPECT_LT((at->platform - seg.to).norm(), 1e-3) << due;
  }
}

}  // namespace
}  // namespace boomsim::sim

namespace boomsim::sim {
namespace {

// The soft-boom vehicle (first modes near 1.5 Hz), joints-only, a rest-to-rest move of θ2.
Scenario soft_move(Shaper shaper, double frequency, double damping) {
  Scenario s;
  s.vehicle.EI1 = 3e5;
  s.vehicle.EI2 = 2.5e5;
  s.vehicle.damping = {0.02, 0.02};
  s.controller.model = s.vehicle;
  s.controller.actuation = Actuation::joints;
  s.reference.set_kind(ReferenceKind::quintic);
  Quintic& move = std::get<Quintic>(s.reference.form);
  move.theta2_start = 0.52;
  move.theta2_end = 0.8;
  move.start_time = 0.5;
  move.end_time = 2.5;
  move.shaping = {shaper, frequency, damping};
  s.solver.duration = 12;
  return s;
}

// The peak |q21| once the (shaped) move is over.
double residual(const Scenario& s) {
  const auto t = simulate(s);
  EXPECT_TRUE(t) << t.error().message;
  const Quintic& q = std::get<Quintic>(s.reference.form);
  const double over =
      q.end_time +
      shaper_impulses(q.shaping.shaper, q.shaping.frequency, q.shaping.damping).back().t + 0.5;
  double peak = 0;
  for (const Sample& x : t->samples)
    if (x.t > over) peak = std::max(peak, std::abs(x.x1[kQ21]));
  return peak;
}

TEST(InputShaping, ShapersCancelTheResidualVibrationOfTheLowestMode) {
  // The loop's lowest lightly damped mode at the start, as shaper_frequency = "auto" finds it.
  const Scenario plain = soft_move(Shaper::none, 1, 0);
  const ClosedLoop loop(plain);
  double wn = INFINITY, zeta = 0;
  for (auto l : loop_spectrum(plain, loop).eigenvalues) {
    const double z = -l.real() / std::abs(l);
    if (l.imag() > 0 && z < kLightDamping && std::abs(l) < wn) wn = std::abs(l), zeta = z;
  }
  ASSERT_TRUE(std::isfinite(wn));
  const double f = wn / (2 * std::numbers::pi);
  EXPECT_GT(f, 1.0);
  EXPECT_LT(f, 2.0);
  const double unshaped = residual(plain);
  EXPECT_GT(unshaped, 1e-3);
  EXPECT_LT(residual(soft_move(Shaper::zv, f, zeta)), unshaped / 5);
  // ZVD is robust: 20 % off the frequency still cuts the vibration threefold.
  EXPECT_LT(residual(soft_move(Shaper::zvd, 0.8 * f, zeta)), unshaped / 3);
  EXPECT_LT(residual(soft_move(Shaper::zvd, 1.2 * f, zeta)), unshaped / 3);
}

TEST(InputShaping, TheImpulsesSumToOneAndZvCancelsItsOwnMode) {
  for (Shaper s : {Shaper::zv, Shaper::zvd, Shaper::ei}) {
    double sum = 0;
    for (const ShaperImpulse& i : shaper_impulses(s, 1.5, 0.03)) sum += i.a;
    EXPECT_NEAR(sum, 1.0, 1e-15);
  }
  // The residual vibration of a damped mode after ZV's impulses: Σ A_i e^{ζ ω t_i} e^{i ω_d t_i}.
  const double f = 1.5, z = 0.03, wn = 2 * std::numbers::pi * f, wd = wn * std::sqrt(1 - z * z);
  for (Shaper s : {Shaper::zv, Shaper::zvd}) {
    std::complex<double> r = 0;
    for (const ShaperImpulse& i : shaper_impulses(s, f, z))
      r += i.a * std::exp(z * wn * i.t) * std::exp(std::complex<double>(0, wd * i.t));
    EXPECT_LT(std::abs(r), 1e-12) << to_string(s);
  }
}

// EI's amplitudes are the undamped ones, at the damped period: on a damped mode its residual
// vibration at the design frequency (relative to an unshaped impulse's, e^{−ζ ω t_last} |Σ A_i
// e^{ζ ω t_i} e^{i ω_d t_i}|) stays near the 5 % it is designed for, measured: 4.79 % at ζ = 0.02,
// 4.83 % at 0.05, 5.57 % at 0.1, 8.52 % at 0.2 (docs/PATHS.md).
TEST(InputShaping, TheEiShapersResidualOnADampedModeStaysNearItsFivePercent) {
  const double f = 1.5, wn = 2 * std::numbers::pi * f;
  for (const auto& [z, measured] :
       {std::pair{0.0, 0.05}, {0.02, 0.04793}, {0.05, 0.04828}, {0.1, 0.05571}, {0.2, 0.08515}}) {
    const double wd = wn * std::sqrt(1 - z * z);
    const std::vector<ShaperImpulse> impulses = shaper_impulses(Shaper::ei, f, z);
    std::complex<double> r = 0;
    for (const ShaperImpulse& i : impulses)
      r += i.a * std::exp(z * wn * i.t) * std::exp(std::complex<double>(0, wd * i.t));
    const double residual = std::exp(-z * wn * impulses.back().t) * std::abs(r);
    std::printf("EI at zeta = %.2f: residual %.5f of the unshaped\n", z, residual);
    EXPECT_NEAR(residual, measured, 1e-5) << z;
  }
}

}  // namespace
}  // namespace boomsim::sim
