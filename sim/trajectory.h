// Trajectory: the one contract between simulation and everything downstream (figures, video,
// report). Fixed-rate samples of the closed loop plus the integrator's statistics.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sim/hydraulics.h"
#include "sim/methods.h"
#include "sim/parameters.h"

namespace boomsim::sim {

// The cylinders at a sample (hydraulic drives only).
struct HydraulicSample {
  Eigen::Vector2d length = Eigen::Vector2d::Zero();         // L1, L2 pin to pin [m]
  Eigen::Vector2d speed = Eigen::Vector2d::Zero();          // L̇1, L̇2 [m/s]
  Eigen::Vector4d pressures = Eigen::Vector4d::Zero();      // p1A, p1B, p2A, p2B [Pa]
  Eigen::Vector2d spool = Eigen::Vector2d::Zero();          // u1, u2 in [−1, 1]
  Eigen::Vector2d spool_command = Eigen::Vector2d::Zero();  // the inner loop's
  Eigen::Vector2d force = Eigen::Vector2d::Zero();          // F1, F2 along the cylinders [N]
  Eigen::Vector2d supply_power = Eigen::Vector2d::Zero();   // from the pump, less to tank [W]
  Eigen::Vector2d relief_flow = Eigen::Vector2d::Zero();    // both chambers' [m³/s]
};

struct Sample {
  double t = 0;
  Vector6 x1 = Vector6::Zero();  // θ1 θ2 q11 q12 q21 q22
  Vector6 x2 = Vector6::Zero();  // their rates
  Vector6 Q = Vector6::Zero();   // the controller's generalized forces as the plant receives them
  Eigen::Vector2d Q_cmd = Eigen::Vector2d::Zero();       // Q1, Q2 as commanded, before the drives
  Vector6 Q_disturbance = Vector6::Zero();               // generalized forces of the wind
  Eigen::Vector2d wind_force = Eigen::Vector2d::Zero();  // the wind's force on the basket [N]
  double load = 0;                                       // the plant's load at t [kg]
  std::uint8_t limits = 0;      // kSaturated1 | kSaturated2 | kRateLimited1 | kRateLimited2
  Vector6 r = Vector6::Zero();  // reference
  Eigen::Vector2d platform = Eigen::Vector2d::Zero();  // work platform (x, y), with bending [m]
  // The platform's displacement from the rigid kinematics of θ1, θ2, and each boom's tip
  // deflection w_j(l_j) [m]: zero for pinned-pinned modes, which vanish at the boom ends.
  Eigen::Vector2d sway = Eigen::Vector2d::Zero();
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();
  // The platform's true velocity J(x1) ẋ1 and acceleration J ẍ1 + J̇ ẋ1, from the model's
  // accelerations at the sample [m/s, m/s²].
  Eigen::Vector2d platform_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d platform_acceleration = Eigen::Vector2d::Zero();
  // The chassis's support reactions (rear, front) [N], upward, and its stability margin (the
  // smaller over the total weight): zero without [vehicle.chassis].
  Eigen::Vector2d supports = Eigen::Vector2d::Zero();
  double stability_margin = 0;
  Eigen::Vector2d platform_ref = Eigen::Vector2d::Zero();  // platform position of the reference
  double energy = 0;                                       // plant's kinetic + potential energy [J]
  double lyapunov = 0;                                     // V2 = ½ z1ᵀz1 + ½ z2ᵀz2
  HydraulicSample hydraulic;                               // zeros without cylinders
};

// A cylinder's hydraulic mode at the initial pose (sim/hydraulics.h HydraulicMode).
struct HydraulicModeAtStart {
  double stiffness = 0;   // [N/m]
  double mass = 0;        // [kg]
  double omega = 0;       // [rad/s]
  double force_gain = 0;  // the inner loop's gain in use [1/N]
};

// Sample::limits: which drive limit binds at the sample.
inline constexpr std::uint8_t kSaturated[2] = {1, 2};
inline constexpr std::uint8_t kRateLimited[2] = {4, 8};

// What the controller saw at one of its samples (sampled control), or at an output sample
// (continuous control with a root-tangent encoder).
struct MeasuredSample {
  double t = 0;
  Vector6 x1 = Vector6::Zero();
  Vector6 x2 = Vector6::Zero();
};

// A payload step as it happened: the energy of the plant just before and after (the added or
// removed mass's kinetic and potential energy).
struct PayloadChange {
  double t = 0;
  double load_before = 0, load_after = 0;
  double energy_before = 0, energy_after = 0;
};

struct SolverStatistics {
  long steps = 0;
  long rhs_evals = 0;  // by the integrator itself
  long jacobian_evals = 0;
  long jacobian_rhs_evals = 0;  // spent on difference-quotient Jacobians
  long linear_setups = 0;
  long error_test_fails = 0;
  long nonlinear_iters = 0;
  long nonlinear_conv_fails = 0;
  double last_step = 0;
  long restarts = 0;          // at the reference's breakpoints, controller ticks and other events
  long controller_ticks = 0;  // samples of a sampled controller, t = 0 included
  // The largest |Q1|, |Q2| the plant received at any evaluation of the right-hand side.
  double peak_applied[2] = {0, 0};
  double wall_seconds = 0;
};

// One internal integrator step: where it ended, its size and the method order used.
struct StepRecord {
  double t;
  double h;
  int order;
};

// The method a run was integrated with: the job's, or what `auto` chose for it, and why.
struct MethodUsed {
  IntegrationMethod method = IntegrationMethod::bdf;
  ErkTable erk_table = ErkTable::fehlberg_13_7_8;  // erk only
  int max_order = 5;                               // bdf and adams: the highest order allowed
  std::string reason;  // auto: the rule's figures and its verdict; otherwise "named by the job"

