// Hydraulic cylinders driving the two joints: their pivots on the bent booms, the chamber
// pressures behind a 4/3 critical-centre proportional valve (turbulent edges, a spool lag,
// relief, no negative pressure), end stops, the force each puts into every generalized
// coordinate by virtual work, and the inner force loop that turns the law's joint commands U1, U2
// into spool commands (docs/VEHICLE.md, "Hydraulics").
#pragma once

#include <array>
#include <optional>

#include <Eigen/Dense>

#include "sim/enum_names.h"
#include "sim/parameters.h"
#include "sim/reference.h"

namespace boomsim::sim {

// What drives the joints: ideal torques through a lag (sim/actuators.h) or cylinders.
enum class ActuatorKind { torque, hydraulic };

// One cylinder. Cylinder 1: `base` [x, y] on the turntable from joint 1's pin, `rod_end` [s, d] on
// boom 1 (s along it from its root, d along its normal n1). Cylinder 2: `base` [a, d] on boom 1
// from joint 2's pin (a along e1, negative back along boom 1; d along n1), `rod_end` [s, d] on
// boom 2. A pivot off the centre line moves with the boom's deflection and its slope.
struct Cylinder {
  std::array<double, 2> base = {0, 0};     // [m]
  std::array<double, 2> rod_end = {0, 0};  // [m]
  double bore = 0;                         // piston diameter [m]
  double rod = 0;                          // rod diameter [m]
  std::array<double, 2> stroke = {0, 0};   // pin-to-pin length limits [L_min, L_max] [m]

  double piston_area() const;   // A_A, the cap side
  double annulus_area() const;  // A_B, the rod side
  bool operator==(const Cylinder&) const = default;
};

struct PistonFriction {
  double viscous = 0;  // [N s/m]
  double coulomb = 0;  // [N], smoothed as coulomb · tanh(L̇ / kCoulombSpeed)
  bool operator==(const PistonFriction&) const = default;
};

// Shared by both cylinders: one pump, one tank, one valve type.
struct HydraulicSupply {
  double supply_pressure = 25e6;        // p_S [Pa]
  double tank_pressure = 0;             // p_T [Pa]
  double relief_pressure = 28e6;        // [Pa]
  double bulk_modulus = 1.0e9;          // β, effective [Pa]
  double dead_volume = 1.0e-3;          // V0, each chamber at its stroke end [m³]
  double valve_rated_flow = 1.6667e-3;  // Q_n [m³/s] at full opening and the rated drop
  double valve_rated_drop = 3.5e6;      // Δp_n per metering edge [Pa]
  double valve_bandwidth = 20;          // the spool's first-order lag [Hz]
  double leakage = 0;                   // A ↔ B [m³/(s Pa)]
  PistonFriction friction;
  // The inner loop's force gain [1/N] (spool per newton of force error); none: the default of
  // default_force_gain, resolved by compile.
  std::optional<double> force_gain;

