// Tests sim/cantilever_model.cc and the clamped-free paths of sim/model.cc: M and h against an
// independent reference built here from the kinematics, the free swing's energy, the pin torques'
// virtual work (both mode families), the platform's position and the deflection helpers.
#include "sim/cantilever_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "sim/cantilever_modes.h"
#include "sim/disturbance.h"
#include "sim/model.h"
#include "sim/simulate.h"

namespace boomsim::sim {
namespace {

constexpr double kPi = std::numbers::pi;

VehicleParameters clamped_free_vehicle() {
  VehicleParameters p;
  p.model = ModelVariant::full;
  p.modes = ModeFamily::clamped_free;
  return p;
}

// A mode written directly from cosh and cos (not the library's series), from the root λ.
struct Mode {
  double beta = 0, sigma = 0, scale = 0;
  Mode() = default;
  Mode(double lambda, double l) : beta(lambda / l) {
    sigma = (std::cosh(lambda) + std::cos(lambda)) / (std::sinh(lambda) + std::sin(lambda));
    scale =
        1 / (std::cosh(lambda) - std::cos(lambda) - sigma * (std::sinh(lambda) - std::sin(lambda)));
  }
  double value(double s) const {
    const double x = beta * s;
    return scale * (std::cosh(x) - std::cos(x) - sigma * (std::sinh(x) - std::sin(x)));
  }
  double slope(double s) const {
    const double x = beta * s;
    return scale * beta * (std::sinh(x) + std::sin(x) - sigma * (std::cosh(x) - std::cos(x)));
  }
  double curvature(double s) const {
    const double x = beta * s;
    return scale * beta * beta *
           (std::cosh(x) + std::cos(x) - sigma * (std::sinh(x) + std::sin(x)));
  }
};

Eigen::Vector2d e(double th) {
  return {std::cos(th), std::sin(th)};
}
Eigen::Vector2d n(double th) {
  return {-std::sin(th), std::cos(th)};
}

// The independent reference: positions of the material points from the kinematics, Jacobians by
// central differences, M = Σ∫ JᵀJ dm by composite Simpson quadrature (2000 intervals per boom)
// plus the load, h = d/dt ∂T/∂ẋ1 − ∂T/∂x1 + ∂V/∂x1 by differences of T and V.
//
// The differences are exact, not approximate: every position is affine in q and of the form
// a + b cos θj + c sin θj in each angle, and so are M's entries, T and V (quadratic in q). A
// central difference of step 1 in q, and of step π/2 divided by 2 sin(π/2) in θ, is then the
// derivative to rounding (a step of 1 m is no deflection the model means, but the identity holds
// for any step, and a large one keeps the rounding small).
struct Reference {
  VehicleParameters p;
  Mode modes[2][2];

