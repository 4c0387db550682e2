// Evaluation of the reference kinds with their first two derivatives.
#include "sim/reference.h"

#include <algorithm>

namespace boomsim::sim {
namespace {

// Value and derivatives of a rest-to-rest quintic from a to b over [t0, t1].
void quintic(double a, double b, double t0, double t1, double t, double& x, double& v,
             double& acc) {
  const double T = t1 - t0;
  const double tau = std::clamp((t - t0) / T, 0.0, 1.0);
  const double tau2 = tau * tau, tau3 = tau2 * tau;
  const double d = b - a;
  x = a + d * (10 * tau3 - 15 * tau3 * tau + 6 * tau3 * tau2);
  v = d * (30 * tau2 - 60 * tau3 + 30 * tau3 * tau) / T;
  acc = d * (60 * tau - 180 * tau2 + 120 * tau3) / (T * T);
}

}  // namespace

ReferenceSample evaluate(const Reference& ref, double t) {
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
      Eigen::Vector2d p, v, a;
      platform_reference(ref.path, t, p, v, a);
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

std::vector<double> breakpoints(const Reference& ref, double end) {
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

}  // namespace boomsim::sim
