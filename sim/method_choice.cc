// The rule behind `method = "auto"`: a cost estimate of BDF and of the explicit Runge-Kutta
// method from the closed loop's linearisation at t = 0, each with the constants measured on the
// benchmark jobs (docs/INTEGRATORS.md), and the cheaper one wins.
#include "sim/method_choice.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include <Eigen/Eigenvalues>

#include "sim/linearize.h"

namespace boomsim::sim {
namespace {

// Measured with tests/bench/simulate_bench on the joints-only job (its four modes ring through
// the run: 14,260 periods in 20 s), the same job with 5 % modal damping (the modes die within
// 0.7 s: the explicit step is held by stability), and the paper job (no ringing).
struct ErkCost {
  double steps_per_period;  // accepted steps per period of a ringing mode, at the job's tolerance
  double stability;         // h |λ_max| the step settles at when stability holds it
  double us_per_step;       // wall time of a step
  int stages;               // right-hand sides a step (and a sample) of the table costs
};
ErkCost erk_cost(ErkTable table) {
  switch (table) {
    case ErkTable::dormand_prince_7_4_5:
      return {25.1, 2.09, 0.80, 7};
    case ErkTable::verner_8_5_6:
      return {15.8, 2.72, 1.03, 8};
    case ErkTable::fehlberg_13_7_8:
      return {5.1, 3.73, 1.65, 13};
  }
  return {5.1, 3.73, 1.65, 13};
}
constexpr double kBdfStepsPerPeriod = 34;  // 482,339 steps for 14,260 periods
constexpr double kBdfBaseSteps = 400;      // the paper job: 365 steps
constexpr double kBdfUsPerStep = 2.1;
constexpr double kErkBaseSteps = 130;         // the paper job with Fehlberg: 128 steps
constexpr double kUsPerRightHandSide = 0.13;  // each sample costs stages − 1 of them

}  // namespace

LoopSpectrum loop_spectrum(const Scenario& scenario, const ClosedLoop& loop) {
  ClosedLoop probe = loop;  // rate() may record an error; the caller's loop stays clean
  // The initial state: x1, x2 and, with cylinders, the pressures holding the pose and the spools.
  const State y = probe.initial_state();
  State ydot(y.size());
  LoopSpectrum out;
  if (!probe.rate(0.0, y.data(), ydot.data())) return out;
  // The loop's Jacobian by central differences (sim/linearize.h, with its accuracy): the
  // solver's forward ones (√ε / w_j, w_j up to 1/atol) are far too small for a spectrum. That
  // matters here: the paper loop's eigenvalue is six-fold, and a multiple eigenvalue can move
  // with the square root of an error in J.
  const std::optional<Eigen::MatrixXd> jacobian = loop_jacobian(probe, 0.0, y);
  if (!jacobian) return out;
  out.eigenvalues = poles(*jacobian);
  if (out.eigenvalues.empty()) return out;
  const double T = scenario.solver.duration;
  const double decades = std::log(1.0 / scenario.solver.rtol);
  for (const std::complex<double> l : out.eigenvalues) {
    const double size = std::abs(l);
    const double zeta = size > 0 ? -l.real() / size : 1.0;
    if (size > out.fastest) {
      out.fastest = size;
      out.fastest_damping = zeta;
    }
    if (zeta < kLightDamping && l.imag() > 0) {
      // It rings until it has decayed by rtol (or through the run, if it does not decay).
      const double decay = -l.real();
      const double rings = decay > decades / T ? decades / decay : T;
      out.ringing_periods += l.imag() / (2 * std::numbers::pi) * rings;
    }
  }
  out.valid = true;
  return out;
}

MethodUsed resolve_method(const Scenario& scenario, const ClosedLoop& loop) {
  const SolverSettings& cfg = scenario.solver;
  MethodUsed m;
  m.erk_table = cfg.erk_table;
  const auto highest = [&](IntegrationMethod method) {
    return cfg.max_order > 0 ? cfg.max_order : (method == IntegrationMethod::adams ? 12 : 5);
  };
  if (cfg.method != IntegrationMethod::automatic) {
    m.method = cfg.method;
    m.max_order = highest(cfg.method);
    m.reason = "named by the job";
    return m;
  }
  if (scenario.sampled()) {
    m.method = IntegrationMethod::erk;
    m.max_order = highest(IntegrationMethod::bdf);
    m.reason =
        "erk: a sampled controller restarts the integration at every tick, which a one-step "
        "method does at no cost (a multistep method starts again at order 1 each time)";
    return m;
  }
  if (scenario.actuators.hydraulic_drive()) {
    m.method = IntegrationMethod::bdf;
    m.max_order = highest(m.method);
    m.reason =
        "bdf: hydraulic drives (the oil columns, orifices, relief and end stops are stiff: an "
        "explicit method's step would be bound by the fastest of them)";
    return m;
  }
  const LoopSpectrum s = loop_spectrum(scenario, loop);
  if (!s.valid) {
    m.method = IntegrationMethod::bdf;
    m.max_order = highest(m.method);
    m.reason = "bdf: the loop could not be linearised at t = 0 (a non-finite Jacobian)";
    return m;
  }
  const ErkCost erk = erk_cost(cfg.erk_table);
  const double T = cfg.duration;
  const double bdf_ms =
      kBdfUsPerStep * (kBdfStepsPerPeriod * s.ringing_periods + kBdfBaseSteps) / 1e3;
  const double erk_steps = std::max(
      {erk.steps_per_period * s.ringing_periods, s.fastest * T / erk.stability, kErkBaseSteps});
  const double samples = static_cast<double>(sample_count(cfg));
  const double erk_ms =
      (erk.us_per_step * erk_steps + samples * (erk.stages - 1) * kUsPerRightHandSide) / 1e3;
  m.method = erk_ms < bdf_ms ? IntegrationMethod::erk : IntegrationMethod::bdf;
  m.max_order = highest(IntegrationMethod::bdf);
  char text[400];
  std::snprintf(text, sizeof text,
                "%s: estimated %.3g ms with erk (%s) against %.3g ms with bdf; the linearised loop "
                "at t = 0 has its fastest eigenvalue at %.4g 1/s (damping ratio %.3g) and its "
                "lightly damped modes (damping ratio below %.2g) ring for %.4g periods",
                to_string(m.method), erk_ms, to_string(cfg.erk_table), bdf_ms, s.fastest,
                s.fastest_damping, kLightDamping, s.ringing_periods);
  m.reason = text;
  return m;
}

}  // namespace boomsim::sim