  explicit Reference(const VehicleParameters& vehicle) : p(vehicle) {
    const double mu[2] = {(p.m2 + p.load) / p.m1, p.load / p.m2};
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i) {
        modes[j][i] = Mode(cantilever_root(i + 1, mu[j]), j == 0 ? p.l1 : p.l2);
      }
    }
  }
  double length(int boom) const { return boom == 1 ? p.l1 : p.l2; }
  double w(int boom, const Vector6& x1, double s) const {
    const int k = boom == 1 ? kQ11 : kQ21;
    return x1[k] * modes[boom - 1][0].value(s) + x1[k + 1] * modes[boom - 1][1].value(s);
  }
  double slope(int boom, const Vector6& x1, double s) const {
    const int k = boom == 1 ? kQ11 : kQ21;
    return x1[k] * modes[boom - 1][0].slope(s) + x1[k + 1] * modes[boom - 1][1].slope(s);
  }
  double curvature(int boom, const Vector6& x1, double s) const {
    const int k = boom == 1 ? kQ11 : kQ21;
    return x1[k] * modes[boom - 1][0].curvature(s) + x1[k + 1] * modes[boom - 1][1].curvature(s);
  }
  Eigen::Vector2d position(int boom, const Vector6& x1, double s) const {
    const double t1 = x1[kTheta1], t2 = x1[kTheta2];
    if (boom == 1) return s * e(t1) + w(1, x1, s) * n(t1);
    const Eigen::Vector2d root = p.l1 * e(t1) + w(1, x1, p.l1) * n(t1);
    return root + s * e(t2) + w(2, x1, s) * n(t2);
  }
  // A central difference of step h: (f(x + h) − f(x − h)) / 2h in q (affine or quadratic), and
  // / 2 sin h in θ (a + b cos θ + c sin θ).
  static double divisor(int k, double step) { return k < 2 ? 2 * std::sin(step) : 2 * step; }
  Eigen::Matrix<double, 2, 6> jacobian(int boom, const Vector6& x1, double s) const {
    Eigen::Matrix<double, 2, 6> J;
    for (int k = 0; k < 6; ++k) {
      const double step = k < 2 ? kPi / 2 : 1.0;
      Vector6 d = Vector6::Zero();
      d[k] = step;
      J.col(k) = (position(boom, x1 + d, s) - position(boom, x1 - d, s)) / divisor(k, step);
    }
    return J;
  }
  // Σ over the booms of ∫ f(boom, s) ρ ds (Simpson), plus load · f(2, l2).
  template <class F, class R>
  R over_the_mass(F f, R zero) const {
    const int intervals = 2000;
    R sum = zero;
    for (int boom : {1, 2}) {
      const double l = length(boom), rho = (boom == 1 ? p.m1 : p.m2) / l, h = l / intervals;
      for (int k = 0; k <= intervals; ++k) {
        const double weight = (k == 0 || k == intervals) ? 1 : (k % 2 ? 4 : 2);
        sum += weight * h / 3 * rho * f(boom, k * h);
      }
    }
    return sum + p.load * f(2, p.l2);
  }
  Matrix6 mass(const Vector6& x1) const {
    return over_the_mass(
        [&](int boom, double s) -> Matrix6 {
          const auto J = jacobian(boom, x1, s);
          return J.transpose() * J;
        },
        Matrix6::Zero().eval());
  }
  double kinetic(const Vector6& x1, const Vector6& x2) const { return 0.5 * x2.dot(mass(x1) * x2); }
  double potential(const Vector6& x1) const {
    double V =
        p.g * over_the_mass([&](int boom, double s) { return position(boom, x1, s).y(); }, 0.0);
    for (int boom : {1, 2}) {
      const double l = length(boom), EI = boom == 1 ? p.EI1 : p.EI2, h = l / 2000;
      for (int k = 0; k <= 2000; ++k) {
        const double weight = (k == 0 || k == 2000) ? 1 : (k % 2 ? 4 : 2);
        V += weight * h / 3 * 0.5 * EI * std::pow(curvature(boom, x1, k * h), 2);
      }
    }
    return V;
  }
  // Central differences in each coordinate (exact for these functions, see above).
  template <class F>
  static Vector6 gradient(F f, const Vector6& x1) {
    Vector6 g;
    for (int k = 0; k < 6; ++k) {
      const double step = k < 2 ? kPi / 2 : 1.0;
      Vector6 d = Vector6::Zero();
      d[k] = step;
      g[k] = (f(x1 + d) - f(x1 - d)) / divisor(k, step);
    }
    return g;
  }
  // d/dt (M ẋ1) = Σ_k ẋ1_k (∂M/∂x1_k) ẋ1, each ∂M/∂x1_k by the same exact differences (M's
  // entries are quadratic in q and of the form a + b cos θj + c sin θj in each angle).
  Vector6 momentum_rate(const Vector6& x1, const Vector6& x2) const {
    Vector6 rate = Vector6::Zero();
    for (int k = 0; k < 6; ++k) {
      const double step = k < 2 ? kPi / 2 : 1.0;
      Vector6 d = Vector6::Zero();
      d[k] = step;
      rate += x2[k] * (mass(x1 + d) - mass(x1 - d)) * x2 / divisor(k, step);
    }
    return rate;
  }
  Vector6 velocity_terms(const Vector6& x1, const Vector6& x2) const {
    return momentum_rate(x1, x2) - gradient([&](const Vector6& x) { return kinetic(x, x2); }, x1);
  }
  Vector6 static_terms(const Vector6& x1) const {
    return gradient([&](const Vector6& x) { return potential(x); }, x1);
  }
};

struct RandomState {
  std::mt19937 rng{2026};
  Vector6 configuration(double q_size = 0.05) {
    std::uniform_real_distribution<double> angle(-kPi, kPi), q(-q_size, q_size);
    return (Vector6() << angle(rng), angle(rng), q(rng), q(rng), q(rng), q(rng)).finished();
  }
  Vector6 velocity() {
    std::uniform_real_distribution<double> rate(-1, 1), qdot(-0.5, 0.5);
    return (Vector6() << rate(rng), rate(rng), qdot(rng), qdot(rng), qdot(rng), qdot(rng))
        .finished();
  }
};

double relative(const Vector6& a, const Vector6& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST(CantileverModel, MassMatrixMatchesTheKinematicsQuadrature) {
  const VehicleParameters p = clamped_free_vehicle();
  const CantileverModel model(p);
  const Reference ref(p);
  RandomState random;
  double worst = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const Vector6 x1 = random.configuration();
    const Matrix6 M = model.mass_matrix(x1), M_ref = ref.mass(x1);
    const double error = (M - M_ref).cwiseAbs().maxCoeff() / M_ref.cwiseAbs().maxCoeff();
    worst = std::max(worst, error);
    EXPECT_LT(error, 1e-12) << x1.transpose();
    EXPECT_TRUE(M.isApprox(M.transpose(), 0));
    EXPECT_EQ(M.llt().info(), Eigen::Success);
  }
  std::printf("max |M - M_ref| / max |M_ref| = %.2e\n", worst);
}

