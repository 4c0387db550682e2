// Wind forces by virtual work: a force F at the platform is Jᵀ F with J = ∂p/∂x1 of its true
// position; a load f per metre along boom j's normal n_j does f l_j²/2 on θ_j and f ∫φ_ji ds on
// its modes, and on boom 2 also f l2 ∂P/∂x1 · n2 through boom 1's tip P, boom 2's root.
#include "sim/disturbance.h"

#include <cmath>
#include <numbers>

#include "sim/cantilever_modes.h"
#include "sim/model.h"

namespace boomsim::sim {
namespace {

bool clamped_free(const VehicleParameters& p) {
  return p.modes == ModeFamily::clamped_free;
}

// The uniform loads f1 n1 and f2 n2 per metre on clamped-free booms: ∫φ_ji ds = A_ji l_j / m_j
// (uniform ρ), and boom 2's root P = l1 e1 + W1 n1 moves by u = l1 n1 − W1 e1 per θ1 and by n1
// per q1i, so u·n2 = l1 cd − W1 sd and n1·n2 = cd.
Vector6 clamped_free_boom_drag(const VehicleParameters& p, const Vector6& x1, double f1,
                               double f2) {
  const Eigen::Vector2d span1 = cantilever_boom(p, 1).A * (p.l1 / p.m1);
  const Eigen::Vector2d span2 = cantilever_boom(p, 2).A * (p.l2 / p.m2);
  const double delta = x1[kTheta1] - x1[kTheta2];
  const double cd = std::cos(delta), sd = std::sin(delta);
  const double W1 = x1[kQ11] + x1[kQ12];
  Vector6 Q;
  Q[kTheta1] = f1 * p.l1 * p.l1 / 2 + f2 * p.l2 * (p.l1 * cd - W1 * sd);
  Q[kTheta2] = f2 * p.l2 * p.l2 / 2;
  Q.segment<2>(kQ11) = f1 * span1 + Eigen::Vector2d::Constant(f2 * p.l2 * cd);
  Q.segment<2>(kQ21) = f2 * span2;
  return Q;
}

// The drag per metre normal to each boom from the wind's component along its normal
// (−sin θj, cos θj).
Eigen::Vector2d boom_drag_per_length(const DisturbanceSettings& d, double wind, double s1,
                                     double s2) {
  const double k = 0.5 * d.air_density * d.drag_coefficient * d.boom_area_per_length;
  const double n1 = -wind * s1, n2 = -wind * s2;
  return {k * std::abs(n1) * n1, k * std::abs(n2) * n2};
}

// Clamped-free booms: the basket's force through the true platform's Jacobian, at its true
// velocity J ẋ1.
Vector6 clamped_free_wind_forces(const DisturbanceSettings& d, const VehicleParameters& p,
                                 double wind, const Vector6& x1, const Vector6& x2,
                                 Eigen::Vector2d* basket) {
  const Eigen::Matrix<double, 2, 6> J = platform_jacobian(p, x1);
  const Eigen::Vector2d v = J * x2;
  if (wind == 0 && v.isZero()) {
    if (basket) basket->setZero();
    return Vector6::Zero();
  }
  const Eigen::Vector2d F = basket_wind_force(d, wind, v);
  if (basket) *basket = F;
  Vector6 Q = J.transpose() * F;
  if (d.boom_area_per_length > 0 && wind != 0) {
    const Eigen::Vector2d f =
        boom_drag_per_length(d, wind, std::sin(x1[kTheta1]), std::sin(x1[kTheta2]));
    Q += clamped_free_boom_drag(p, x1, f[0], f[1]);
  }
  return Q;
}

}  // namespace

double wind_speed(const DisturbanceSettings& d, double t) {
  if (!d.windy() || t < d.wind_start) return 0;
  double v = d.wind_speed;
  if (d.gust_amplitude != 0 && d.gust_period > 0)
    v += d.gust_amplitude * std::sin(2 * std::numbers::pi * (t - d.wind_start) / d.gust_period);
  return v;
}

Eigen::Vector2d basket_wind_force(const DisturbanceSettings& d, double wind,
                                  const Eigen::Vector2d& platform_velocity) {
  const Eigen::Vector2d relative(wind - platform_velocity.x(), -platform_velocity.y());
  return 0.5 * d.air_density * d.drag_coefficient * d.basket_area * relative.norm() * relative;
}

Eigen::Vector2d platform_velocity(const VehicleParameters& p, const Vector6& x1,
                                  const Vector6& x2) {
  if (clamped_free(p)) return platform_jacobian(p, x1) * x2;
  const double s1 = std::sin(x1[kTheta1]), c1 = std::cos(x1[kTheta1]);
  const double s2 = std::sin(x1[kTheta2]), c2 = std::cos(x1[kTheta2]);
  return {-p.l1 * s1 * x2[kTheta1] - p.l2 * s2 * x2[kTheta2],
          p.l1 * c1 * x2[kTheta1] + p.l2 * c2 * x2[kTheta2]};
}

Vector6 wind_forces(const DisturbanceSettings& d, const VehicleParameters& p, double t,
                    const Vector6& x1, const Vector6& x2, Eigen::Vector2d* basket) {
  const double wind = wind_speed(d, t);
  if (clamped_free(p)) return clamped_free_wind_forces(d, p, wind, x1, x2, basket);
  // Pinned-pinned modes vanish at the boom ends: the rigid kinematics are the true ones.
  Vector6 Q = Vector6::Zero();
  const Eigen::Vector2d v = platform_velocity(p, x1, x2);
  if (wind == 0 && v.isZero()) {
    if (basket) basket->setZero();
    return Q;
  }
  const Eigen::Vector2d F = basket_wind_force(d, wind, v);
  if (basket) *basket = F;
  const double s1 = std::sin(x1[kTheta1]), c1 = std::cos(x1[kTheta1]);
  const double s2 = std::sin(x1[kTheta2]), c2 = std::cos(x1[kTheta2]);
  Q[kTheta1] = -p.l1 * s1 * F.x() + p.l1 * c1 * F.y();
  Q[kTheta2] = -p.l2 * s2 * F.x() + p.l2 * c2 * F.y();
  if (d.boom_area_per_length > 0 && wind != 0) {
    // ∫ sin(iπs/l) ds = 2l/π for i = 1, 0 for i = 2; boom 2's root does not move with the modes.
    const Eigen::Vector2d f = boom_drag_per_length(d, wind, s1, s2);
    const double f1 = f[0], f2 = f[1];
    Q[kTheta1] += f1 * p.l1 * p.l1 / 2 + f2 * p.l2 * p.l1 * std::cos(x1[kTheta1] - x1[kTheta2]);
    Q[kTheta2] += f2 * p.l2 * p.l2 / 2;
    Q[kQ11] += f1 * 2 * p.l1 / std::numbers::pi;
    Q[kQ21] += f2 * 2 * p.l2 / std::numbers::pi;
  }
  return Q;
}

WindResultant wind_resultant(const DisturbanceSettings& d, const VehicleParameters& p, double t,
                             const Vector6& x1, const Vector6& x2) {
  WindResultant out;
  const double wind = wind_speed(d, t);
  const Eigen::Vector2d v = platform_velocity(p, x1, x2);
  if (wind == 0 && v.isZero()) return out;
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() * b.y() - a.y() * b.x();
  };
  const Eigen::Vector2d F = basket_wind_force(d, wind, v);
  out.force = F;
  out.moment = cross(platform_position(p, x1), F);
  if (d.boom_area_per_length > 0 && wind != 0) {
    const double t1 = x1[kTheta1], t2 = x1[kTheta2];
    const Eigen::Vector2d f = boom_drag_per_length(d, wind, std::sin(t1), std::sin(t2));
    const Eigen::Vector2d n1(-std::sin(t1), std::cos(t1)), n2(-std::sin(t2), std::cos(t2));
    const Eigen::Vector2d root2 = boom_point(p, 2, x1, 0);
    out.force += f[0] * p.l1 * n1 + f[1] * p.l2 * n2;
    out.moment += f[0] * p.l1 * p.l1 / 2 + f[1] * (p.l2 * cross(root2, n2) + p.l2 * p.l2 / 2);
  }
  return out;
}

}  // namespace boomsim::sim
