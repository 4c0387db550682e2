// The chassis on its outriggers: the two support reactions from the chassis's weight and the force
// and moment the boom system puts on the turntable (its gravity, its inertia, the wind), and the
// stability margin they leave.
#pragma once

#include <array>

#include <Eigen/Dense>

#include "sim/disturbance.h"
#include "sim/parameters.h"

namespace boomsim::sim {

// [vehicle.chassis]: the chassis and turntable as one rigid body standing on two tipping lines
// (the outrigger pads) in the boom plane, at the ground's height. mass = 0: not modelled.
struct ChassisParameters {
  double mass = 0;                               // [kg]
  std::array<double, 2> cog = {0, -1};           // x, y from the boom foot [m]
  std::array<double, 2> supports = {-2.5, 2.5};  // x of the rear and front pads [m]

  bool given() const { return mass > 0; }
  bool operator==(const ChassisParameters&) const = default;
};

// A point of a boom with its velocity and acceleration, from the state, its rates and the
// accelerations a (analytic: e' = n, n' = −e along each boom's angle; w linear in the q's).
struct PointMotion {
  Eigen::Vector2d r, v, a;
};
PointMotion boom_point_motion(const VehicleParameters& p, int boom, const Vector6& x1,
                              const Vector6& x2, const Vector6& a, double s);

// What the booms (their uniform mass, the load at the platform) put on the turntable at the boom
// foot: the force [N] and the moment [N m, counter-clockwise] the chassis receives, from the
// momentum and angular-momentum balances of the boom system (16-point Gauss-Legendre along each
// boom: exact for the rigid part, far below 1e-12 relative for the modes).
struct BoomLoads {
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
  double moment = 0;
};
BoomLoads boom_loads(const VehicleParameters& p, const Vector6& x1, const Vector6& x2,
                     const Vector6& a, const WindResultant& wind);

struct SupportReactions {
  double rear = 0, front = 0;  // [N], upward
  double margin = 0;           // the smaller over the total weight; below 0 the vehicle tips
  bool rear_lighter = false;   // the rear pad carries less: the vehicle would tip over the front
};
// The pads at the ground's height `ground` (the boom foot at 0).
SupportReactions support_reactions(const ChassisParameters& c, double g, double ground,
                                   double total_mass, const BoomLoads& loads);

}  // namespace boomsim::sim