// The orthogonality of the modes with the tip mass makes each boom's own modal block diagonal;
// the q1-q2 block is not.
TEST(CantileverModel, EachBoomsModalBlockIsDiagonal) {
  const CantileverModel model(clamped_free_vehicle());
  RandomState random;
  for (int trial = 0; trial < 20; ++trial) {
    const Matrix6 M = model.mass_matrix(random.configuration());
    EXPECT_LT(std::abs(M(kQ11, kQ12)) / std::sqrt(M(kQ11, kQ11) * M(kQ12, kQ12)), 1e-13);
    EXPECT_LT(std::abs(M(kQ21, kQ22)) / std::sqrt(M(kQ21, kQ21) * M(kQ22, kQ22)), 1e-13);
    EXPECT_GT(std::abs(M(kQ11, kQ21)), 1.0);
  }
}

// Gravity and bending (ẋ1 = 0), and the velocity terms alone (g = 0, bending subtracted): each
// against its own scale, so that a small term cannot hide behind a large one.
TEST(CantileverModel, BiasForcesMatchLagrangesEquationsOfTheKinematics) {
  VehicleParameters p = clamped_free_vehicle();
  const CantileverModel with_gravity(p);
  const Reference ref_gravity(p);
  p.g = 0;
  const CantileverModel without_gravity(p);
  const Reference ref(p);
  RandomState random;
  double worst_static = 0, worst_velocity = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const Vector6 x1 = random.configuration(), x2 = random.velocity();
    const Vector6 h_static = with_gravity.bias_forces(x1, Vector6::Zero());
    const double e_static = relative(h_static, ref_gravity.static_terms(x1));
    const Vector6 h_velocity =
        without_gravity.bias_forces(x1, x2) - without_gravity.bias_forces(x1, Vector6::Zero());
    const double e_velocity = relative(h_velocity, ref.velocity_terms(x1, x2));
    EXPECT_LT(e_static, 1e-12) << x1.transpose();
    EXPECT_LT(e_velocity, 1e-10) << x1.transpose() << " | " << x2.transpose();
    worst_static = std::max(worst_static, e_static);
    worst_velocity = std::max(worst_velocity, e_velocity);
  }
  std::printf("h: gravity and bending %.2e, velocity terms %.2e (max error / max |h_ref|)\n",
              worst_static, worst_velocity);
}

TEST(CantileverModel, EnergiesMatchTheKinematics) {
  const VehicleParameters p = clamped_free_vehicle();
  const CantileverModel model(p);
  const Reference ref(p);
  RandomState random;
  for (int trial = 0; trial < 4; ++trial) {
    const Vector6 x1 = random.configuration(), x2 = random.velocity();
    const double T = ref.kinetic(x1, x2), V = ref.potential(x1);
    EXPECT_NEAR(model.kinetic_energy(x1, x2), T, 1e-11 * std::abs(T));
    EXPECT_NEAR(model.potential_energy(x1), V, 1e-10 * (std::abs(V) + 1e3));
  }
}

TEST(CantileverModel, AccelerationsSolveTheEquationsOfMotion) {
  const VehicleParameters p = clamped_free_vehicle();
  const BoomModel model(p);
  RandomState random;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector6 x1 = random.configuration(), x2 = random.velocity();
    const Vector6 Q = 1e4 * random.velocity();
    const BoomModel::Terms t = model.terms(x1, x2);
    const Vector6 acc = model.accelerations(x1, x2, Q);
    const Vector6 rhs = Q - t.bias;
    EXPECT_LT((t.mass * acc - rhs).norm(), 1e-10 * rhs.norm());
    EXPECT_EQ(t.mass, model.mass_matrix(x1));
    EXPECT_EQ(t.bias, model.bias_forces(x1, x2));
  }
}

// Each mode's damping force at its frequency: c_i = 2 ζ_j √(K_ii (C_ii + M_j)).
TEST(CantileverModel, ModalDampingIsTheRequestedRatioOfEachMode) {
  VehicleParameters p = clamped_free_vehicle();
  p.damping = {0.02, 0.05};
  p.g = 0;
  const CantileverModel damped(p);
  p.damping = {0, 0};
  const CantileverModel undamped(p);
  const Vector6 x1 = Vector6::Zero();
  for (int k = kQ11; k <= kQ22; ++k) {
    const Vector6 v = Vector6::Unit(k);
    const double c = (damped.bias_forces(x1, v) - undamped.bias_forces(x1, v))[k];
    const CantileverBoom& b = damped.boom(k < kQ21 ? 1 : 2);
    const int i = (k - kQ11) % 2;
    const double modal_mass = b.C(i, i) + b.tip_mass;
    const double zeta = c / (2 * std::sqrt(b.K(i, i) * modal_mass));
    EXPECT_NEAR(zeta, k < kQ21 ? 0.02 : 0.05, 1e-14);
    EXPECT_NEAR(std::sqrt(b.K(i, i) / modal_mass), b.frequency[i], 1e-12 * b.frequency[i]);
  }
}

