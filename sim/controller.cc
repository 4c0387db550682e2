// Q = M̄[−z1 − c2 z2 − c1(x2 − ṙ) + r̈] + h(x1, x2), h from the controller's model.
#include "sim/controller.h"

namespace boomsim::sim {

TrackingErrors tracking_errors(double c1, const Vector6& x1, const Vector6& x2,
                               const ReferenceSample& ref) {
  TrackingErrors e;
  e.z1 = x1 - ref.r;
  e.z2 = x2 + c1 * e.z1 - ref.r_dot;
  return e;
}

double lyapunov_function(double c1, const Vector6& x1, const Vector6& x2,
                         const ReferenceSample& ref) {
  const TrackingErrors e = tracking_errors(c1, x1, x2, ref);
  return 0.5 * (e.z1.squaredNorm() + e.z2.squaredNorm());
}

BacksteppingController::BacksteppingController(const ControllerSettings& settings)
    : settings_(settings), model_(settings.model) {}

Vector6 BacksteppingController::forces(const Vector6& x1, const Vector6& x2,
                                       const ReferenceSample& ref) const {
  const ControllerSettings& c = settings_;
  if (c.kind == ControllerKind::none) return Vector6::Zero();
  const TrackingErrors e = tracking_errors(c.c1, x1, x2, ref);
  const Vector6 desired_acceleration = -e.z1 - c.c2 * e.z2 - c.c1 * (x2 - ref.r_dot) + ref.r_ddot;
  const BoomModel::Terms terms = model_.terms(x1, x2);
  Vector6 Q = terms.mass * desired_acceleration + terms.bias;
  if (c.actuation == Actuation::joints) Q.tail<4>().setZero();
  return Q;
}

}  // namespace boomsim::sim
