// Tests sim/disturbance.cc's wind forces for both mode families against references built here:
// Jᵀ F with J by central differences of the true platform position, the power balance along a
// step of the motion, the booms' drag by the virtual work of the load on every point, and the
// pinned-pinned numbers of the rigid formulas the code had before clamped-free modes.
#include "sim/disturbance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "sim/model.h"

namespace boomsim::sim {
namespace {

VehicleParameters vehicle(ModeFamily modes) {
  VehicleParameters p;
  p.model = ModelVariant::full;
  p.modes = modes;
  return p;
}

DisturbanceSettings gusty_wind(double boom_area_per_length) {
  DisturbanceSettings d;
  d.wind_speed = 11;
  d.gust_amplitude = 4;
  d.gust_period = 0.9;
  d.boom_area_per_length = boom_area_per_length;
  return d;
}

// A state with deflections far beyond the model's (so that the W_j terms of the Jacobian count)
// and speeds of the platform comparable to the wind's.
struct State {
  Vector6 x1, x2;
};
State random_state(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  State s;
  s.x1 << 0.75 + 0.55 * u(rng), 0.8 * u(rng), 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng),
      0.3 * u(rng);
  for (int k = 0; k < 6; ++k) s.x2[k] = (k < 2 ? 0.6 : 2.0) * u(rng);
  return s;
}

// ∂p/∂x1 by central differences of platform_position(p, x1) (truncation ~h² |p'''|/6, rounding
// ~1e-16 |p| / h: both near 1e-10 of |J| with h = 1e-5).
Eigen::Matrix<double, 2, 6> difference_jacobian(const VehicleParameters& p, const Vector6& x1) {
  const double h = 1e-5;
  Eigen::Matrix<double, 2, 6> J;
  for (int k = 0; k < 6; ++k) {
    Vector6 d = Vector6::Zero();
    d[k] = h;
    J.col(k) = (platform_position(p, x1 + d) - platform_position(p, x1 - d)) / (2 * h);
  }
  return J;
}

class EachFamily : public testing::TestWithParam<ModeFamily> {};
INSTANTIATE_TEST_SUITE_P(Wind, EachFamily,
                         testing::Values(ModeFamily::pinned_pinned, ModeFamily::clamped_free),
                         [](const auto& info) {
                           return info.param == ModeFamily::clamped_free ? "ClampedFree"
                                                                         : "PinnedPinned";
                         });

// The platform's velocity is J ẋ1, the basket's force F is the drag at it, and Q = Jᵀ F, each to
// 1e-7 relative.
TEST_P(EachFamily, TheBasketForceIsJTransposeFOfTheTruePlatform) {
  const VehicleParameters p = vehicle(GetParam());
  const DisturbanceSettings d = gusty_wind(0);
  std::mt19937 rng(7);
  double worst_velocity = 0, worst_force = 0, worst_Q = 0, largest_modal_share = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const State s = random_state(rng);
    const double t = 0.013 * trial;
    Eigen::Vector2d F;
    const Vector6 Q = wind_forces(d, p, t, s.x1, s.x2, &F);
    const Eigen::Matrix<double, 2, 6> J = difference_jacobian(p, s.x1);
    const Eigen::Vector2d F_ref = basket_wind_force(d, wind_speed(d, t), J * s.x2);
    const Vector6 Q_ref = J.transpose() * F_ref;
    const Eigen::Vector2d v = platform_velocity(p, s.x1, s.x2), v_ref = J * s.x2;
    worst_velocity = std::max(worst_velocity, (v - v_ref).norm() / v_ref.norm());
    worst_force = std::max(worst_force, (F - F_ref).norm() / F_ref.norm());
    worst_Q = std::max(worst_Q, (Q - Q_ref).cwiseAbs().maxCoeff() / Q_ref.cwiseAbs().maxCoeff());
    largest_modal_share = std::max(
        largest_modal_share, Q.tail<4>().cwiseAbs().maxCoeff() / Q.head<2>().cwiseAbs().maxCoeff());
  }
  std::printf(
      "velocity %.2e, F %.2e, Q %.2e (max error / max |ref|), modes' largest share of Q %.2e\n",
      worst_velocity, worst_force, worst_Q, largest_modal_share);
  EXPECT_LT(worst_velocity, 1e-7);
  EXPECT_LT(worst_force, 1e-7);
  EXPECT_LT(worst_Q, 1e-7);
  if (GetParam() == ModeFamily::clamped_free) {
    EXPECT_GT(largest_modal_share, 0.01) << "clamped-free modes move the platform";
  } else {
    EXPECT_EQ(largest_modal_share, 0) << "sine modes vanish at the platform";
  }
}