// A free swing: no control, no damping, gravity and initial deflections. T + V is conserved by
// the project's own integration (Adams at rtol 1e-11), to within its tolerance.
TEST(CantileverModel, AFreeSwingConservesEnergy) {
  Scenario s;
  s.vehicle = clamped_free_vehicle();
  s.controller.kind = ControllerKind::none;
  s.initial.x1 << 2.0, 0.5, 0.004, -0.0004, 0.006, 0.0003;
  s.initial.x2 << 0.3, -0.4, 0.02, 0.0, 0.05, -0.01;
  s.solver.duration = 3;
  s.solver.rtol = 1e-11;
  s.solver.atol = 1e-13;
  s.solver.method = IntegrationMethod::adams;
  auto traj = simulate(s);
  ASSERT_TRUE(traj) << traj.error().message;
  const BoomModel model(s.vehicle);
  const double e0 = traj->samples.front().energy;
  double worst = 0, scale = 0, deflection = 0;
  for (const Sample& sample : traj->samples) {
    worst = std::max(worst, std::abs(sample.energy - e0));
    scale = std::max(scale, model.kinetic_energy(sample.x1, sample.x2));
    deflection = std::max(deflection, std::abs(sample.x1[kQ21] + sample.x1[kQ22]));
  }
  std::printf(
      "free swing: max |E - E0| = %.3e J, max T = %.3e J, relative %.2e; "
      "boom 2 tip deflection up to %.4f m\n",
      worst, scale, worst / scale, deflection);
  EXPECT_GT(scale, 1e4);  // the booms fell and swung
  EXPECT_LT(worst / scale, 1e-8);
}

// Joint 1 turns by the angle of boom 1's tangent at its root, joint 2 by boom 2's at its root
// less boom 1's at its tip: measured here from the geometry (atan2 of the tangents), each
// family's own modes, at zero deflection where the small-slope joint angles are exact.
struct JointAngles {
  VehicleParameters p;
  Reference ref{p};
  double boom_slope_at(int boom, const Vector6& x1, double s) const {
    if (p.modes == ModeFamily::clamped_free) return ref.slope(boom, x1, s);
    const double l = ref.length(boom), k = kPi / l;
    const int first = boom == 1 ? kQ11 : kQ21;
    return x1[first] * k * std::cos(k * s) + x1[first + 1] * 2 * k * std::cos(2 * k * s);
  }
  double tangent_angle(int boom, const Vector6& x1, double s) const {
    const double th = x1[boom == 1 ? kTheta1 : kTheta2];
    const Eigen::Vector2d t = e(th) + boom_slope_at(boom, x1, s) * n(th);
    return std::atan2(t.y(), t.x());
  }
  double joint1(const Vector6& x1) const { return tangent_angle(1, x1, 0); }
  double joint2(const Vector6& x1) const {
    return tangent_angle(2, x1, 0) - tangent_angle(1, x1, p.l1);
  }
};

TEST(PinForces, DoTheVirtualWorkOfTheJointTorquesInBothFamilies) {
  RandomState random;
  for (ModeFamily family : {ModeFamily::clamped_free, ModeFamily::pinned_pinned}) {
    VehicleParameters p = clamped_free_vehicle();
    p.modes = family;
    const JointAngles joints{p};
    for (int trial = 0; trial < 10; ++trial) {
      Vector6 x1 = random.configuration();
      x1.tail<4>().setZero();
      const double tau1 = 3e4 * (trial + 1), tau2 = -1.7e4 * (trial - 4.5);
      const Vector6 Q = pin_forces(p, x1, tau1, tau2);
      const double eps = 1e-6;
      for (int k = 0; k < 6; ++k) {
        Vector6 d = Vector6::Zero();
        d[k] = eps;
        const double work = tau1 * (joints.joint1(x1 + d) - joints.joint1(x1 - d)) / (2 * eps) +
                            tau2 * (joints.joint2(x1 + d) - joints.joint2(x1 - d)) / (2 * eps);
        EXPECT_NEAR(Q[k], work, 1e-7 * (std::abs(tau1) + std::abs(tau2)))
            << to_string(family) << " coordinate " << k;
      }
    }
  }
  // Clamped-free: no modal force at the roots, −τ2 φ1i'(l1) at boom 1's tip.
  const VehicleParameters p = clamped_free_vehicle();
  const Vector6 Q = pin_forces(p, Vector6::Zero(), 1000, 400);
  EXPECT_EQ(Q[kTheta1], 600);
  EXPECT_EQ(Q[kTheta2], 400);
  EXPECT_EQ(Q[kQ11], -400 * cantilever_boom(p, 1).tip_slope[0]);
  EXPECT_EQ(Q[kQ12], -400 * cantilever_boom(p, 1).tip_slope[1]);
  EXPECT_EQ(Q[kQ21], 0);
  EXPECT_EQ(Q[kQ22], 0);
}

