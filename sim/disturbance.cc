// Wind forces by virtual work: a force F at the platform is Jᵀ F; a load f per metre normal to
// boom j does f l_j²/2 on θ_j, f l_2 l_1 cos(θ1 − θ2) on θ1 for boom 2, and f ∫ sin(iπs/l) ds
// (2 l/π for i = 1, 0 for i = 2) on its modes.
#include "sim/disturbance.h"

#include <cmath>
#include <numbers>

namespace boomsim::sim {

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
  const double s1 = std::sin(x1[kTheta1]), c1 = std::cos(x1[kTheta1]);
  const double s2 = std::sin(x1[kTheta2]), c2 = std::cos(x1[kTheta2]);
  return {-p.l1 * s1 * x2[kTheta1] - p.l2 * s2 * x2[kTheta2],
          p.l1 * c1 * x2[kTheta1] + p.l2 * c2 * x2[kTheta2]};
}

Vector6 wind_forces(const DisturbanceSettings& d, const VehicleParameters& p, double t,
                    const Vector6& x1, const Vector6& x2, Eigen::Vector2d* basket) {
  Vector6 Q = Vector6::Zero();
  const double wind = wind_speed(d, t);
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
    // The wind's component along each boom's normal (−sin θ, cos θ), and its drag per metre.
    const double k = 0.5 * d.air_density * d.drag_coefficient * d.boom_area_per_length;
    const double n1 = -wind * s1, n2 = -wind * s2;
    const double f1 = k * std::abs(n1) * n1, f2 = k * std::abs(n2) * n2;
    Q[kTheta1] += f1 * p.l1 * p.l1 / 2 + f2 * p.l2 * p.l1 * std::cos(x1[kTheta1] - x1[kTheta2]);
    Q[kTheta2] += f2 * p.l2 * p.l2 / 2;
    Q[kQ11] += f1 * 2 * p.l1 / std::numbers::pi;
    Q[kQ21] += f2 * 2 * p.l2 / std::numbers::pi;
  }
  return Q;
}

}  // namespace boomsim::sim
