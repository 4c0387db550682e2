// The plant and the closed loop linearised by central differences of the loop's own right-hand
// side (sim/integrators.h ClosedLoop): the equations the run integrates, never a second copy.
#include "sim/linearize.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include <Eigen/Eigenvalues>

namespace boomsim::sim {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Below these sizes (states and reference: rad, m and their rates; commands: N m, N) a step is
// ε^⅓ times the size, above them ε^⅓ times the value. A smaller one would cost accuracy:
// rounding in the accelerations (the law's forces are ~1e5 N m) over a step of 6e-9 is 1e-4 of
// an entry of ∂ẋ2/∂x2, and the paper loop's pole pair −20 ± 1i moves by 400 times the relative
// error of its product (λ² + 40 λ + 401): its imaginary part is the root of −1 = 400 − 401.
constexpr double kStateScale = 1.0;
constexpr double kInputScale = 1.0;

constexpr std::array<const char*, 6> kCoordinates = {"theta1", "theta2", "q11",
                                                     "q12",    "q21",    "q22"};
constexpr std::array<const char*, 6> kCoordinateUnits = {"rad", "rad", "m", "m", "m", "m"};

// The loop's states: x1, x2 and, with hydraulic drives, the chamber pressures and spools (as
// trajectory.csv names them).
std::vector<Signal> state_signals(int size) {
  std::vector<Signal> out;
  for (int i = 0; i < 6; ++i) out.push_back({kCoordinates[i], kCoordinateUnits[i]});
  for (int i = 0; i < 6; ++i)
    out.push_back({std::string(kCoordinates[i]) + "_dot", std::string(kCoordinateUnits[i]) + "/s"});
  if (size > 12) {
    for (const char* name : {"p1A", "p1B", "p2A", "p2B"}) out.push_back({name, "Pa"});
    for (const char* name : {"u1", "u2"}) out.push_back({name, "1"});
  }
  return out;
}

bool moves_platform(const VehicleParameters& p) {
  return p.modes == ModeFamily::clamped_free;
}

std::vector<Signal> output_signals(const VehicleParameters& p) {
  std::vector<Signal> out = {
      {"theta1", "rad"}, {"theta2", "rad"}, {"platform_x", "m"}, {"platform_y", "m"}};
  if (moves_platform(p)) {
    for (const char* name : {"sway_x", "sway_y", "tip1", "tip2"}) out.push_back({name, "m"});
  }
  return out;
}

}  // namespace

VectorXd output_values(const VehicleParameters& p, const Vector6& x1) {
  const Eigen::Vector2d platform = platform_position(p, x1);
  VectorXd out(moves_platform(p) ? 8 : 4);
  out.head<4>() << x1[kTheta1], x1[kTheta2], platform.x(), platform.y();
  if (moves_platform(p)) {
    out.segment<2>(4) = platform - platform_position(p, x1[kTheta1], x1[kTheta2]);
    out[6] = boom_deflection(p, 1, x1, p.l1);
    out[7] = boom_deflection(p, 2, x1, p.l2);
  }
  return out;
}