TEST(CantileverGeometry, PlatformAndDeflectionFollowTheKinematics) {
  const VehicleParameters p = clamped_free_vehicle();
  const Reference ref(p);
  RandomState random;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector6 x1 = random.configuration();
    const Eigen::Vector2d platform = platform_position(p, x1);
    EXPECT_LT((platform - ref.position(2, x1, p.l2)).norm(), 1e-12);
    for (int boom : {1, 2}) {
      for (double f : {0.0, 0.3, 0.77, 1.0}) {
        const double s = f * ref.length(boom);
        EXPECT_NEAR(boom_deflection(p, boom, x1, s), ref.w(boom, x1, s), 1e-14);
        EXPECT_NEAR(boom_slope(p, boom, x1, s), ref.slope(boom, x1, s), 1e-14);
      }
    }
  }
  // Pinned-pinned: the rigid kinematics, whatever the deflections.
  VehicleParameters pinned;
  const Vector6 x1 = random.configuration();
  EXPECT_EQ(platform_position(pinned, x1), platform_position(pinned, x1[kTheta1], x1[kTheta2]));
}

// The cheap bound of deflection_past must use each mode's largest value along the boom: boom 1's
// second mode, normalised at the tip, bows 5.2 times as far inside the boom.
TEST(CantileverGeometry, DeflectionPastSeesTheSecondModesInteriorPeak) {
  const VehicleParameters p = clamped_free_vehicle();
  Vector6 x1 = Vector6::Zero();
  x1[kQ12] = 0.2;  // |q11| + |q12| = 0.2 m < 0.1 l1 = 0.75 m, but the peak is about 1.05 m
  const auto past = deflection_past(p, 1, 0.1, x1);
  ASSERT_TRUE(past.has_value());
  EXPECT_NEAR(past->value, 0.2 * cantilever_boom(p, 1).mode_peak[1], 1e-12);
  EXPECT_EQ(past->value, peak_boom_deflection(p, 1, x1).value);
  x1[kQ12] = 0.1;
  EXPECT_FALSE(deflection_past(p, 1, 0.1, x1).has_value());
}

TEST(CantileverParameters, OnlyTheFullModelTakesClampedFreeModes) {
  VehicleParameters p = clamped_free_vehicle();
  EXPECT_EQ(check_parameters(p), "");
  for (ModelVariant m : {ModelVariant::paper, ModelVariant::consistent}) {
    p.model = m;
    const std::string why = check_parameters(p);
    EXPECT_NE(why.find("modes"), std::string::npos) << why;
    EXPECT_NE(why.find("model"), std::string::npos) << why;
    EXPECT_NE(why.find("clamped-free"), std::string::npos) << why;
  }
  EXPECT_EQ(to_string(ModeFamily::clamped_free), std::string("clamped-free"));
  EXPECT_EQ(enum_from_name<ModeFamily>("pinned-pinned"), ModeFamily::pinned_pinned);
}

// A joints-only PD holding a pose (torques at the pins, heavy modal damping so that the booms
// come to rest) sags each cantilever boom as Euler-Bernoulli beam theory says: boom 2 under its
// weight and the load's at its tip, boom 1 under its weight, the force of boom 2 and the load at
// its tip, and the moment -τ2 the joint-2 motor reacts on it (τ2 holding boom 2 up). The
// platform's sway is δ1 n1 + δ2 n2 (boom 2 is clamped at θ2 whatever boom 1's tip slope). The
// tolerance is the two-mode truncation, measured (below). Without the pins' modal reaction
// -τ2 φ1i'(l1) the sag would be the beam's without the tip moment, far outside it.
// Soft clamped-free booms (2.0 and 1.37 Hz with what they carry) under a joints-only PD, torques
// at the pins read at the pins, with modal damping ζ.
Scenario pin_driven_pd(double damping) {
  Scenario s;
  VehicleParameters& p = s.vehicle;
  p.model = ModelVariant::full;
  p.modes = ModeFamily::clamped_free;
  p.EI1 = 2e7;
  p.EI2 = 5e6;
  p.damping = {damping, damping};
  s.controller.model = p;
  s.controller.kind = ControllerKind::pd;
  s.controller.actuation = Actuation::joints;
  s.controller.torque_map = TorqueMap::pins;
  s.sensors.joint_angle = JointAngle::root_tangent;
  pd_gains(s.controller, s.controller.model, s.initial.x1.head<2>());
  return s;
}

// Euler-Bernoulli's static tip deflections of the booms held at θ1, θ2 with p's load: boom 2 a
// cantilever under its weight and the load; boom 1 under its weight, the tip force and the tip
// moment the joint-2 motor reacts on it. The tolerances are the two-mode truncation's.
struct BeamSag {
  double delta1 = 0, delta2 = 0, without_moment = 0, tolerance1 = 0, tolerance2 = 0;
  Eigen::Vector2d sway = Eigen::Vector2d::Zero();  // delta1 n1 + delta2 n2
};

