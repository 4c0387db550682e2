// Tests sim/linearize.cc: the paper loop's poles against its analytic error dynamics, its exact
// tracking, and the plant and the closed loop against differences of simulated responses.
#include "sim/linearize.h"

#include <cmath>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

namespace boomsim::sim {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

Scenario backstepping(ModelVariant variant, double c1, double c2) {
  Scenario s;  // the paper's job: law (6), full actuation, the paper's ramp
  s.vehicle.model = variant;
  s.controller.model = s.vehicle;
  s.controller.c1 = c1;
  s.controller.c2 = c2;
  return s;
}

// With the controller's model equal to the plant, law (6) gives for every coordinate
// ż1 = −c1 z1 + z2, ż2 = −z1 − c2 z2 (sim/controller.cc): λ² + (c1 + c2) λ + c1 c2 + 1 = 0,
// λ = −(c1 + c2)/2 ± √(((c1 − c2)/2)² − 1), each six-fold (−20 ± 1i at c1 = c2 = 20). The loop's
// Jacobian is that linear map in other coordinates (z = T (y − y_ref), T constant), so its
// eigenvalues are these at every time.
std::array<std::complex<double>, 2> error_dynamics_poles(double c1, double c2) {
  const double d = (c1 - c2) / 2;
  const std::complex<double> root = std::sqrt(std::complex<double>(d * d - 1, 0));
  return {-(c1 + c2) / 2 + root, -(c1 + c2) / 2 - root};
}

// Central differences give each pole to 1.2e-8 of its size here (measured, the worst of these
// cases); 1e-6 leaves room and still tells a wrong law apart, or steps of 1e-3 of the old rule
// (1.2e-5).
constexpr double kPoleTolerance = 1e-6;

TEST(Linear, PaperLoopPolesAreTheErrorDynamicsOnes) {
  for (ModelVariant variant : {ModelVariant::paper, ModelVariant::consistent}) {
    for (auto [c1, c2] : {std::pair{20.0, 20.0}, {20.0, 10.0}, {5.0, 30.0}}) {
      for (double t : {0.0, 5.0}) {
        auto model = linearize(backstepping(variant, c1, c2), t);
        ASSERT_TRUE(model) << model.error().message;
        const auto expected = error_dynamics_poles(c1, c2);
        std::array<int, 2> count = {0, 0};
        for (const std::complex<double> l : poles(model->loop.A)) {
          const int k = std::abs(l - expected[0]) < std::abs(l - expected[1]) ? 0 : 1;
          ++count[k];
          EXPECT_LT(std::abs(l - expected[k]), kPoleTolerance * std::abs(expected[k]))
              << to_string(variant) << " c1 = " << c1 << " c2 = " << c2 << " t = " << t << ": " << l
              << " against " << expected[k];
        }
        EXPECT_EQ(count[0], 6);
        EXPECT_EQ(count[1], 6);
      }
    }
  }
  const auto paper = error_dynamics_poles(20, 20);
  EXPECT_EQ(paper[0], std::complex<double>(-20, 1));
}

// The same loop tracks any smooth reference exactly (z stays 0): the closed loop's response is
// ∂y/∂x1 at every frequency, r̈ and ṙ's feedforward included in the realisation from r.
TEST(Linear, PaperLoopTracksExactlyAtEveryFrequency) {
  auto model = linearize(backstepping(ModelVariant::paper, 20, 20), 2.0);
  ASSERT_TRUE(model) << model.error().message;
  ASSERT_EQ(model->loop.inputs.size(), 6u);
  const MatrixXd expected = model->loop.C.leftCols(6);
  for (const Eigen::MatrixXcd& h : frequency_response(model->loop, {0.01, 1, 3.2, 100, 1e4})) {
    EXPECT_LT((h - expected.cast<std::complex<double>>()).cwiseAbs().maxCoeff(),
              1e-6 * expected.cwiseAbs().maxCoeff());
  }
  const std::vector<Mode> m = modes(model->loop.A);
  ASSERT_EQ(m.size(), 6u);
  EXPECT_NEAR(m[0].natural_hz, std::sqrt(401.0) / (2 * std::numbers::pi), 1e-6);
  EXPECT_NEAR(m[0].damping, 20 / std::sqrt(401.0), 1e-6);
}

// A sampled law is linearised as its continuous-time equivalent, and says so: at t = 0 (the same
// state) its models are the continuous law's, to the last bit.
TEST(Linear, ASampledLawIsLinearisedAsItsContinuousEquivalent) {
  Scenario sampled = backstepping(ModelVariant::consistent, 20, 20);
  sampled.controller.timing = SampledTiming{.period = 1e-3, .delay = 5e-4};
  const auto model = linearize(sampled, 0.0);
  const auto continuous = linearize(backstepping(ModelVariant::consistent, 20, 20), 0.0);
  ASSERT_TRUE(model && continuous);
  ASSERT_EQ(model->notes.size(), 1u);
  EXPECT_NE(model->notes[0].find("continuous-time equivalent"), std::string::npos);
  EXPECT_TRUE(continuous->notes.empty());
  EXPECT_EQ(model->loop.A, continuous->loop.A);
  EXPECT_EQ(model->plant.B, continuous->plant.B);
  auto later = linearize(sampled, 0.5);
  ASSERT_TRUE(later) << later.error().message;
  EXPECT_EQ(later->at.t, 0.5);
  EXPECT_NE(later->at.y, model->at.y) << "the operating point is the sampled run's state at 0.5 s";
}

// A nonlinear loop: joints-only commands as pin torques, clamped-free booms bending the
// platform, modal damping; law (6) holding the initial pose.
Scenario joints_only() {
  Scenario s;
  s.vehicle.model = ModelVariant::full;
  s.vehicle.modes = ModeFamily::clamped_free;
  s.vehicle.damping = {0.02, 0.02};
  s.controller.model = s.vehicle;
  s.controller.actuation = Actuation::joints;
  s.controller.torque_map = TorqueMap::pins;
  // Holding the initial pose (a quintic from it to itself, moved by the closed-loop test).
  s.reference.form = Quintic{.theta1_start = s.initial.x1[kTheta1],
                             .theta1_end = s.initial.x1[kTheta1],
                             .theta2_start = s.initial.x1[kTheta2],
                             .theta2_end = s.initial.x1[kTheta2],
                             .start_time = 0,
                             .end_time = 0.2};
  // Started at rest where the law holds it (x2 = 0, ẋ2 = 0: Newton's method on the loop's
  // Jacobian), so that the operating point stays put and A with it.
  const ClosedLoop loop(s);
  Vector12 y;
  y << s.initial.x1, Vector6::Zero();
  for (int i = 0; i < 20; ++i) {
    Vector12 rate;
    ClosedLoop probe = loop;
    EXPECT_TRUE(probe.rate(0, y.data(), rate.data()));
    const auto J = loop_jacobian(loop, 0, y);
    EXPECT_TRUE(J.has_value());
    y.head<6>() -= J->block<6, 6>(6, 0).partialPivLu().solve(rate.tail<6>());
  }
  s.initial.x1 = y.head<6>();
  return s;
}

// Holding the commands at the operating point's plus a step of δ (1e-4 of the command) in one,
// the plant integrated by RK4 (step 1e-5 s, both runs alike) moves away from the unstepped run
// by Δy(t); the linear model predicts C ∫ e^{A(t−s)} B δ ds. Over 50 ms every output agrees to
// 1e-4 of its largest response (measured: 4e-5 at worst, tip2 against U1, a response a thousand
// times smaller than the others; 1e-7 for most).
TEST(Linear, PlantPredictsTheSimulatedResponseToACommandStep) {
  const Scenario s = joints_only();
  auto model = linearize(s, 0.0);
  ASSERT_TRUE(model) << model.error().message;
  const StateSpace& plant = model->plant;
  ASSERT_EQ(plant.inputs.size(), 2u);
  ASSERT_EQ(plant.outputs.size(), 8u);
  const ClosedLoop loop(s);
  const auto rate = [&](const Vector12& y, const Vector6& command) {
    Vector12 d;
    d << y.tail<6>(),
        loop.plant_acceleration(0, y.head<6>(), y.tail<6>(), loop.delivered(y.head<6>(), command));
    return d;
  };
  const auto rk4 = [&](Vector12 y, const Vector6& command, double dt) {
    const Vector12 k1 = rate(y, command), k2 = rate(y + dt / 2 * k1, command),
                   k3 = rate(y + dt / 2 * k2, command), k4 = rate(y + dt * k3, command);
    return Vector12(y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4));
  };
  const double dt = 1e-5;
  for (int input = 0; input < 2; ++input) {
    Vector6 nominal = Vector6::Zero();
    nominal.head<2>() = model->at.input;
    const double delta = 1e-4 * std::max(1.0, std::abs(nominal[input]));
    Vector6 stepped = nominal;
    stepped[input] += delta;
    Vector12 y0 = model->at.y, y1 = model->at.y;
    VectorXd worst = VectorXd::Zero(plant.C.rows()), largest = worst;
    for (int k = 1; k <= 5000; ++k) {
      y0 = rk4(y0, nominal, dt);
      y1 = rk4(y1, stepped, dt);
      if (k % 500) continue;
      const double t = k * dt;
      // e^{[A B; 0 0] t} [0; δ e_j]: the state's response to the held step.
      MatrixXd augmented = MatrixXd::Zero(13, 13);
      augmented.topLeftCorner(12, 12) = plant.A;
      augmented.topRightCorner(12, 1) = plant.B.col(input) * delta;
      const VectorXd predicted = plant.C * (augmented * t).exp().topRightCorner(12, 1);
      const VectorXd simulated =
          output_values(s.vehicle, y1.head<6>()) - output_values(s.vehicle, y0.head<6>());
      worst = worst.cwiseMax((simulated - predicted).cwiseAbs());
      largest = largest.cwiseMax(predicted.cwiseAbs());
    }
    for (Eigen::Index o = 0; o < worst.size(); ++o) {
      EXPECT_GT(largest[o], 0) << plant.outputs[o].name;
      EXPECT_LT(worst[o], 1e-4 * largest[o])
          << plant.outputs[o].name << " against " << plant.inputs[input].name;
    }
  }
}