  bool operator==(const MethodUsed&) const = default;
};

// One limit crossed: when first, how far at worst, for how long in all.
struct EnvelopeViolation {
  std::string key;     // the job key of the limit: "envelope.ground", "vehicle.theta1_range", ...
  std::string what;    // "lowest point", "platform speed", "theta1", "joint 2 (theta2 - theta1)"
  std::string unit;    // "m", "m/s", "m/s^2", "rad"
  double limit = 0;    // the bound crossed (the range's end for a range)
  bool below = false;  // true: the value went below `limit` (ground, a range's low end)
  double first_time = 0;
  std::string first_where;  // where it first happened: "boom 2 at 3.12 m from its root"
  double worst_value = 0, worst_time = 0;
  double time_outside = 0;  // [s], counted at the sample interval
};

// The lowest point of the bent booms and the platform at a state: its height and where it is.
struct LowestPoint {
  double y = 0;
  int boom = 0;  // 1 or 2
  double s = 0;  // [m] from that boom's root (l2 on boom 2: the platform)
};

struct EnvelopeOutcome {
  std::vector<EnvelopeViolation> violations;  // in the order they were first crossed
  bool stopped = false;                       // on_violation = "stop" ended the run at `stopped_at`
  double stopped_at = 0;
  // The lowest point over the samples checked (what envelope.ground is checked against), and when.
  LowestPoint lowest;
  double lowest_t = 0;
};

struct Trajectory {
  VehicleParameters vehicle;  // the plant the samples belong to
  std::vector<Sample> samples;
  std::vector<StepRecord> steps;
  std::vector<MeasuredSample> measured;  // empty unless the job sets [sensors]
  std::vector<PayloadChange> payload_changes;
  std::vector<Eigen::Vector2d> waypoints;  // a platform path's, to be marked in pictures
  SolverStatistics stats;
  MethodUsed method;
  EnvelopeOutcome envelope;  // the limits crossed; stopped: the run ended at the first
  bool hydraulic = false;    // the joints are driven by cylinders: Sample::hydraulic is set
  HydraulicModeAtStart hydraulic_modes[2];
  std::array<Cylinder, 2> cylinders;  // their pivots, bores and strokes (hydraulic only)
};

}  // namespace boomsim::sim
