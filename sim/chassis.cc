// Support reactions of the chassis: the boom system's balances of momentum and angular momentum
// about the boom foot give the force and moment on the turntable; the chassis's statics about a
// pad give the reactions.
#include "sim/chassis.h"

#include <cmath>

#include "sim/cantilever_modes.h"
#include "sim/model.h"

namespace boomsim::sim {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// The motion of a point s e + w n on a boom at angle θ (rates θ̇, θ̈; w, ẇ, ẅ its deflection's).
PointMotion along(double theta, double rate, double accel, double s, double w, double wd,
                  double wdd) {
  const Eigen::Vector2d e(std::cos(theta), std::sin(theta)), n(-e.y(), e.x());
  PointMotion m;
  m.r = s * e + w * n;
  m.v = s * rate * n + wd * n - w * rate * e;
  m.a = s * accel * n - s * rate * rate * e + wdd * n - 2 * wd * rate * e - w * accel * e -
        w * rate * rate * n;
  return m;
}

}  // namespace

PointMotion boom_point_motion(const VehicleParameters& p, int boom, const Vector6& x1,
                              const Vector6& x2, const Vector6& a, double s) {
  auto on = [&](int j, double at) {
    const int th = j == 1 ? kTheta1 : kTheta2;
    return along(x1[th], x2[th], a[th], at, boom_deflection(p, j, x1, at),
                 boom_deflection(p, j, x2, at), boom_deflection(p, j, a, at));
  };
  if (boom == 1) return on(1, s);
  const PointMotion root = on(1, p.l1), m = on(2, s);
  return {root.r + m.r, root.v + m.v, root.a + m.a};
}

BoomLoads boom_loads(const VehicleParameters& p, const Vector6& x1, const Vector6& x2,
                     const Vector6& a, const WindResultant& wind) {
  constexpr int kNodes = 16;
  static const GaussLegendreRule gauss = gauss_legendre(kNodes);  // on [−1, 1]
  // Σ m a and Σ m (r × a) − the gravity's and the wind's share: what the turntable must supply.
  Eigen::Vector2d momentum_rate = Eigen::Vector2d::Zero();
  double angular_rate = 0, weight_moment = 0;
  auto add = [&](const PointMotion& m, double mass) {
    momentum_rate += mass * m.a;
    angular_rate += mass * cross(m.r, m.a);
    weight_moment += mass * m.r.x();
  };
  for (int boom = 1; boom <= 2; ++boom) {
    const double l = boom == 1 ? p.l1 : p.l2, mass = boom == 1 ? p.m1 : p.m2;
    for (int i = 0; i < kNodes; ++i)
      add(boom_point_motion(p, boom, x1, x2, a, l * (1 + gauss.nodes[i]) / 2),
          mass * gauss.weights[i] / 2);
  }
  add(boom_point_motion(p, 2, x1, x2, a, p.l2), p.load);
  const double total = p.m1 + p.m2 + p.load;
  // On the booms: F_turntable + m g⃗ + F_wind = Σ m a, and about the foot (the pin force passes
  // through it) τ + Σ r × m g⃗ + M_wind = Σ r × m a. The chassis receives −F and −τ.
  const Eigen::Vector2d on_booms = momentum_rate + Eigen::Vector2d(0, total * p.g) - wind.force;
  const double torque_on_booms = angular_rate + p.g * weight_moment - wind.moment;
  return {-on_booms, -torque_on_booms};
}

SupportReactions support_reactions(const ChassisParameters& c, double g, double ground,
                                   double total_mass, const BoomLoads& loads) {
  const double xr = c.supports[0], xf = c.supports[1];
  const double weight = c.mass * g;
  // Moments about the front pad (xf, ground) of what acts on the chassis: its weight at the cog,
  // the booms' force at the foot (0, 0) and their moment; the pads' friction acts at the ground's
  // height and has no moment there.
  const Eigen::Vector2d foot(-xf, -ground);
  const double others = (c.cog[0] - xf) * -weight + cross(foot, loads.force) + loads.moment;
  SupportReactions out;
  out.rear = -others / (xr - xf);
  out.front = weight - loads.force.y() - out.rear;
  const double total_weight = weight + total_mass * g;
  out.rear_lighter = out.rear < out.front;
  out.margin = std::min(out.rear, out.front) / total_weight;
  return out;
}

}  // namespace boomsim::sim