// Along a step of the motion (x1(±h) = x1 ± h ẋ1 + ½ h² ẍ1, ẍ1 from the model under the wind),
// the wind's power at the basket F·ṗ, ṗ by central differences of the true position, is Qᵀ ẋ1
// (to 1e-7 of |F| |ṗ|: the modes' accelerations, ~1e4, make a plain difference's h² error count).
TEST_P(EachFamily, TheBasketsPowerIsTheGeneralizedForcesPower) {
  const VehicleParameters p = vehicle(GetParam());
  const BoomModel model(p);
  const DisturbanceSettings d = gusty_wind(0);
  std::mt19937 rng(11);
  double worst = 0;
  for (int trial = 0; trial < 100; ++trial) {
    State s = random_state(rng);
    s.x1.tail<4>() *= 0.05;  // a state the model's accelerations are meant for
    const double t = 0.021 * trial;
    Eigen::Vector2d F;
    const Vector6 Q = wind_forces(d, p, t, s.x1, s.x2, &F);
    const Vector6 a = model.accelerations(s.x1, s.x2, Q);
    // (p(x1(h)) − p(x1(−h))) / 2h and Richardson's step: (4 D(h/2) − D(h)) / 3 is ṗ to O(h⁴).
    const auto difference = [&](double h) -> Eigen::Vector2d {
      const Vector6 ahead = s.x1 + h * s.x2 + 0.5 * h * h * a;
      const Vector6 behind = s.x1 - h * s.x2 + 0.5 * h * h * a;
      return (platform_position(p, ahead) - platform_position(p, behind)) / (2 * h);
    };
    const Eigen::Vector2d velocity = (4 * difference(5e-6) - difference(1e-5)) / 3;
    const double basket = F.dot(velocity), generalized = Q.dot(s.x2);
    worst = std::max(worst, std::abs(basket - generalized) / (F.norm() * velocity.norm()));
  }
  std::printf("|F·ṗ − Qᵀẋ1| / (|F| |ṗ|) at most %.2e\n", worst);
  EXPECT_LT(worst, 1e-7);
}

// The booms' drag: Σ_j ∫ f_j n_j · ∂r_j(s)/∂x1 ds over the material points r_j(s) built here from
// boom_deflection, their Jacobians by central differences and Simpson's rule (1000 intervals
// per boom), f_j = ½ ρ Cd a |w·n_j| (w·n_j) from the wind w = (wind, 0).
Vector6 boom_drag_reference(const DisturbanceSettings& d, const VehicleParameters& p, double wind,
                            const Vector6& x1) {
  const auto e = [](double th) { return Eigen::Vector2d(std::cos(th), std::sin(th)); };
  const auto n = [](double th) { return Eigen::Vector2d(-std::sin(th), std::cos(th)); };
  // r1(s) = s e1 + w1(s) n1; boom 2's root is boom 1's tip r1(l1).
  const auto point = [&](int boom, const Vector6& x, double s) -> Eigen::Vector2d {
    const auto on_boom_1 = [&](double at) {
      return Eigen::Vector2d(at * e(x[kTheta1]) + boom_deflection(p, 1, x, at) * n(x[kTheta1]));
    };
    if (boom == 1) return on_boom_1(s);
    return on_boom_1(p.l1) + s * e(x[kTheta2]) + boom_deflection(p, 2, x, s) * n(x[kTheta2]);
  };
  Vector6 Q = Vector6::Zero();
  const int intervals = 1000;
  for (int boom : {1, 2}) {
    const Eigen::Vector2d normal = n(x1[boom == 1 ? kTheta1 : kTheta2]);
    const double normal_wind = wind * normal.x();
    const double f = 0.5 * d.air_density * d.drag_coefficient * d.boom_area_per_length *
                     std::abs(normal_wind) * normal_wind;
    const double l = boom == 1 ? p.l1 : p.l2, ds = l / intervals, h = 1e-5;
    for (int i = 0; i <= intervals; ++i) {
      const double weight = (i == 0 || i == intervals) ? 1 : (i % 2 ? 4 : 2);
      const double s = i * ds;
      for (int k = 0; k < 6; ++k) {
        Vector6 step = Vector6::Zero();
        step[k] = h;
        const Eigen::Vector2d dr = point(boom, x1 + step, s) - point(boom, x1 - step, s);
        Q[k] += weight * ds / 3 * f * normal.dot(dr / (2 * h));
      }
    }
  }
  return Q;
}