namespace {

// C = ∂(outputs)/∂y: the outputs depend on x1 alone.
MatrixXd output_matrix(const VehicleParameters& p, const VectorXd& y) {
  const Differentiable g = [&](const VectorXd& x1, VectorXd& f) {
    f = output_values(p, x1);
    return f.allFinite();
  };
  const auto C1 = central_jacobian(g, y.head<6>(), VectorXd::Constant(6, kStateScale),
                                   static_cast<int>(output_signals(p).size()));
  MatrixXd C = MatrixXd::Zero(C1 ? C1->rows() : 0, y.size());
  if (C1) C.leftCols(6) = *C1;
  return C;
}

std::vector<Signal> command_signals(Actuation actuation) {
  if (actuation == Actuation::joints) return {{"U1", "N m"}, {"U2", "N m"}};
  return {{"Q1", "N m"}, {"Q2", "N m"}, {"Q3", "N"}, {"Q4", "N"}, {"Q5", "N"}, {"Q6", "N"}};
}

SimulationError not_linearisable(double t, const std::string& what) {
  return {"the loop cannot be linearised at t = " + std::to_string(t) + " s: " + what, t};
}

// ẏ = f(y, u) with u the commands held: A and B together, from [y; u]. With hydraulic drives u
// is what the inner force loop is given, with the reference (its feed-forward) held at the point.
tl::expected<StateSpace, SimulationError> plant_model(const ClosedLoop& loop,
                                                      const OperatingPoint& at) {
  const int inputs = static_cast<int>(at.input.size());
  const int n = static_cast<int>(at.y.size());
  ClosedLoop probe = loop;
  const Differentiable f = [&](const VectorXd& v, VectorXd& rate) {
    Vector6 command = Vector6::Zero();
    command.head(inputs) = v.tail(inputs);
    const VectorXd y = v.head(n);
    rate.resize(n);
    return probe.rate(at.t, y.data(), &at.reference, &command, rate.data());
  };
  VectorXd v(n + inputs), scale(n + inputs);
  v << at.y, at.input;
  scale << state_scales(n), VectorXd::Constant(inputs, kInputScale);
  const auto J = central_jacobian(f, v, scale, n);
  if (!J || !J->allFinite()) return tl::unexpected(not_linearisable(at.t, "the plant's rates"));
  StateSpace out;
  out.A = J->leftCols(n);
  out.B = J->rightCols(inputs);
  out.C = output_matrix(loop.scenario->vehicle, at.y);
  out.D = MatrixXd::Zero(out.C.rows(), inputs);
  out.states = state_signals(n);
  out.inputs = command_signals(loop.scenario->controller.actuation);
  out.outputs = output_signals(loop.scenario->vehicle);
  return out;
}

// The loop's ẏ = A y + B0 r + B1 ṙ + B2 r̈ (top rows of B1, B2 zero: ẋ1 = x2) as a proper model
// from r alone: with ξ = y − E1 r − E2 ṙ, E2 = B2 and E1 = B1 + A B2, ξ̇ = A ξ + (A E1 + B0) r and
// the outputs (which read x1 only, so C E2 = 0) C ξ + C E1 r. Exact for every smooth r(t): its
// transfer function is C (sI − A)⁻¹ (B0 + s B1 + s² B2).
struct LoopModel {
  StateSpace system;
  MatrixXd E1, E2;
  std::vector<int> used;  // r's components
};
tl::expected<LoopModel, SimulationError> loop_model(const ClosedLoop& loop,
                                                    const OperatingPoint& at, const MatrixXd& C) {
  const auto A = loop_jacobian(loop, at.t, at.y);
  if (!A) return tl::unexpected(not_linearisable(at.t, "the closed loop's rates"));
  const int n = static_cast<int>(at.y.size());
  ClosedLoop probe = loop;
  const Differentiable f = [&](const VectorXd& v, VectorXd& rate) {
    const ReferenceSample ref{v.head<6>(), v.segment<6>(6), v.tail<6>()};
    rate.resize(n);
    return probe.rate(at.t, at.y.data(), &ref, nullptr, rate.data());
  };
  VectorXd v(18);
  v << at.reference.r, at.reference.r_dot, at.reference.r_ddot;
  const auto J = central_jacobian(f, v, VectorXd::Constant(18, kStateScale), n);
  if (!J || !J->allFinite()) return tl::unexpected(not_linearisable(at.t, "the law's reference"));
  // The components of r the law reads: those whose r, ṙ or r̈ moves the rates at all.
  std::vector<int> used;
  for (int j = 0; j < 6; ++j) {
    const double size =
        std::max({J->col(j).cwiseAbs().maxCoeff(), J->col(6 + j).cwiseAbs().maxCoeff(),
                  J->col(12 + j).cwiseAbs().maxCoeff()});
    if (size > 0) used.push_back(j);
  }
  const int m = static_cast<int>(used.size());
  MatrixXd B0(n, m), B1(n, m), B2(n, m);
  LoopModel out;
  for (int k = 0; k < m; ++k) {
    B0.col(k) = J->col(used[k]);
    B1.col(k) = J->col(6 + used[k]);
    B2.col(k) = J->col(12 + used[k]);
    out.system.inputs.push_back(
        {"r_" + std::string(kCoordinates[used[k]]), kCoordinateUnits[used[k]]});
  }
  out.used = used;
  out.E2 = B2;
  out.E1 = B1 + *A * B2;
  out.system.A = *A;
  out.system.B = *A * out.E1 + B0;
  out.system.C = C;
  out.system.D = C * out.E1;
  out.system.states = state_signals(n);
  out.system.outputs = output_signals(loop.scenario->vehicle);
  return out;
}

// What the hydraulic models are, and where a spool sits at its centre (the valve's critical
// centre: each metering edge's flow turns at u = 0 with its own slope).
void hydraulic_notes(const VectorXd& y, std::vector<std::string>& notes) {
  notes.push_back(
      "hydraulic drives: the plant is the booms with the cylinders, the valves and the inner "
      "force loop, from the joint commands U1, U2 it is given (its feed-forward of the "
      "reference's piston speed held at the operating point)");
  const double step = std::cbrt(std::numeric_limits<double>::epsilon());
  for (int j = 0; j < 2; ++j) {
    const double u = y[12 + 4 + j];
    if (std::abs(u) >= step) continue;
    char text[300];
    std::snprintf(text, sizeof text,
                  "spool %d is at its centre (u%d = %.3g): the valve's flow turns there from one "
                  "metering edge to the other, and its slope is the mean of the two edges' (the "
                  "odd part of the response to a small input)",
                  j + 1, j + 1, u);
    notes.push_back(text);
  }
}

}  // namespace

