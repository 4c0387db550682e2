// The controllers: the backstepping law (6) of the paper, computed with the controller's own model
// of the vehicle, and two baselines engineers use today, joint PD (with gravity compensation and
// an optional integral) and computed torque on the rigid two-link model.
#pragma once

#include <memory>
#include <string>
#include <variant>

#include "sim/enum_names.h"
#include "sim/model.h"
#include "sim/parameters.h"
#include "sim/plugin_law.h"
#include "sim/reference.h"

namespace boomsim::sim {

using boomsim::to_string;

enum class ControllerKind { backstepping, pd, computed_torque, none, plugin };
// Which generalized forces reach the plant: all six (the paper) or the joint torques Q1, Q2 only.
enum class Actuation { full, joints };
// How joints-only commands U1, U2 (meant for θ1, θ2) reach the plant: as motor torques at the
// pins, τ2 = U2 between boom 1's tip and boom 2's root, τ1 = U1 + U2 between the turntable and
// boom 1's root, which by virtual work also drive the modes (pin_forces); or on the chord angles
// alone (Q = [U1, U2, 0, 0, 0, 0]: boomsim's earlier map, where no pin is; not physical).
enum class TorqueMap { pins, chord };

// The law as it runs: continuously, or evaluated every `period` and applied `delay` after its
// sample, held in between (zero-order hold).
struct ContinuousTiming {
  bool operator==(const ContinuousTiming&) const = default;
};
struct SampledTiming {
  double period;     // [s], > 0
  double delay = 0;  // [s]
  bool operator==(const SampledTiming&) const = default;
};
using ControllerTiming = std::variant<ContinuousTiming, SampledTiming>;

struct ControllerSettings {
  ControllerKind kind = ControllerKind::backstepping;
  double c1 = 20.0;
  double c2 = 20.0;
  // pd: N m/rad, N m s/rad, N m/(rad s); computed-torque: 1/s², 1/s (the error dynamics
  // ë + kd ė + kp e = 0). Defaults: pd_gains() / computed_torque_gains().
  std::array<double, 2> kp = {0, 0};
  std::array<double, 2> kd = {0, 0};
  std::array<double, 2> ki = {0, 0};              // pd, sampled controllers only
  std::array<double, 2> integral_limit = {0, 0};  // |ki ∫e| at most this [N m]; 0: none
  bool gravity_compensation = true;               // pd
  Actuation actuation = Actuation::full;
  TorqueMap torque_map = TorqueMap::chord;  // joints only; a job's default is pins (compile)
  ControllerTiming timing;                  // continuous unless sampled
  VehicleParameters
      model;              // the controller's model; the plant's values unless a job says otherwise
  PluginSettings plugin;  // kind plugin: the library, its parameters and step timeout

  bool operator==(const ControllerSettings&) const = default;
};

// Backstepping errors z1 = x1 − r, z2 = x2 − α1 − ṙ with α1 = −c1 z1.
struct TrackingErrors {
  Vector6 z1;
  Vector6 z2;
};
TrackingErrors tracking_errors(double c1, const Vector6& x1, const Vector6& x2,
                               const ReferenceSample& ref);

// V2 = ½ z1ᵀz1 + ½ z2ᵀz2.
double lyapunov_function(double c1, const Vector6& x1, const Vector6& x2,
                         const ReferenceSample& ref);

// The rigid two-link model of the controller's vehicle (the booms straight, loads at the tip):
// M(θ) θ̈ + c(θ, θ̇) + g(θ) = τ, the model of the baselines.
struct RigidTwoLink {
  explicit RigidTwoLink(const VehicleParameters& p);
  Eigen::Matrix2d mass(const Eigen::Vector2d& theta) const;
  Eigen::Vector2d coriolis(const Eigen::Vector2d& theta, const Eigen::Vector2d& rate) const;
  Eigen::Vector2d gravity(const Eigen::Vector2d& theta) const;

  double G11, G22, a, gravity1, gravity2;
};

// The baselines' default gains for a vehicle, so that each is a fair match for backstepping at
// c1 = c2 = 20: the rigid error dynamics ë + 40 ė + 401 e = 0 (the same ω and ζ as law (6)'s
// error dynamics). Computed torque gets them directly; PD scales them by the diagonal of the
// rigid mass matrix at pose `theta` (the inertia each joint sees).
void computed_torque_gains(ControllerSettings& c);
void pd_gains(ControllerSettings& c, const VehicleParameters& p, const Eigen::Vector2d& theta);

// The law the settings name, computed with the controller's own model (kind "none" applies
// nothing). The PD integral is a discrete integrator of a sampled controller: `tick` advances it.
// A plug-in law has its own state in the plug-in, made anew for each copy of the controller.
class Controller {
 public:
  explicit Controller(const ControllerSettings& settings);
  Controller(const Controller& other);
  Controller& operator=(const Controller& other);
  ~Controller();

  const ControllerSettings& settings() const { return settings_; }
  // The generalized forces the law commands (zeros where the actuation has no actuator) at t.
  // A plug-in that fails gives NaN, and fault() says why.
  Vector6 forces(const Vector6& x1, const Vector6& x2, const ReferenceSample& ref,
                 double t = 0) const;
  // Why a plug-in law failed (its create, or a step), for good; empty for the built-in laws.
  std::string fault() const;
  // A sampled PD controller's integral over one period: ∫e += period · e, clamped so that
  // |ki ∫e| stays within integral_limit (anti-windup).
  void integrate(double period, const Vector6& x1, const ReferenceSample& ref);

 private:
  ControllerSettings settings_;
  BoomModel model_;
  RigidTwoLink rigid_;
  Eigen::Vector2d integral_ = Eigen::Vector2d::Zero();
  std::unique_ptr<PluginInstance> plugin_;
  std::string plugin_fault_;  // its create's refusal
  mutable long evaluations_ = 0;
};

}  // namespace boomsim::sim

namespace boomsim {

template <>
struct EnumNames<sim::ControllerKind> {
  static constexpr std::array<std::pair<sim::ControllerKind, const char*>, 5> names = {{
      {sim::ControllerKind::backstepping, "backstepping"},
      {sim::ControllerKind::pd, "pd"},
      {sim::ControllerKind::computed_torque, "computed-torque"},
      {sim::ControllerKind::none, "none"},
      {sim::ControllerKind::plugin, "plugin"},
  }};
};

template <>
struct EnumNames<sim::Actuation> {
  static constexpr std::array<std::pair<sim::Actuation, const char*>, 2> names = {{
      {sim::Actuation::full, "full"},
      {sim::Actuation::joints, "joints"},
  }};
};

template <>
struct EnumNames<sim::TorqueMap> {
  static constexpr std::array<std::pair<sim::TorqueMap, const char*>, 2> names = {{
      {sim::TorqueMap::pins, "pins"},
      {sim::TorqueMap::chord, "chord"},
  }};
};

}  // namespace boomsim
