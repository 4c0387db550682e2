// Tests sim::linearize with hydraulic drives (18 states: the booms' 12, four chamber pressures,
// two spools) against simulated responses of the nonlinear loop. At a held pose the spools sit
// at their centre, where a critical-centre valve switches from one metering edge to the other
// (and the inner loop's feed-forward from the cap side's area to the rod side's): there the
// central differences give the mean of the two slopes, which is the odd part of the response,
// (y(+δ) − y(−δ)) / 2. That is what is compared here.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "sim/integrators.h"
#include "sim/linearize.h"
#include "sim/method_choice.h"
#include "tests/sim/hydraulic_fixture.h"

namespace boomsim::sim {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace testing;

double fastest(const MatrixXd& A) {
  double out = 0;
  for (const auto& l : poles(A)) out = std::max(out, std::abs(l));
  return out;
}

TEST(LinearHydraulic, TheModelsHaveTheCylindersStatesAndTheirUnits) {
  const Scenario s = held_pose(6e8);
  auto model = linearize(s, 0.0);
  ASSERT_TRUE(model) << model.error().message;
  ASSERT_EQ(model->plant.A.rows(), 18);
  ASSERT_EQ(model->loop.A.rows(), 18);
  EXPECT_EQ(model->plant.states[12].name, "p1A");
  EXPECT_EQ(model->plant.states[12].unit, "Pa");
  EXPECT_EQ(model->plant.states[17].name, "u2");
  EXPECT_EQ(model->plant.inputs.size(), 2u);
  EXPECT_EQ(model->plant.inputs[0].name, "U1");
  // The operating point is the run's own start: the pressures holding the pose, the spools at
  // their first command.
  ClosedLoop loop(s);
  const State y0 = loop.initial_state();
  EXPECT_EQ(model->at.y, VectorXd(y0));
  // The loop's spectrum is what method = "auto" and the manifest read: the same A.
  const LoopSpectrum spectrum = loop_spectrum(s, loop);
  ASSERT_TRUE(spectrum.valid);
  EXPECT_EQ(spectrum.eigenvalues.size(), 18u);
  EXPECT_NEAR(spectrum.fastest, fastest(model->loop.A), 1e-9 * spectrum.fastest);
  // A held pose is stable: every pole in the left half-plane (the shut chambers' common
  // pressure, which no force feels, is the one at the origin's side: a slow leak-free mode).
  for (const auto& l : poles(model->loop.A)) EXPECT_LT(l.real(), 1e-6) << l;
}

// Away from the spools' centre: the loop bringing θ2 back from 0.01 rad off the pose, at
// 0.5 s (spools at −0.003, −0.006, the booms moving at 1e-3 rad/s).
constexpr double kMoving = 0.5;
Scenario returning() {
  Scenario s = held_pose(6e8);
  s.initial.x1[1] += 0.01;
  return s;
}

// Integrates ẏ = f(t, y) by RK4 over `span` from (t0, y0) and returns the outputs every tenth.
template <class Rate>
std::vector<VectorXd> rk4_outputs(const VehicleParameters& p, Rate rate, double t0, VectorXd y,
                                  double span, double dt) {
  std::vector<VectorXd> out;
  const int steps = static_cast<int>(std::lround(span / dt));
  for (int k = 1; k <= steps; ++k) {
    const double t = t0 + (k - 1) * dt;
    const VectorXd k1 = rate(t, y), k2 = rate(t + dt / 2, VectorXd(y + dt / 2 * k1)),
                   k3 = rate(t + dt / 2, VectorXd(y + dt / 2 * k2)),
                   k4 = rate(t + dt, VectorXd(y + dt * k3));
    y += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (k % (steps / 10) == 0) out.push_back(output_values(p, y.head<6>()));
  }
  return out;
}

// Each output's worst |odd part − predicted| against its largest predicted response.
void expect_within(const std::vector<VectorXd>& up, const std::vector<VectorXd>& down,
                   const std::vector<VectorXd>& predicted, const std::vector<Signal>& outputs,
                   double tolerance, const std::string& what) {
  ASSERT_EQ(up.size(), predicted.size());
  VectorXd worst = VectorXd::Zero(predicted[0].size()), largest = worst;
  for (std::size_t k = 0; k < up.size(); ++k) {
    worst = worst.cwiseMax(((up[k] - down[k]) / 2 - predicted[k]).cwiseAbs());
    largest = largest.cwiseMax(predicted[k].cwiseAbs());
  }
  for (Eigen::Index o = 0; o < worst.size(); ++o) {
    std::printf("%s -> %s: worst %.3g of %.3g\n", what.c_str(), outputs[o].name.c_str(), worst[o],
                largest[o]);
    EXPECT_GT(largest[o], 0) << what << " -> " << outputs[o].name;
    EXPECT_LT(worst[o], tolerance * largest[o]) << what << " -> " << outputs[o].name;
  }
}

// C e^{[A B; 0 0] t} [0; b]: the outputs' response to a held step b in the inputs.
VectorXd step_response(const StateSpace& m, const VectorXd& b, double t) {
  const Eigen::Index n = m.A.rows();
  MatrixXd augmented = MatrixXd::Zero(n + 1, n + 1);
  augmented.topLeftCorner(n, n) = m.A;
  augmented.topRightCorner(n, 1) = b;
  return m.C * (augmented * t).exp().topRightCorner(n, 1);
}

// The commands held at the point's ± δ (1e-5 of each), the nonlinear plant (booms, cylinders,
// valves, the inner force loop, the reference held) by RK4 over 20 ms: the odd part of the
// response against C ∫ e^{A(t−s)} B δ ds, every output within 1e-3 of its largest response.
TEST(LinearHydraulic, PlantPredictsTheOddPartOfTheSimulatedResponseToACommandStep) {
  const Scenario s = returning();
  auto model = linearize(s, kMoving);
  ASSERT_TRUE(model) << model.error().message;
  const StateSpace& plant = model->plant;
  ClosedLoop loop(s);
  const ReferenceSample ref = model->at.reference;
  const double dt = std::min(1e-5, 0.5 / fastest(plant.A)), span = 0.02;
  for (int input = 0; input < 2; ++input) {
    Vector6 up = Vector6::Zero();
    up.head<2>() = model->at.input;
    const double delta = 1e-5 * std::max(1.0, std::abs(up[input]));
    Vector6 down = up;
    up[input] += delta;
    down[input] -= delta;
    const auto held = [&](const Vector6& command) {
      return [&, command](double t, const VectorXd& y) {
        VectorXd d(18);
        EXPECT_TRUE(loop.rate(t, y.data(), &ref, &command, d.data()));
        return d;
      };
    };
    const auto a = rk4_outputs(s.vehicle, held(up), kMoving, model->at.y, span, dt);
    const auto b = rk4_outputs(s.vehicle, held(down), kMoving, model->at.y, span, dt);
    std::vector<VectorXd> predicted;
    for (int k = 1; k <= 10; ++k)
      predicted.push_back(step_response(plant, plant.B.col(input) * delta, k * span / 10));
    expect_within(a, b, predicted, plant.outputs, 1e-3, plant.inputs[input].name);
  }
}

// The loop's state moved by ± ε v (v random, each component at its step's floor: rad, m, their
// rates, 1e5 Pa, spool), the nonlinear loop by RK4 over 20 ms: the odd part against C e^{At} ε v.
TEST(LinearHydraulic, ClosedLoopPredictsTheOddPartOfTheResponseToAStateKick) {
  const Scenario s = returning();
  auto model = linearize(s, kMoving);
  ASSERT_TRUE(model) << model.error().message;
  ClosedLoop loop(s);
  const auto rate = [&](double t, const VectorXd& y) {
    VectorXd d(18);
    EXPECT_TRUE(loop.rate(t, y.data(), d.data()));
    return d;
  };
  const double dt = std::min(1e-5, 0.5 / fastest(model->loop.A)), span = 0.02;
  for (int trial = 0; trial < 3; ++trial) {
    std::srand(trial + 1);
    const VectorXd kick = 1e-6 * VectorXd::Random(18).cwiseProduct(state_scales(18));
    const auto a = rk4_outputs(s.vehicle, rate, kMoving, model->at.y + kick, span, dt);
    const auto b = rk4_outputs(s.vehicle, rate, kMoving, model->at.y - kick, span, dt);
    std::vector<VectorXd> predicted;
    for (int k = 1; k <= 10; ++k)
      predicted.push_back(model->loop.C * (model->loop.A * (k * span / 10)).exp() * kick);
    expect_within(a, b, predicted, model->loop.outputs, 1e-3, "kick " + std::to_string(trial));
  }
}

// θ2's reference moved by ± δ (a 1e-5 rad raised cosine over 20 ms, with its ṙ and r̈), the
// nonlinear loop by RK4: the odd part against the loop's response to δr (ξ(0) = 0), every
// output within 2e-3 of its largest response.
TEST(LinearHydraulic, ClosedLoopPredictsTheOddPartOfTheResponseToAReferenceBump) {
  const Scenario s = returning();
  auto model = linearize(s, kMoving);
  ASSERT_TRUE(model) << model.error().message;
  const StateSpace& m = model->loop;
  ClosedLoop loop(s);
  const double span = 0.02, delta = 1e-5, w = 2 * std::numbers::pi / span;
  const auto bump = [&](double t) {  // δr, δṙ, δr̈ of θ2
    const double tau = t - kMoving;
    return Eigen::Vector3d(delta * (1 - std::cos(w * tau)) / 2, delta * w * std::sin(w * tau) / 2,
                           delta * w * w * std::cos(w * tau) / 2);
  };
  const auto moved = [&](double sign) {
    return [&, sign](double t, const VectorXd& y) {
      ReferenceSample ref = evaluate(s.reference, t);
      const Eigen::Vector3d b = sign * bump(t);
      ref.r[kTheta2] += b[0];
      ref.r_dot[kTheta2] += b[1];
      ref.r_ddot[kTheta2] += b[2];
      VectorXd d(18);
      EXPECT_TRUE(loop.rate(t, y.data(), &ref, nullptr, d.data()));
      return d;
    };
  };
  const double dt = std::min(1e-5, 0.5 / fastest(m.A));
  const auto a = rk4_outputs(s.vehicle, moved(1), kMoving, model->at.y, span, dt);
  const auto b = rk4_outputs(s.vehicle, moved(-1), kMoving, model->at.y, span, dt);
  // ξ̇ = A ξ + B δr, y = C ξ + D δr, on the same RK4 steps.
  const auto input = [&](double t) {
    VectorXd r = VectorXd::Zero(static_cast<Eigen::Index>(m.inputs.size()));
    for (std::size_t k = 0; k < model->loop_reference.size(); ++k)
      if (model->loop_reference[k] == kTheta2) r[static_cast<Eigen::Index>(k)] = bump(t)[0];
    return r;
  };
  std::vector<VectorXd> predicted;
  VectorXd xi = VectorXd::Zero(18);
  const int steps = static_cast<int>(std::lround(span / dt));
  const auto f = [&](double t, const VectorXd& x) { return VectorXd(m.A * x + m.B * input(t)); };
  for (int k = 1; k <= steps; ++k) {
    const double t = kMoving + (k - 1) * dt;
    const VectorXd k1 = f(t, xi), k2 = f(t + dt / 2, xi + dt / 2 * k1),
                   k3 = f(t + dt / 2, xi + dt / 2 * k2), k4 = f(t + dt, xi + dt * k3);
    xi += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (k % (steps / 10) == 0) predicted.push_back(m.C * xi + m.D * input(t + dt));
  }
  // Measured: 8.5e-4 at worst (platform_x, a tenth of platform_y's response), from A changing
  // along the moving operating point; 1e-4 or less for the others.
  expect_within(a, b, predicted, m.outputs, 2e-3, "r_theta2");
}

}  // namespace
}  // namespace boomsim::sim