BeamSag beam_sag(const VehicleParameters& p, double t1, double t2) {
  const double g = p.g;
  const Eigen::Vector2d n1(-std::sin(t1), std::cos(t1)), n2(-std::sin(t2), std::cos(t2));
  // Boom 2: its weight and the load's, each across the boom (their components along n2).
  const double w2 = -p.m2 / p.l2 * g * std::cos(t2), f2 = -p.load * g * std::cos(t2);
  const double delta2 = w2 * std::pow(p.l2, 4) / (8 * p.EI2) + f2 * std::pow(p.l2, 3) / (3 * p.EI2);
  // The motor at joint 2 holds boom 2 and the load about the knuckle, each weight at its bent
  // place s e2 + w2(s) n2 (the beam's curve w2 = w s²(6L² − 4Ls + s²)/24EI + f s²(3L − s)/6EI,
  // whose integral is w L⁵/20EI + f L⁴/8EI).
  const double bent = w2 * std::pow(p.l2, 5) / (20 * p.EI2) + f2 * std::pow(p.l2, 4) / (8 * p.EI2);
  const double tau2 = g * (p.m2 * p.l2 / 2 * std::cos(t2) - p.m2 / p.l2 * bent * std::sin(t2) +
                           p.load * (p.l2 * std::cos(t2) - delta2 * std::sin(t2)));
  const double w1 = -p.m1 / p.l1 * g * std::cos(t1), f1 = -(p.m2 + p.load) * g * std::cos(t1);
  const double uniform1 = w1 * std::pow(p.l1, 4) / (8 * p.EI1);
  const double force1 = f1 * std::pow(p.l1, 3) / (3 * p.EI1);
  const double moment1 = -tau2 * p.l1 * p.l1 / (2 * p.EI1);
  BeamSag out;
  out.without_moment = uniform1 + force1;
  out.delta1 = out.without_moment + moment1;
  out.delta2 = delta2;
  out.sway = out.delta1 * n1 + delta2 * n2;
  // Two cantilever modes carry a tip force or a uniform load to 4e-5 of the beam's tip deflection
  // and a tip moment to 2e-3 (Ritz with these modes, measured): the tolerance is 3e-3 of each
  // load's share.
  out.tolerance1 = 3e-3 * (std::abs(uniform1) + std::abs(force1) + std::abs(moment1));
  out.tolerance2 = 3e-3 * (std::abs(w2 * std::pow(p.l2, 4) / (8 * p.EI2)) +
                           std::abs(f2 * std::pow(p.l2, 3) / (3 * p.EI2)));
  return out;
}

// A pose held by the pin-driven PD from the initial state (the booms straight).
Scenario held_pose(double duration) {
  Scenario s = pin_driven_pd(0.7);
  s.reference.set_kind(ReferenceKind::ramp);
  Ramp& hold = std::get<Ramp>(s.reference.form);
  hold.theta1 = s.initial.x1[kTheta1];
  hold.theta2 = s.initial.x1[kTheta2];
  hold.theta1_rate = hold.theta2_rate = 0;
  s.solver.duration = duration;
  return s;
}

void expect_beam_sag(const VehicleParameters& p, const Sample& end) {
  const BeamSag beam = beam_sag(p, end.x1[kTheta1], end.x1[kTheta2]);
  std::printf(
      "load %g kg: tip deflections: model %.6g, %.6g m; beam %.6g, %.6g m (without the "
      "moment %.6g)\n",
      p.load, end.tip[0], end.tip[1], beam.delta1, beam.delta2, beam.without_moment);
  EXPECT_NEAR(end.tip[0], beam.delta1, beam.tolerance1);
  EXPECT_NEAR(end.tip[1], beam.delta2, beam.tolerance2);
  EXPECT_LT((end.sway - beam.sway).norm(), std::hypot(beam.tolerance1, beam.tolerance2));
  EXPECT_GT(std::abs(beam.without_moment - beam.delta1), 10 * beam.tolerance1);  // can fail
}

TEST(CantileverModel, AJointsOnlyHoldSagsTheBoomsAsBeamTheorySays) {
  const Scenario s = held_pose(15);
  const auto traj = simulate(s);
  ASSERT_TRUE(traj) << traj.error().message;
  const Sample& end = traj->samples.back();
  ASSERT_LT(end.x2.norm(), 1e-7);  // at rest
  expect_beam_sag(s.vehicle, end);
}

