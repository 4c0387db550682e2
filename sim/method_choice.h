// What `[simulation] method = "auto"` picks, and why: a cost estimate from the closed loop's
// linearisation at t = 0 (docs/INTEGRATORS.md gives the measurements behind it).
#pragma once

#include <complex>
#include <vector>

#include "sim/integrators.h"

namespace boomsim::sim {

// The eigenvalues of ∂ẏ/∂y at the initial state, and the figures the rule reads off them.
struct LoopSpectrum {
  std::vector<std::complex<double>> eigenvalues;
  double fastest = 0;          // max |λ| [1/s]
  double fastest_damping = 1;  // ζ = −Re λ / |λ| of that eigenvalue
  // Periods the lightly damped modes ring for before they decay by rtol (or the run ends).
  double ringing_periods = 0;
  bool valid = false;  // false: the loop could not be linearised (a non-finite Jacobian)
};

// Below this damping ratio an eigenvalue's motion rings for many periods: every method has to
// resolve it, and an explicit method does so at the least cost.
inline constexpr double kLightDamping = 0.2;

LoopSpectrum loop_spectrum(const Scenario& scenario, const ClosedLoop& loop);

// The job's method as given, or (for automatic) the rule's pick with its figures in `reason`.
MethodUsed resolve_method(const Scenario& scenario, const ClosedLoop& loop);

}  // namespace boomsim::sim
