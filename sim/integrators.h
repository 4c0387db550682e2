// The closed loop's right-hand side and the integrators that step it (CVODE BDF and Adams,
// ARKODE explicit Runge-Kutta), behind one stepping interface, so that simulate() samples every
// method the same way: through its dense output, never by stepping to the sample times.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Dense>
#include <tl/expected.hpp>

#include "sim/controller.h"
#include "sim/model.h"
#include "sim/simulate.h"

namespace boomsim::sim {

using Vector12 = Eigen::Matrix<double, 12, 1>;
using Matrix12 = Eigen::Matrix<double, 12, 12>;

// y = [x1; x2], ẏ = [x2; a(t, x1, x2)] with a the plant's accelerations under the controller.
struct ClosedLoop {
  const Scenario* scenario;
  BoomModel plant;
  BacksteppingController controller;
  std::string rhs_error;  // why the right-hand side refused, where it did

  explicit ClosedLoop(const Scenario& s);
  Vector6 acceleration(const Vector6& x1, const Vector6& x2, const ReferenceSample& ref) const;
  // False, with rhs_error saying why, where the rate is not finite.
  bool rate(double t, const double* y, double* ydot);
  // ∂ẏ/∂y: the top half exactly [0 I], the bottom by forward differences with increments
  // max(√ε |y_j|, √ε / w_j) (CVODE's own rule; w the error weights).
  Matrix12 jacobian(double t, const Vector12& y, const Vector12& ydot, const Vector12& w) const;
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
  // method only keeps its step size).
  virtual tl::expected<void, std::string> restart(double next_stop) = 0;
  // The state at t within the last step, from the method's own interpolant.
  virtual tl::expected<void, std::string> dense(double t, Vector12& y) = 0;
  virtual void statistics(SolverStatistics& st) const = 0;
};

// `method` is resolved (never automatic); the first stop time is `first_stop`. `loop` must
// outlive the integrator.
tl::expected<std::unique_ptr<Integrator>, std::string> make_integrator(
    const MethodUsed& method, const SolverSettings& settings, ClosedLoop& loop, const Vector12& y0,
    double first_stop);

}  // namespace boomsim::sim
