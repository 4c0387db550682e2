// Evaluation of the reference kinds with their first two derivatives.
#include "sim/reference.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace boomsim::sim {
namespace {

// Value and derivatives of a rest-to-rest quintic from a to b over [t0, t1].
void quintic(double a, double b, double t0, double t1, double t, double& x, double& v,
             double& acc) {
  double s = 0;
  quintic_profile(b - a, t1 - t0, t - t0, s, v, acc);
  x = a + s;
}

}  // namespace

// The reference before shaping.
static ReferenceSample unshaped(const Reference& ref, double t) {
  ReferenceSample s;
  switch (ref.kind) {
    case ReferenceKind::paper_ramp:
      s.r[kTheta1] = 2 * std::numbers::pi / 3;
      s.r[kTheta2] = std::numbers::pi * t / 180;
      s.r_dot[kTheta2] = std::numbers::pi / 180;
      break;
    case ReferenceKind::ramp:
      s.r[kTheta1] = ref.theta1 + ref.theta1_rate * t;
      s.r[kTheta2] = ref.theta2 + ref.theta2_rate * t;
      s.r_dot[kTheta1] = ref.theta1_rate;
      s.r_dot[kTheta2] = ref.theta2_rate;
      break;
    case ReferenceKind::quintic:
      quintic(ref.theta1_start, ref.theta1_end, ref.start_time, ref.end_time, t, s.r[kTheta1],
              s.r_dot[kTheta1], s.r_ddot[kTheta1]);
      quintic(ref.theta2_start, ref.theta2_end, ref.start_time, ref.end_time, t, s.r[kTheta2],
              s.r_dot[kTheta2], s.r_ddot[kTheta2]);
      break;
    case ReferenceKind::platform_path: {
      // Shaped in the platform's space: a convex combination of points of a segment stays on it.
      Eigen::Vector2d p = Eigen::Vector2d::Zero(), v = p, a = p;
      for (const ShaperImpulse& i :
           shaper_impulses(ref.shaper, ref.shaper_frequency, ref.shaper_damping)) {
        Eigen::Vector2d pi, vi, ai;
        platform_reference(ref.path, t - i.t, pi, vi, ai);
        p += i.a * pi, v += i.a * vi, a += i.a * ai;
      }
      const PlatformPath& path = ref.path;
      // Validation keeps the path inside the reach annulus and away from singular poses.
      if (auto pose = inverse_kinematics(path.l1, path.l2, path.elbow, p, v, a)) {
        s.r.head<2>() = pose->theta;
        s.r_dot.head<2>() = pose->rate;
        s.r_ddot.head<2>() = pose->acceleration;
      }
      break;
    }
  }
  return s;
}

static std::vector<double> unshaped_breakpoints(const Reference& ref, double end) {
  std::vector<double> out;
  if (ref.kind == ReferenceKind::platform_path) {
    for (double t : path_breakpoints(ref.path.plan))
      if (t > 0 && t < end) out.push_back(t);
    return out;
  }
  if (ref.kind != ReferenceKind::quintic) return out;
  for (double t : {ref.start_time, ref.end_time}) {
    if (t > 0 && t < end && (out.empty() || t > out.back())) out.push_back(t);
  }
  return out;
}

std::vector<ShaperImpulse> shaper_impulses(Shaper shaper, double frequency_hz, double damping) {
  if (shaper == Shaper::none || !(frequency_hz > 0)) return {{0.0, 1.0}};
  const double z = std::clamp(damping, 0.0, 0.99);
  const double wd = 2 * std::numbers::pi * frequency_hz * std::sqrt(1 - z * z);
  const double half = std::numbers::pi / wd;  // half the damped period
  const double K = std::exp(-z * std::numbers::pi / std::sqrt(1 - z * z));
  switch (shaper) {
    case Shaper::zv:
      return {{0.0, 1 / (1 + K)}, {half, K / (1 + K)}};
    case Shaper::zvd: {
      const double d = (1 + K) * (1 + K);
      return {{0.0, 1 / d}, {half, 2 * K / d}, {2 * half, K * K / d}};
    }
    case Shaper::ei: {
      constexpr double V = 0.05;  // the residual vibration tolerated at the design frequency
      return {{0.0, (1 + V) / 4}, {half, (1 - V) / 2}, {2 * half, (1 + V) / 4}};
    }
    case Shaper::none:
      break;
  }
  return {{0.0, 1.0}};
}

ReferenceSample evaluate(const Reference& ref, double t) {
  if (ref.shaper == Shaper::none || ref.kind == ReferenceKind::platform_path)
    return unshaped(ref, t);
  ReferenceSample out;
  for (const ShaperImpulse& i :
       shaper_impulses(ref.shaper, ref.shaper_frequency, ref.shaper_damping)) {
    const ReferenceSample s = unshaped(ref, t - i.t);
    out.r += i.a * s.r;
    out.r_dot += i.a * s.r_dot;
    out.r_ddot += i.a * s.r_ddot;
  }
  return out;
}

std::vector<double> breakpoints(const Reference& ref, double end) {
  std::vector<double> out;
  for (const ShaperImpulse& i :
       shaper_impulses(ref.shaper, ref.shaper_frequency, ref.shaper_damping)) {
    for (double b : unshaped_breakpoints(ref, end)) {
      if (b + i.t > 0 && b + i.t < end) out.push_back(b + i.t);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace boomsim::sim