std::optional<MatrixXd> central_jacobian(const Differentiable& f, const VectorXd& v,
                                         const VectorXd& scale, int rows) {
  const double step = std::cbrt(std::numeric_limits<double>::epsilon());
  MatrixXd J(rows, v.size());
  VectorXd f_up(rows), f_down(rows);
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    const double inc = step * std::max(std::abs(v[j]), scale[j]);
    VectorXd up = v, down = v;
    up[j] += inc;
    down[j] -= inc;
    if (!f(up, f_up) || !f(down, f_down)) return std::nullopt;
    // The increment as represented, not as asked for.
    J.col(j) = (f_up - f_down) / (up[j] - down[j]);
  }
  return J;
}

VectorXd state_scales(int size) {
  VectorXd out = VectorXd::Constant(size, kStateScale);
  if (size > 12) out.segment<4>(12).setConstant(kPressureScale);
  return out;
}

std::optional<MatrixXd> loop_jacobian(const ClosedLoop& loop, double t, const VectorXd& y) {
  if (y.size() != loop.size()) return std::nullopt;
  ClosedLoop probe = loop;
  const int n = loop.size();
  const Differentiable f = [&](const VectorXd& v, VectorXd& rate) {
    rate.resize(n);
    return probe.rate(t, v.data(), rate.data());
  };
  auto J = central_jacobian(f, y, state_scales(n), n);
  if (!J || !J->allFinite()) return std::nullopt;
  return J;
}

MatrixXd balanced(MatrixXd A) {
  // Parlett and Reinsch's balancing (LAPACK's dgebal without its permutations): D⁻¹ A D with D
  // diagonal powers of 2 (exact in floating point) that bring each state's row and column to
  // the same size. The eigenvalues are A's; the rounding in them is ε times the balanced norm:
  // a loop with chamber pressures (rates of 1e9 Pa/s per m/s beside rad/s per rad) has a norm
  // of 2e9 as it stands, and its neutral pressure modes come out at ±0.08 1/s; balanced, at
  // 1e-8.
  const Eigen::Index n = A.rows();
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = A.col(i).cwiseAbs().sum() - std::abs(A(i, i));
      const double r = A.row(i).cwiseAbs().sum() - std::abs(A(i, i));
      if (c == 0 || r == 0) continue;
      const double f = std::exp2(std::round(0.5 * std::log2(r / c)));
      if (f == 1 || c * f + r / f >= 0.95 * (c + r)) continue;
      A.col(i) *= f;
      A.row(i) /= f;
      changed = true;
    }
    if (!changed) break;
  }
  return A;
}

