// The environment acting on the vehicle besides gravity: wind on the basket (and optionally on
// the booms), and payload changes of the plant.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "sim/parameters.h"

namespace boomsim::sim {

// The load of the plant becomes `load` at `time` (someone steps in, a tool is put down). The
// generalized velocities carry on: the mass joins or leaves moving with the platform.
struct PayloadStep {
  double time = 0;  // [s]
  double load = 0;  // [kg]

  bool operator==(const PayloadStep&) const = default;
};

struct DisturbanceSettings {
  // Horizontal wind in the boom plane, + along x: speed(t) = wind_speed + gust_amplitude
  // sin(2π (t − wind_start) / gust_period) from wind_start on, none before.
  double wind_speed = 0;  // [m/s]
  double wind_start = 0;  // [s]
  double gust_amplitude = 0;
  double gust_period = 0;           // [s]; needed with a gust amplitude
  double basket_area = 2.0;         // [m²], projected
  double drag_coefficient = 1.2;    // [-], a flat plate
  double air_density = 1.225;       // [kg/m³], sea level at 15 °C
  double boom_area_per_length = 0;  // [m²/m]; 0: the booms catch no wind
  std::vector<PayloadStep> payload_steps;

  bool windy() const { return wind_speed != 0 || gust_amplitude != 0; }
  bool any() const { return windy() || !payload_steps.empty(); }
  bool operator==(const DisturbanceSettings&) const = default;
};

// The wind speed at t [m/s].
double wind_speed(const DisturbanceSettings& d, double t);

// The wind's force on the basket [N]: drag ½ ρ Cd A |v| v of the air's velocity relative to the
// platform (so the basket's own motion is damped by the air).
Eigen::Vector2d basket_wind_force(const DisturbanceSettings& d, double wind,
                                  const Eigen::Vector2d& platform_velocity);

// The platform's true velocity J ẋ1, J = platform_jacobian(p, x1) (sim/model.h): the rigid booms'
// for pinned-pinned modes, with the tip deflections' share for clamped-free ones.
Eigen::Vector2d platform_velocity(const VehicleParameters& p, const Vector6& x1, const Vector6& x2);

// The generalized forces of the wind: the basket's force (at the platform's true velocity) through
// the true platform's Jacobian, Jᵀ F, plus (with boom_area_per_length) a uniform drag normal to
// each boom from the wind's component along its root normal n_j, by virtual work on every point
// of the booms (through ∫φ_ji ds on the modes, and for boom 2 through the motion of its root,
// boom 1's tip); `basket` receives the basket's force. The booms' own motion and slope are left
// out of their drag.
Vector6 wind_forces(const DisturbanceSettings& d, const VehicleParameters& p, double t,
                    const Vector6& x1, const Vector6& x2, Eigen::Vector2d* basket = nullptr);

// The same loads as one force [N] and its moment about the boom foot [N m, counter-clockwise]:
// the basket's force at the platform's true position, each boom's uniform drag f_j n_j along
// its bent centre line (∫ r × n_j ds = l_j²/2 for boom 1; boom 2's adds l2 P × n2 of its root P).
struct WindResultant {
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
  double moment = 0;
};
WindResultant wind_resultant(const DisturbanceSettings& d, const VehicleParameters& p, double t,
                             const Vector6& x1, const Vector6& x2);

}  // namespace boomsim::sim