// The joints-only loop run by sim::simulate twice: holding θ2 at its start, and moving it by δ
// in 0.2 s (a quintic, rest to rest). The difference of the two runs' outputs against the
// closed loop's response to δr(t) (ξ(0) = 0: both start alike, δr, δṙ zero), integrated by
// RK4: within 1e-3 of the largest response of each output over 0.4 s (measured: 1e-4 at worst,
// sway_x and platform_x: the δ² terms of a 1e-4 rad move).
TEST(Linear, ClosedLoopPredictsTheSimulatedResponseToAReferenceMove) {
  Scenario hold = joints_only();
  hold.solver.duration = 0.4;
  hold.solver.rtol = 1e-11;
  hold.solver.atol = 1e-13;
  hold.solver.sample_interval = 0.02;
  Scenario move = hold;
  const double delta = 1e-4;
  std::get<Quintic>(move.reference.form).theta2_end += delta;
  auto model = linearize(hold, 0.0);
  ASSERT_TRUE(model) << model.error().message;
  const StateSpace& loop = model->loop;
  auto held = simulate(hold), moved = simulate(move);
  ASSERT_TRUE(held && moved);
  const auto reference_change = [&](double t) {
    const Vector6 dr = evaluate(move.reference, t).r - evaluate(hold.reference, t).r;
    VectorXd out(loop.inputs.size());
    for (std::size_t k = 0; k < model->loop_reference.size(); ++k)
      out[static_cast<int>(k)] = dr[model->loop_reference[k]];
    return out;
  };
  const auto rate = [&](const VectorXd& xi, double t) {
    return VectorXd(loop.A * xi + loop.B * reference_change(t));
  };
  VectorXd xi = VectorXd::Zero(12);
  const double dt = 1e-5;
  VectorXd worst = VectorXd::Zero(loop.C.rows()), largest = worst;
  std::size_t sample = 0;
  for (int k = 0; k <= 40000; ++k) {
    const double t = k * dt;
    if (sample < held->samples.size() && std::abs(held->samples[sample].t - t) < dt / 2) {
      const VectorXd predicted = loop.C * xi + loop.D * reference_change(t);
      const VectorXd simulated = output_values(hold.vehicle, moved->samples[sample].x1) -
                                 output_values(hold.vehicle, held->samples[sample].x1);
      worst = worst.cwiseMax((simulated - predicted).cwiseAbs());
      largest = largest.cwiseMax(predicted.cwiseAbs());
      ++sample;
    }
    const VectorXd k1 = rate(xi, t), k2 = rate(xi + dt / 2 * k1, t + dt / 2),
                   k3 = rate(xi + dt / 2 * k2, t + dt / 2), k4 = rate(xi + dt * k3, t + dt);
    xi += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_EQ(sample, held->samples.size());
  for (Eigen::Index o = 0; o < worst.size(); ++o) {
    EXPECT_GT(largest[o], 0) << loop.outputs[o].name;
    EXPECT_LT(worst[o], 1e-3 * largest[o]) << loop.outputs[o].name;
  }
}

}  // namespace
}  // namespace boomsim::sim