std::vector<std::complex<double>> poles(const MatrixXd& A) {
  std::vector<std::complex<double>> out;
  if (A.size() == 0 || !A.allFinite()) return out;
  const Eigen::EigenSolver<MatrixXd> eigen(balanced(A), /*computeEigenvectors=*/false);
  if (eigen.info() != Eigen::Success) return out;
  for (Eigen::Index i = 0; i < eigen.eigenvalues().size(); ++i)
    out.push_back(eigen.eigenvalues()[i]);
  std::sort(out.begin(), out.end(), [](std::complex<double> a, std::complex<double> b) {
    if (std::abs(a) != std::abs(b)) return std::abs(a) < std::abs(b);
    return a.imag() > b.imag();
  });
  return out;
}

Mode mode_of(std::complex<double> pole) {
  Mode m;
  m.pole = pole;
  m.natural_hz = std::abs(pole) / (2 * std::numbers::pi);
  m.damped_hz = pole.imag() / (2 * std::numbers::pi);
  m.damping = std::abs(pole) > 0 ? -pole.real() / std::abs(pole) : 1.0;
  return m;
}

std::vector<Mode> modes(const MatrixXd& A) {
  std::vector<Mode> out;
  for (const std::complex<double> l : poles(A)) {
    if (l.imag() >= 0) out.push_back(mode_of(l));  // of a pair, the half with Im λ > 0
  }
  return out;
}

std::vector<Eigen::MatrixXcd> frequency_response(const StateSpace& system,
                                                 const std::vector<double>& hz) {
  std::vector<Eigen::MatrixXcd> out;
  const Eigen::Index n = system.A.rows();
  for (double f : hz) {
    const std::complex<double> s(0, 2 * std::numbers::pi * f);
    const Eigen::MatrixXcd pencil =
        s * Eigen::MatrixXcd::Identity(n, n) - system.A.cast<std::complex<double>>();
    out.push_back(system.C.cast<std::complex<double>>() *
                      pencil.partialPivLu().solve(system.B.cast<std::complex<double>>()) +
                  system.D.cast<std::complex<double>>());
  }
  return out;
}

tl::expected<Linearization, SimulationError> linearize(const Scenario& scenario, double t) {
  Linearization out;
  Scenario continuous = scenario;
  if (scenario.sampled()) {
    continuous.controller.timing = ContinuousTiming{};
    out.notes.push_back(
        "the controller is sampled: linearised is its continuous-time equivalent (the law acting "
        "continuously on the state, without hold, delay, drive lag and slew, sensor noise and "
        "quantisation, or the PD integral); the operating point is the sampled run's state");
  }
  out.at.t = t;
  ClosedLoop loop(continuous);
  out.at.y = loop.initial_state();
  if (t > 0) {
    Scenario run = scenario;
    run.solver.duration = t;
    auto trajectory = simulate(run);
    if (!trajectory) return tl::unexpected(trajectory.error());
    const Sample& last = trajectory->samples.back();
    out.at.y.head<12>() << last.x1, last.x2;
    if (loop.hydraulic())
      out.at.y.tail<kHydraulicStates>() << last.hydraulic.pressures, last.hydraulic.spool;
  }
  for (const PayloadStep& step : scenario.disturbance.payload_steps) {
    if (step.time <= t) ++loop.plant_index;
  }
  if (loop.hydraulic()) hydraulic_notes(out.at.y, out.notes);
  out.at.reference = evaluate(scenario.reference, t);
  const int inputs = scenario.controller.actuation == Actuation::joints ? 2 : 6;
  out.at.input =
      loop.commanded(out.at.y.head<6>(), out.at.y.segment<6>(6), out.at.reference).head(inputs);
  auto plant = plant_model(loop, out.at);
  if (!plant) return tl::unexpected(plant.error());
  out.plant = std::move(*plant);
  auto closed = loop_model(loop, out.at, out.plant.C);
  if (!closed) return tl::unexpected(closed.error());
  out.loop = std::move(closed->system);
  out.loop_E1 = std::move(closed->E1);
  out.loop_E2 = std::move(closed->E2);
  out.loop_reference = std::move(closed->used);
  return out;
}

}  // namespace boomsim::sim