// static_deflection ([initial] deflection = "static"): at the angles where the held pose's run
// comes to rest, the q's that run ends with (the same equations at rest, to what its last
// velocities leave: 1e-7 m/s at the booms' 2.7 rad/s or more), and so Euler-Bernoulli's sag within
// the two-mode tolerance; with the chord map (no modal reaction at the pins) boom 1 sags as the
// beam without the tip moment.
TEST(CantileverModel, TheStaticDeflectionIsWhereTheHeldBoomsComeToRest) {
  const Scenario s = held_pose(15);
  const VehicleParameters& p = s.vehicle;
  const auto traj = simulate(s);
  ASSERT_TRUE(traj) << traj.error().message;
  const Sample& end = traj->samples.back();
  ASSERT_LT(end.x2.norm(), 1e-7);  // at rest
  Vector6 straight = end.x1;
  straight.tail<4>().setZero();
  const Vector6 x = static_deflection(p, straight, true);
  EXPECT_EQ(x.head<2>(), end.x1.head<2>());
  std::printf("static q %.9g %.9g %.9g %.9g; the run's rest %.9g %.9g %.9g %.9g\n", x[2], x[3],
              x[4], x[5], end.x1[2], end.x1[3], end.x1[4], end.x1[5]);
  EXPECT_LT((x.tail<4>() - end.x1.tail<4>()).norm(), 1e-7);
  Sample rest = end;
  rest.x1 = x;
  rest.tip = {x[2] + x[3], x[4] + x[5]};
  rest.sway = platform_position(p, x) - platform_position(p, x[kTheta1], x[kTheta2]);
  expect_beam_sag(p, rest);
  const Vector6 chord = static_deflection(p, straight, false);
  const BeamSag beam = beam_sag(p, x[kTheta1], x[kTheta2]);
  EXPECT_NEAR(chord[2] + chord[3], beam.without_moment, beam.tolerance1);
}

// A payload step on clamped-free booms (150 -> 650 kg at 0.5 s, while the booms sag from
// straight): the plant goes on in the cantilever modes of the new tip masses (M1 = m2 + load,
// M2 = load), so that held at rest the booms sag as beam theory says with the new load; at the
// step the modal coordinates are carried into the new modes, each boom's tip deflection and
// velocity exactly (the platform does not jump), the shape along the boom as the tip-constrained
// least-squares fit: no farther from the deflection before the step than keeping the q's.
TEST(CantileverModel, APayloadStepCarriesTheDeflectionIntoTheNewLoadsModes) {
  const Scenario until = held_pose(0.5);
  Scenario stepped = held_pose(15);
  stepped.disturbance.payload_steps = {{0.5, 650.0}};
  const auto a = simulate(until), b = simulate(stepped);
  ASSERT_TRUE(a && b);
  const Sample& pre = a->samples.back();
  const auto at = std::find_if(b->samples.begin(), b->samples.end(),
                               [](const Sample& x) { return x.t >= 0.5 - 1e-12; });
  ASSERT_NE(at, b->samples.end());
  const Sample& post = *at;
  ASSERT_DOUBLE_EQ(pre.t, 0.5);
  ASSERT_DOUBLE_EQ(post.t, 0.5);
  ASSERT_EQ(post.load, 650.0);
  // Before the step both runs are the same run.
  const auto before = std::prev(at);
  const auto same = std::find_if(a->samples.begin(), a->samples.end(),
                                 [&](const Sample& x) { return x.t == before->t; });
  ASSERT_NE(same, a->samples.end());
  EXPECT_EQ(same->x1, before->x1);
  VehicleParameters heavy = stepped.vehicle;
  heavy.load = 650;
  EXPECT_EQ(post.x1.head<2>(), pre.x1.head<2>());
  EXPECT_EQ(post.x2.head<2>(), pre.x2.head<2>());
  for (int boom = 1; boom <= 2; ++boom) {
    const int k = boom == 1 ? 2 : 4;
    const CantileverBoom old_modes = cantilever_boom(stepped.vehicle, boom);
    const CantileverBoom new_modes = cantilever_boom(heavy, boom);
    const Eigen::Vector2d q = pre.x1.segment<2>(k), q_new = post.x1.segment<2>(k);
    const double tip = q.sum();
    EXPECT_NEAR(q_new.sum(), tip, 1e-15 + 1e-14 * std::abs(tip)) << boom;
    EXPECT_NEAR(post.x2.segment<2>(k).sum(), pre.x2.segment<2>(k).sum(), 1e-14) << boom;
    EXPECT_LT((q_new - modal_map(old_modes, new_modes) * q).norm(), 1e-14) << boom;
    // The misfit along the boom, ∫ (w_after − w_before)² ds (Simpson, 2000 intervals).
    const double l = old_modes.length;
    const auto misfit = [&](const Eigen::Vector2d& carried) {
      double sum = 0;
      for (int i = 0; i <= 2000; ++i) {
        const double s = l * i / 2000.0, w = i == 0 || i == 2000 ? 1 : (i % 2 ? 4 : 2);
        const double d = new_modes.deflection(carried, s) - old_modes.deflection(q, s);
        sum += w * d * d;
      }
      return std::sqrt(sum * l / 6000.0 / l);  // RMS over the boom
    };
    const double mapped = misfit(q_new), kept = misfit(q);
    std::printf(
        "boom %d at the step: tip %.6g m; RMS change of w(s): carried %.3g m, q kept %.3g m\n",
        boom, tip, mapped, kept);
    EXPECT_LE(mapped, kept * (1 + 1e-9)) << boom;
    EXPECT_LT(mapped, 0.05 * std::abs(tip)) << boom;
  }
  // The energy booked at the step: the load's own, ½ Δm |v_p|² + Δm g y_p, and what the change
  // of basis adds (the shape's bending and kinetic energy in the new modes), printed.
  ASSERT_EQ(b->payload_changes.size(), 1u);
  const PayloadChange& change = b->payload_changes[0];
  const double dm = 650.0 - stepped.vehicle.load;
  const double own = 0.5 * dm * platform_velocity(stepped.vehicle, post.x1, post.x2).squaredNorm() +
                     dm * stepped.vehicle.g * post.platform.y();
  std::printf("energy at the step: %.8g J booked, the load's own %.8g J, the basis %.3g J\n",
              change.energy_after - change.energy_before, own,
              change.energy_after - change.energy_before - own);
  const Sample& end = b->samples.back();
  ASSERT_LT(end.x2.norm(), 1e-7);  // at rest
  expect_beam_sag(heavy, end);
}

