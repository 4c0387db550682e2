// The plant and the closed loop linearised at one time of a run (`boomsim linearize`, and the
// loop's spectrum `method = "auto"` reads): state-space models with named signals, their poles
// and modes, and their frequency response (docs/LINEAR.md).
#pragma once

#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <tl/expected.hpp>

#include "sim/integrators.h"
#include "sim/simulate.h"

namespace boomsim::sim {

// ∂f/∂v at v by central differences: column j is (f(v + h_j e_j) − f(v − h_j e_j)) / (2 h_j)
// with h_j = ε^⅓ max(|v_j|, scale_j) (ε the double's epsilon, ε^⅓ ≈ 6.1e-6), the step that
// balances the scheme's truncation error (h² f‴ / 6) against rounding in f (ε |f| / h): an entry
// is then good to about ε^⅔ ≈ 4e-11 of the rates' size, where f is smooth (at a kink, a
// saturation's edge, it is the mean of the two one-sided slopes). `f` writes `rows` values and
// returns false where it cannot be evaluated (then so does this: nullopt).
inline constexpr const char* kDifferenceScheme =
    "central differences of the loop's own right-hand side, step eps^(1/3) max(|v|, 1) in each "
    "state, command and reference component (SI units; for a chamber pressure max(|p|, 1e5 Pa)): "
    "each entry to about eps^(2/3) = 4e-11 of the rates' size where the equations are smooth";
using Differentiable = std::function<bool(const Eigen::VectorXd& v, Eigen::VectorXd& f)>;
std::optional<Eigen::MatrixXd> central_jacobian(const Differentiable& f, const Eigen::VectorXd& v,
                                                const Eigen::VectorXd& scale, int rows);

// The closed loop's ∂ẏ/∂y at (t, y), y of loop.size() (12, or 18 with cylinders), by
// central_jacobian with state_scales; nullopt where the loop cannot be evaluated or the result
// is not finite. `loop` is copied: the caller's stays clean of the probes' errors and peaks.
std::optional<Eigen::MatrixXd> loop_jacobian(const ClosedLoop& loop, double t,
                                             const Eigen::VectorXd& y);

// The floors of the difference steps in each state: 1 for the booms' (rad, m and their rates)
// and the spools', kPressureScale for the chamber pressures.
inline constexpr double kPressureScale = 1e5;  // [Pa], 1 bar: a step of at least 0.6 Pa
Eigen::VectorXd state_scales(int size);

// A named signal with its SI unit.
struct Signal {
  std::string name;
  std::string unit;
};

// ẋ = A x + B u, y = C x + D u (deviations from the operating point).
struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  std::vector<Signal> states, inputs, outputs;
};

// One eigenvalue of A (of a complex pair, the one with Im λ > 0) as a mode.
struct Mode {
  std::complex<double> pole;
  double natural_hz = 0;  // |λ| / 2π
  double damped_hz = 0;   // Im λ / 2π
  double damping = 1;     // ζ = −Re λ / |λ| (1 for λ = 0)
};
Mode mode_of(std::complex<double> pole);
// A's eigenvalues, of A balanced (balanced), sorted by |λ|, then Im; none where A is not finite.
std::vector<std::complex<double>> poles(const Eigen::MatrixXd& A);
// D⁻¹ A D with D diagonal (powers of 2) making each state's row and column alike in size.
Eigen::MatrixXd balanced(Eigen::MatrixXd A);
std::vector<Mode> modes(const Eigen::MatrixXd& A);

// H(i 2π f) = C (i 2π f I − A)⁻¹ B + D at each frequency [Hz]: [frequency](output, input).
std::vector<Eigen::MatrixXcd> frequency_response(const StateSpace& system,
                                                 const std::vector<double>& hz);

// The outputs' values at x1, in the order the models name them: θ1, θ2, the platform's x, y
// (platform_position) and, with clamped-free modes, its sway (from the rigid position) and the
// booms' tip deflections w1(l1), w2(l2): as a trajectory's samples give them.
Eigen::VectorXd output_values(const VehicleParameters& p, const Vector6& x1);

// Where the run is linearised: its time, state, the plant's inputs there and the reference.
struct OperatingPoint {
  double t = 0;
  Eigen::VectorXd y;      // the loop's state: 12, or 18 with hydraulic drives
  Eigen::VectorXd input;  // the plant's inputs (the law's commands at y)
  ReferenceSample reference;
};

struct Linearization {
  OperatingPoint at;
  // From the joint commands (U1, U2; Q1..Q6 with full actuation) to θ1, θ2, the platform's
  // x and y (and, with clamped-free modes, its sway and the booms' tip deflections). With
  // hydraulic drives the plant is the booms with the cylinders, valves and the inner force loop,
  // from the U1, U2 the inner loop is given (its reference feed-forward held at the point).
  StateSpace plant;
  // From the reference's components that enter the law (r_j, with ṙ_j = s r_j and
  // r̈_j = s² r_j) to the same outputs. Its state is ξ = y − E1 r − E2 ṙ (docs/LINEAR.md),
  // whose A is the loop's Jacobian.
  StateSpace loop;
  Eigen::MatrixXd loop_E1, loop_E2;  // states × inputs: ξ = y − E1 r − E2 ṙ
  std::vector<int> loop_reference;   // the loop's inputs: r's components (kTheta1, …)
  std::vector<std::string> notes;    // what was linearised where it is not the job as it runs
};

// The job's run linearised at t (0 ≤ t ≤ its duration): the run is simulated to t for the state
// there (none for t = 0). A sampled controller is linearised as its continuous-time equivalent
// (the law acting continuously, no hold, no delay, no drive lag or slew, no sensor noise, the PD
// integral left out);
// `notes` says so. A solver failure on the way comes back as its error.
tl::expected<Linearization, SimulationError> linearize(const Scenario& scenario, double t);

}  // namespace boomsim::sim