  // K = Q_n / √Δp_n [m³/(s √Pa)].
  double valve_coefficient() const;
  bool operator==(const HydraulicSupply&) const = default;
};

struct HydraulicSettings {
  std::array<Cylinder, 2> cylinders;
  HydraulicSupply supply;
  // The resolved force gains [1/N] (compile fills them from supply.force_gain or the default).
  std::array<double, 2> force_gain = {0, 0};
  bool operator==(const HydraulicSettings&) const = default;
};

// The stated constants of the model (docs/VEHICLE.md).
inline constexpr double kEndStopStiffness = 1e9;      // [N/m] beyond a stroke end
inline constexpr double kEndStopDamping = 1e7;        // [N s/m] while beyond it
inline constexpr double kCoulombSpeed = 1e-3;         // [m/s]
inline constexpr double kOrificeSmoothing = 1e4;      // [Pa]: √|Δp| is smoothed below this
inline constexpr double kReliefCrackFraction = 0.95;  // the relief cracks at 0.95 p_relief
inline constexpr double kReliefFlowFactor = 5;        // it passes 5 Q_n at p_relief
inline constexpr double kCavitationPressure = 1e4;    // [Pa]: below it a chamber stops emptying
inline constexpr double kMinMomentArm = 0.01;  // [m]: |∂L/∂θ| at least this along the motion
inline constexpr int kHydraulicStates = 6;     // p1A, p1B, p2A, p2B, u1, u2 after x1, x2

// A cylinder's length at x1 and its gradient ∂L/∂x1 (the pivots on the bent booms).
struct CylinderGeometry {
  double length = 0;
  Eigen::Matrix<double, 1, 6> gradient = Eigen::Matrix<double, 1, 6>::Zero();
};
CylinderGeometry cylinder_geometry(const VehicleParameters& p, const Cylinder& c, int cylinder,
                                   const Vector6& x1);

// The hydraulic states after x1, x2 in the integrated state.
struct HydraulicState {
  Eigen::Vector4d pressures = Eigen::Vector4d::Zero();  // p1A, p1B, p2A, p2B [Pa]
  Eigen::Vector2d spool = Eigen::Vector2d::Zero();      // u1, u2 in [−1, 1]
};

// Everything the plant's hydraulics give at one state.
struct HydraulicForces {
  Vector6 Q = Vector6::Zero();                       // Σ F_j ∂L_j/∂x1
  Eigen::Vector2d length = Eigen::Vector2d::Zero();  // L1, L2 [m]
  Eigen::Vector2d speed = Eigen::Vector2d::Zero();   // L̇1, L̇2 [m/s]
  Eigen::Vector2d force = Eigen::Vector2d::Zero();   // F1, F2 along the cylinders [N]
  Eigen::Vector4d pressure_rate = Eigen::Vector4d::Zero();
  Eigen::Vector4d valve_flow = Eigen::Vector4d::Zero();    // into A from the valve, out of B to it
  Eigen::Vector4d relief_flow = Eigen::Vector4d::Zero();   // out of each chamber [m³/s]
  Eigen::Vector2d supply_power = Eigen::Vector2d::Zero();  // p_S Q from the pump − p_T Q to tank
};

// The cylinders' forces and the pressures' rates at (x1, x2) with the spools where they are.
HydraulicForces hydraulic_forces(const VehicleParameters& p, const HydraulicSettings& h,
                                 const Vector6& x1, const Vector6& x2, const HydraulicState& s);

// The pressure force p_A A_A − p_B A_B of each cylinder (what the inner loop measures).
Eigen::Vector2d pressure_forces(const HydraulicSettings& h, const Eigen::Vector4d& pressures);

// The inner force loop: the cylinder forces F that give the joint commands U on θ1, θ2 through
// the rigid moment arms at the measured angles (Jᵀ F = U, J = ∂L/∂θ), a spool feed-forward
// for the reference's piston speed, and force feedback on the measured pressures; clamped to
// [−1, 1].
Eigen::Vector2d spool_commands(const VehicleParameters& p, const HydraulicSettings& h,
                               const Vector6& x1_measured, const Eigen::Vector2d& U,
                               const Eigen::Vector4d& pressures, const ReferenceSample& ref);

// The load each cylinder sees and its hydraulic natural frequency at a rigid pose.
struct HydraulicMode {
  double stiffness = 0;   // β (A_A²/V_A + A_B²/V_B) [N/m]
  double mass = 0;        // m_eq [kg]
  double omega = 0;       // ω_h [rad/s]
  double force_gain = 0;  // the default inner-loop gain [1/N]
};
// m_eq from the rigid boom's inertia (M̄'s angle block at q = 0) over the moment arm squared:
// cylinder 2 with θ1 held, cylinder 1 with joint 2 held (both angles turning together).
std::array<HydraulicMode, 2> hydraulic_modes(const VehicleParameters& p, const HydraulicSettings& h,
                                             double theta1, double theta2);

// The pressures that hold the rigid pose (θ1, θ2) at rest against gravity: each cylinder's B
// side at tank + its share, A side what the static force needs (docs/VEHICLE.md). Used as the
// run's initial pressures.
Eigen::Vector4d holding_pressures(const VehicleParameters& p, const HydraulicSettings& h,
                                  const Vector6& x1);

}  // namespace boomsim::sim

namespace boomsim {
template <>
struct EnumNames<sim::ActuatorKind> {
  static constexpr std::array<std::pair<sim::ActuatorKind, const char*>, 2> names = {{
      {sim::ActuatorKind::torque, "torque"},
      {sim::ActuatorKind::hydraulic, "hydraulic"},
  }};
};
}  // namespace boomsim