// The pins' work balance in a controlled move: the motors' work on their joints' angles,
// τ1 on α1 = θ1 and τ2 on α2 = θ2 − θ1 − w1'(l1) (τ2 = Q2, τ1 = Q1 + Q2 of the applied forces),
// integrated over the run (Simpson on 0.1 ms samples), is the change of T + V (no damping,
// no wind): the pins' modal reactions do exactly the work the modes take.
TEST(PinForces, TheMotorsWorkOnTheirJointAnglesIsTheEnergyTheBoomsGain) {
  Scenario s = pin_driven_pd(0);
  const VehicleParameters& p = s.vehicle;
  s.reference.set_kind(ReferenceKind::quintic);
  auto& move = std::get<Quintic>(s.reference.form);
  move.theta1_start = move.theta1_end = s.initial.x1[kTheta1];
  move.theta2_start = s.initial.x1[kTheta2];
  move.theta2_end = move.theta2_start + 0.3;
  move.start_time = 0.2;
  move.end_time = 1.5;
  s.solver.duration = 2;
  s.solver.sample_interval = 1e-4;
  s.solver.rtol = 1e-10;
  s.solver.atol = 1e-12;
  const auto traj = simulate(s);
  ASSERT_TRUE(traj) << traj.error().message;
  const CantileverBoom boom1 = cantilever_boom(p, 1);
  auto alpha_rates = [&](const Sample& x) {
    const double slope = boom1.tip_slope.dot(x.x2.segment<2>(kQ11));
    return Eigen::Vector2d(x.x2[kTheta1], x.x2[kTheta2] - x.x2[kTheta1] - slope);
  };
  auto power = [&](const Sample& x) {
    const Eigen::Vector2d tau(x.Q[kTheta1] + x.Q[kTheta2], x.Q[kTheta2]);
    return tau.dot(alpha_rates(x));
  };
  // Simpson's rule on the uniform samples (an even number of intervals).
  const std::vector<Sample>& x = traj->samples;
  ASSERT_EQ(x.size() % 2, 1u);
  double work = 0, scale = 0;
  for (std::size_t k = 0; k + 2 < x.size(); k += 2) {
    const double h = (x[k + 2].t - x[k].t) / 6;
    work += h * (power(x[k]) + 4 * power(x[k + 1]) + power(x[k + 2]));
    scale +=
        h * (std::abs(power(x[k])) + 4 * std::abs(power(x[k + 1])) + std::abs(power(x[k + 2])));
  }
  const double gained = traj->samples.back().energy - traj->samples.front().energy;
  std::printf("pin work %.9g J, energy gained %.9g J, |work| %.6g J\n", work, gained, scale);
  EXPECT_NEAR(work, gained, 1e-6 * scale);
  EXPECT_GT(scale, 1e3);  // the motors did work
  // The knuckle's bend is in it: τ2's work on θ2 − θ1 alone misses what the modes took.
  double chord_work = 0;
  for (std::size_t k = 0; k + 2 < x.size(); k += 2) {
    auto chord_power = [](const Sample& y) {
      return (y.Q[kTheta1] + y.Q[kTheta2]) * y.x2[kTheta1] +
             y.Q[kTheta2] * (y.x2[kTheta2] - y.x2[kTheta1]);
    };
    chord_work += (x[k + 2].t - x[k].t) / 6 *
                  (chord_power(x[k]) + 4 * chord_power(x[k + 1]) + chord_power(x[k + 2]));
  }
  EXPECT_GT(std::abs(chord_work - gained), 100 * 1e-6 * scale);
}

}  // namespace
}  // namespace boomsim::sim
