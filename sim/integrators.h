// The closed loop's right-hand side and the integrators that step it (CVODE BDF and Adams,
// ARKODE explicit Runge-Kutta), behind one stepping interface, so that simulate() samples every
// method the same way: through its dense output, never by stepping to the sample times.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Dense>
#include <tl/expected.hpp>

#include "sim/actuators.h"
#include "sim/controller.h"
#include "sim/hydraulics.h"
#include "sim/model.h"
#include "sim/simulate.h"

namespace boomsim::sim {

using Vector12 = Eigen::Matrix<double, 12, 1>;
using Matrix12 = Eigen::Matrix<double, 12, 12>;
// The integrated state: x1, x2 and, with hydraulic drives, the chamber pressures and spools
// (sim/hydraulics.h), on the stack whatever its size.
inline constexpr int kMaxStates = 12 + kHydraulicStates;
using State = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates, 1>;

// What the hydraulics do at one state (ClosedLoop::hydraulics).
struct HydraulicsNow {
  HydraulicState state;
  HydraulicForces forces;
  Eigen::Vector2d spool_command = Eigen::Vector2d::Zero();
  Eigen::Vector2d joint_command = Eigen::Vector2d::Zero();  // the law's U1, U2
};

// y = [x1; x2], ẏ = [x2; a(t, x1, x2)] with a the plant's accelerations under the controller's
// forces as the drives deliver them, and the wind's. With hydraulic drives y continues with
// p1A, p1B, p2A, p2B and the spools u1, u2: the cylinders' forces are the plant's Q.
struct ClosedLoop {
  const Scenario* scenario;
  std::vector<BoomModel> plants;  // [0] the vehicle, then its load after each payload step
  std::size_t plant_index = 0;
  Controller controller;
  // A sampled controller: the command in force (the last one past its delay), and the drives
  // following its Q1, Q2 (Q3..Q6 have no drive: the command itself).
  Vector6 command = Vector6::Zero();
  std::array<Drive, 2> drives;
  std::string rhs_error;  // why the right-hand side refused, where it did (a plug-in's fault)
  mutable std::array<double, 2> peak_applied = {0, 0};
  // Hydraulic drives under a sampled controller: the inner loop's spool commands, held.
  Eigen::Vector2d spool_command = Eigen::Vector2d::Zero();

  explicit ClosedLoop(const Scenario& s);
  const BoomModel& plant() const { return plants[plant_index]; }
  bool hydraulic() const { return scenario->actuators.hydraulic_drive(); }
  // The size of the integrated state: 12, or 18 with hydraulic drives.
  int size() const { return hydraulic() ? 12 + kHydraulicStates : 12; }
  // The state at t = 0: the scenario's x1, x2 and, with cylinders, the pressures that hold the
  // initial pose at rest with the spools at their first command.
  State initial_state();
  // The cylinders at t with state y (hydraulic drives only).
  HydraulicsNow hydraulics(double t, const double* y) const;
  // The same with the law reading `ref` (null: the scenario's at t) and, where `command` is
  // given, the inner loop fed its U1, U2 in place of the law's (sim::linearize's plant).
  HydraulicsNow hydraulics(double t, const double* y, const ReferenceSample* ref,
                           const Vector6* command) const;
  // A sampled controller's inner loop at t: the spool commands from the command in force.
  void update_spools(double t, const State& y);
  // The law's command from what it sees of the state (continuous control: the chord angles or
  // the root tangents, never noise: a sampled controller measures through Sensors).
  Vector6 commanded(const Vector6& x1, const Vector6& x2, const ReferenceSample& ref,
                    double t = 0) const;
  // The controller's generalized forces as the plant receives them at t.
  Vector6 applied(double t, const Vector6& x1, const Vector6& x2, const ReferenceSample& ref) const;
  // What a continuous law's command (U1, U2 or Q1..Q6) becomes at the plant: saturated, then
  // through the torque map.
  Vector6 delivered(const Vector6& x1, const Vector6& command) const;
  // Sample::limits at t for the command in force.
  std::uint8_t limits(double t, const Eigen::Vector2d& command) const;
  Vector6 acceleration(double t, const Vector6& x1, const Vector6& x2,
                       const ReferenceSample& ref) const;
  // The plant's accelerations under the generalized forces Q (and the wind's).
  Vector6 plant_acceleration(double t, const Vector6& x1, const Vector6& x2, Vector6 Q) const;
  // A sampled controller's new command: the drives start from where they are towards it.
  void apply(double t, const Vector6& new_command);
  // False, with rhs_error saying why, where the rate is not finite.
  bool rate(double t, const double* y, double* ydot) { return rate(t, y, nullptr, nullptr, ydot); }
  // The rate with the law reading `ref` in place of the scenario's reference at t and, where
  // `command` is given, the drives fed it in place of the law's command (the plant's inputs):
  // what sim::linearize differences. Null pointers: as the run integrates.
  bool rate(double t, const double* y, const ReferenceSample* ref, const Vector6* command,
            double* ydot);
  // ∂ẏ/∂y: the top half exactly [0 I], the bottom by forward differences with increments
  // max(√ε |y_j|, √ε / w_j) (CVODE's own rule; w the error weights).
  Matrix12 jacobian(double t, const Vector12& y, const Vector12& ydot, const Vector12& w) const;

 private:
  // The torque map of joints-only commands (pins: motor torques τ1 = U1 + U2, τ2 = U2).
  Vector6 to_pins(const Vector6& x1, Vector6 Q) const;
};

struct StepTaken {
  double t = 0;
  double h = 0;
  int order = 0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // One internal step towards the stop time (the run's end or the next breakpoint), never past
  // it.
  virtual tl::expected<StepTaken, std::string> step() = 0;
  // At the stop time just reached: go on towards `next_stop` as from a new initial state, with
  // nothing carried across (a multistep method starts again at order 1; an explicit one-step
  // method only keeps its step size). The state goes on as it is, or as `replaced` where an
  // event changed it (a payload step's change of the modes' basis).
  virtual tl::expected<void, std::string> restart(double next_stop, const State* replaced) = 0;
  // The state at t within the last step, from the method's own interpolant.
  virtual tl::expected<void, std::string> dense(double t, State& y) = 0;
  virtual void statistics(SolverStatistics& st) const = 0;
};

// `method` is resolved (never automatic); the first stop time is `first_stop`. `loop` must
// outlive the integrator.
tl::expected<std::unique_ptr<Integrator>, std::string> make_integrator(
    const MethodUsed& method, const SolverSettings& settings, ClosedLoop& loop, const State& y0,
    double first_stop);

}  // namespace boomsim::sim
