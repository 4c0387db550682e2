// Q = M̄[−z1 − c2 z2 − c1(x2 − ṙ) + r̈] + h(x1, x2), h from the controller's model.
#include "sim/controller.h"

#include "sim/model.h"

namespace boomsim::sim {

const char* to_string(ControllerKind kind) {
  return kind == ControllerKind::backstepping ? "backstepping" : "none";
}

const char* to_string(Actuation actuation) {
  return actuation == Actuation::full ? "full" : "joints";
}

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

Vector6 control_forces(const ControllerSettings& controller, const Vector6& x1, const Vector6& x2,
                       const ReferenceSample& ref) {
  if (controller.kind == ControllerKind::none) return Vector6::Zero();
  const TrackingErrors e = tracking_errors(controller.c1, x1, x2, ref);
  const Vector6 desired_acceleration =
      -e.z1 - controller.c2 * e.z2 - controller.c1 * (x2 - ref.r_dot) + ref.r_ddot;
  Vector6 Q = mass_matrix(controller.model, x1) * desired_acceleration +
              bias_forces(controller.model, x1, x2);
  if (controller.actuation == Actuation::joints) Q.tail<4>().setZero();
  return Q;
}

}  // namespace boomsim::sim