TEST_P(EachFamily, TheBoomsDragIsTheVirtualWorkOfTheirUniformLoads) {
  const VehicleParameters p = vehicle(GetParam());
  const DisturbanceSettings d = gusty_wind(0.4), basket_only = gusty_wind(0);
  std::mt19937 rng(5);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const State s = random_state(rng);
    const double t = 0.05 * trial;
    const Vector6 Q = wind_forces(d, p, t, s.x1, s.x2) - wind_forces(basket_only, p, t, s.x1, s.x2);
    const Vector6 Q_ref = boom_drag_reference(d, p, wind_speed(d, t), s.x1);
    worst = std::max(worst, (Q - Q_ref).cwiseAbs().maxCoeff() / Q_ref.cwiseAbs().maxCoeff());
  }
  std::printf("booms' drag: max error / max |Q_ref| = %.2e\n", worst);
  EXPECT_LT(worst, 1e-7);
}

// What wind_forces computed before the clamped-free modes (the rigid platform's velocity and
// Jacobian, the sine modes' integrals), copied operation for operation.
Vector6 previous_wind_forces(const DisturbanceSettings& d, const VehicleParameters& p, double t,
                             const Vector6& x1, const Vector6& x2, Eigen::Vector2d* basket) {
  Vector6 Q = Vector6::Zero();
  const double wind = wind_speed(d, t);
  const double s1 = std::sin(x1[kTheta1]), c1 = std::cos(x1[kTheta1]);
  const double s2 = std::sin(x1[kTheta2]), c2 = std::cos(x1[kTheta2]);
  const Eigen::Vector2d v(-p.l1 * s1 * x2[kTheta1] - p.l2 * s2 * x2[kTheta2],
                          p.l1 * c1 * x2[kTheta1] + p.l2 * c2 * x2[kTheta2]);
  if (wind == 0 && v.isZero()) {
    basket->setZero();
    return Q;
  }
  const Eigen::Vector2d relative(wind - v.x(), -v.y());
  const Eigen::Vector2d F =
      0.5 * d.air_density * d.drag_coefficient * d.basket_area * relative.norm() * relative;
  *basket = F;
  Q[kTheta1] = -p.l1 * s1 * F.x() + p.l1 * c1 * F.y();
  Q[kTheta2] = -p.l2 * s2 * F.x() + p.l2 * c2 * F.y();
  if (d.boom_area_per_length > 0 && wind != 0) {
    const double k = 0.5 * d.air_density * d.drag_coefficient * d.boom_area_per_length;
    const double n1 = -wind * s1, n2 = -wind * s2;
    const double f1 = k * std::abs(n1) * n1, f2 = k * std::abs(n2) * n2;
    Q[kTheta1] += f1 * p.l1 * p.l1 / 2 + f2 * p.l2 * p.l1 * std::cos(x1[kTheta1] - x1[kTheta2]);
    Q[kTheta2] += f2 * p.l2 * p.l2 / 2;
    Q[kQ11] += f1 * 2 * p.l1 / std::numbers::pi;
    Q[kQ21] += f2 * 2 * p.l2 / std::numbers::pi;
  }
  return Q;
}

TEST(Wind, PinnedPinnedForcesAreThePreviousNumbersBitForBit) {
  std::mt19937 rng(3);
  int compared = 0;
  for (ModelVariant model : {ModelVariant::paper, ModelVariant::consistent, ModelVariant::full}) {
    VehicleParameters p = vehicle(ModeFamily::pinned_pinned);
    p.model = model;
    for (double area : {0.0, 0.4}) {
      const DisturbanceSettings d = gusty_wind(area);
      for (int trial = 0; trial < 50; ++trial) {
        State s = random_state(rng);
        if (trial == 0) s.x2.setZero();  // at rest before the wind starts: no force at all
        const double t = trial == 0 ? -1.0 : 0.017 * trial;
        Eigen::Vector2d F, F_before;
        const Vector6 Q = wind_forces(d, p, t, s.x1, s.x2, &F);
        const Vector6 before = previous_wind_forces(d, p, t, s.x1, s.x2, &F_before);
        for (int k = 0; k < 6; ++k) EXPECT_EQ(Q[k], before[k]) << k;
        EXPECT_EQ(F, F_before);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 300);
}

TEST(Wind, NoWindOnBoomsAtRestGivesNoForceInEitherFamily) {
  for (ModeFamily modes : {ModeFamily::pinned_pinned, ModeFamily::clamped_free}) {
    Vector6 x1;
    x1 << 0.6, -0.2, 0.01, -0.002, 0.003, 0.001;
    Eigen::Vector2d F(1, 1);
    const Vector6 Q = wind_forces(gusty_wind(0.4), vehicle(modes), -1.0, x1, Vector6::Zero(), &F);
    EXPECT_TRUE(Q.isZero());
    EXPECT_TRUE(F.isZero());
  }
}

}  // namespace
}  // namespace boomsim::sim
