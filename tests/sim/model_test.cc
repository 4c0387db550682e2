// Tests sim/model.cc: M̄ positive definite, the full model against finite differences of its own
// kinetic and potential energy (derived again here from the kinematics), the paper's matrices.
#include "sim/model.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace boomsim::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// An independent derivation: material points of the two booms and their velocities written from
// the kinematics (beam 1 pinned at the origin, beam 2 at beam 1's tip, modes sin(iπs/l)), energy
// by composite Simpson quadrature along each boom.
struct Kinematics {
  VehicleParameters p;

  static Eigen::Vector2d e(double th) { return {std::cos(th), std::sin(th)}; }
  static Eigen::Vector2d n(double th) { return {-std::sin(th), std::cos(th)}; }
  static double phi(int i, double s, double l) { return std::sin(i * kPi * s / l); }

  double w(int boom, const Vector6& v, double s) const {
    const double l = boom == 1 ? p.l1 : p.l2;
    const int k = boom == 1 ? 2 : 4;
    return v[k] * phi(1, s, l) + v[k + 1] * phi(2, s, l);
  }
  Eigen::Vector2d velocity(int boom, const Vector6& x1, const Vector6& x2, double s) const {
    const double t1 = x1[0], t2 = x1[1];
    if (boom == 1) {
      return x2[0] * (s * n(t1) - w(1, x1, s) * e(t1)) + w(1, x2, s) * n(t1);
    }
    return x2[0] * p.l1 * n(t1) + x2[1] * (s * n(t2) - w(2, x1, s) * e(t2)) + w(2, x2, s) * n(t2);
  }
  Eigen::Vector2d position(int boom, const Vector6& x1, double s) const {
    if (boom == 1) return s * e(x1[0]) + w(1, x1, s) * n(x1[0]);
    return p.l1 * e(x1[0]) + s * e(x1[1]) + w(2, x1, s) * n(x1[1]);
  }
  template <class F>
  static double simpson(F f, double l) {
    const int n = 400;
    const double h = l / n;
    double sum = f(0) + f(l);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * f(i * h);
    return sum * h / 3;
  }
  double kinetic(const Vector6& x1, const Vector6& x2) const {
    double T = 0;
    for (int boom : {1, 2}) {
      const double l = boom == 1 ? p.l1 : p.l2, rho = (boom == 1 ? p.m1 : p.m2) / l;
      T +=
          0.5 * rho * simpson([&](double s) { return velocity(boom, x1, x2, s).squaredNorm(); }, l);
    }
    return T + 0.5 * p.load * velocity(2, x1, x2, p.l2).squaredNorm();
  }
  double potential(const Vector6& x1) const {
    double P = p.load * p.g * position(2, x1, p.l2).y();
    for (int boom : {1, 2}) {
      const double l = boom == 1 ? p.l1 : p.l2, rho = (boom == 1 ? p.m1 : p.m2) / l;
      const double EI = boom == 1 ? p.EI1 : p.EI2;
      const int k = boom == 1 ? 2 : 4;
      P += rho * p.g * simpson([&](double s) { return position(boom, x1, s).y(); }, l);
      auto curvature = [&](double s) {
        return -x1[k] * std::pow(kPi / l, 2) * phi(1, s, l) -
               x1[k + 1] * std::pow(2 * kPi / l, 2) * phi(2, s, l);
      };
      P += 0.5 * EI * simpson([&](double s) { return curvature(s) * curvature(s); }, l);
    }
    return P;
  }
  Matrix6 mass(const Vector6& x1) const {
    Matrix6 M;
    const Matrix6 I = Matrix6::Identity();
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        M(i, j) = kinetic(x1, I.col(i) + I.col(j)) - kinetic(x1, I.col(i)) - kinetic(x1, I.col(j));
      }
    }
    return M;  // polarization: T is exactly quadratic in x2
  }
  // h = Ṁ x2 − ∂T/∂x1 + ∂P/∂x1 from Lagrange's equations, by central differences.
  Vector6 bias(const Vector6& x1, const Vector6& x2) const {
    const double eps = 1e-6;
    Vector6 h = (mass(x1 + eps * x2) * x2 - mass(x1 - eps * x2) * x2) / (2 * eps);
    for (int k = 0; k < 6; ++k) {
      Vector6 d = Vector6::Zero();
      d[k] = eps;
      h[k] += -(kinetic(x1 + d, x2) - kinetic(x1 - d, x2)) / (2 * eps) +
              (potential(x1 + d) - potential(x1 - d)) / (2 * eps);
    }
    return h;
  }
};

struct RandomState {
  std::mt19937 rng{12345};
  Vector6 configuration() {
    std::uniform_real_distribution<double> angle(-kPi, kPi), q(-0.05, 0.05);
    return (Vector6() << angle(rng), angle(rng), q(rng), q(rng), q(rng), q(rng)).finished();
  }
  Vector6 velocity() {
    std::uniform_real_distribution<double> rate(-1, 1), qdot(-0.5, 0.5);
    return (Vector6() << rate(rng), rate(rng), qdot(rng), qdot(rng), qdot(rng), qdot(rng))
        .finished();
  }
};

VehicleParameters with_model(ModelVariant m) {
  VehicleParameters p;
  p.model = m;
  return p;
}

TEST(MassMatrix, IsSymmetricPositiveDefiniteOverRandomConfigurations) {
  RandomState random;
  for (ModelVariant m : {ModelVariant::paper, ModelVariant::consistent, ModelVariant::full}) {
    for (int trial = 0; trial < 500; ++trial) {
      const Matrix6 M = BoomModel(with_model(m)).mass_matrix(random.configuration());
      EXPECT_EQ((M - M.transpose()).norm(), 0.0);
      const Eigen::SelfAdjointEigenSolver<Matrix6> eig(M);
      EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-6 * eig.eigenvalues().maxCoeff())
          << to_string(m) << " trial " << trial;
    }
  }
}

TEST(FullModel, MassMatrixMatchesKineticEnergyOfTheKinematics) {
  const Kinematics kin{with_model(ModelVariant::full)};
  RandomState random;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector6 x1 = random.configuration();
    const Matrix6 expected = kin.mass(x1);
    const Matrix6 actual = BoomModel(kin.p).mass_matrix(x1);
    EXPECT_LT((actual - expected).norm(), 1e-9 * expected.norm()) << "trial " << trial;
  }
}

TEST(FullModel, BiasForcesMatchLagrangesEquationsByFiniteDifferences) {
  const Kinematics kin{with_model(ModelVariant::full)};
  RandomState random;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector6 x1 = random.configuration(), x2 = random.velocity();
    const Vector6 expected = kin.bias(x1, x2);
    const Vector6 actual = BoomModel(kin.p).bias_forces(x1, x2);
    for (int k = 0; k < 6; ++k) {
      // Central differences of energies of order 1e5 J with step 1e-6: ~1e-4 N absolute noise.
      EXPECT_NEAR(actual[k], expected[k], 1e-3 + 1e-8 * std::abs(expected[k]))
          << "coordinate " << kCoordinateNames[k] << " trial " << trial;
    }
  }
}

TEST(FullModel, EnergiesMatchTheKinematics) {
  const Kinematics kin{with_model(ModelVariant::full)};
  RandomState random;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector6 x1 = random.configuration(), x2 = random.velocity();
    EXPECT_NEAR(BoomModel(kin.p).kinetic_energy(x1, x2), kin.kinetic(x1, x2),
                1e-9 * kin.kinetic(x1, x2));
    EXPECT_NEAR(BoomModel(kin.p).potential_energy(x1), kin.potential(x1),
                1e-6 * std::abs(kin.potential(x1)) + 1e-6);
  }
}

// The paper's model is the full one with the q-dependent terms and modal gravity dropped: at
// q = 0 the mass matrices agree, and at rest so do the joint gravity torques.
TEST(PaperModel, AgreesWithTheFullModelAtZeroDeflection) {
  RandomState random;
  for (int trial = 0; trial < 50; ++trial) {
    Vector6 x1 = random.configuration();
    x1.tail<4>().setZero();
    const VehicleParameters paper = with_model(ModelVariant::paper);
    const VehicleParameters full = with_model(ModelVariant::full);
    EXPECT_LT((BoomModel(paper).mass_matrix(x1) - BoomModel(full).mass_matrix(x1)).norm(), 1e-9);
    const Vector6 rest = Vector6::Zero();
    EXPECT_NEAR(BoomModel(paper).bias_forces(x1, rest)[kTheta1],
                BoomModel(full).bias_forces(x1, rest)[kTheta1], 1e-7);
    EXPECT_NEAR(BoomModel(paper).bias_forces(x1, rest)[kTheta2],
                BoomModel(full).bias_forces(x1, rest)[kTheta2], 1e-7);
  }
}

TEST(PaperModel, DiffersFromConsistentOnlyWhereTheErrataSay) {
  const Vector6 x1 = (Vector6() << 2.0, 0.5, 0.01, 0, 0.02, 0).finished();
  Vector6 x2 = Vector6::Zero();
  x2[kTheta1] = 0.7;
  const Vector6 paper = BoomModel(with_model(ModelVariant::paper)).bias_forces(x1, x2);
  const Vector6 consistent = BoomModel(with_model(ModelVariant::consistent)).bias_forces(x1, x2);
  // Only θ̇1 ≠ 0: U21 differs (θ2 equation), R1's velocity term needs q̇21 (zero here).
  EXPECT_NEAR(paper[kTheta1], consistent[kTheta1], 1e-9);
  const VehicleParameters p;
  const double expected_gap = 0.5 * p.load * p.l1 * p.l2 * std::sin(2.0 - 0.5) * 0.7 * 0.7;
  EXPECT_NEAR(consistent[kTheta2] - paper[kTheta2], -expected_gap, 1e-9);
}

TEST(ModalDamping, GivesTheRequestedDampingRatioPerBoom) {
  VehicleParameters p;
  p.damping = {0.02, 0.05};
  const Vector6 x1 = Vector6::Zero();
  const Eigen::Vector4d k = modal_stiffness(p), m = modal_mass(p);
  for (int i = 0; i < 4; ++i) {
    Vector6 x2 = Vector6::Zero();
    x2[kQ11 + i] = 1.0;
    VehicleParameters undamped = p;
    undamped.damping = {0, 0};
    const double c = BoomModel(p).bias_forces(x1, x2)[kQ11 + i] -
                     BoomModel(undamped).bias_forces(x1, x2)[kQ11 + i];
    EXPECT_NEAR(c / (2 * std::sqrt(k[i] * m[i])), p.damping[i / 2], 1e-12);
  }
}

TEST(ModalFrequencies, MatchTheEulerBernoulliPinnedPinnedBeam) {
  const VehicleParameters p;
  // ω_i = (iπ/l)² sqrt(EI/ρ) for a pinned-pinned Euler-Bernoulli beam.
  const double rho1 = p.m1 / p.l1, rho2 = p.m2 / p.l2;
  const Eigen::Vector4d w = modal_frequencies(p);
  EXPECT_NEAR(w[0], std::pow(kPi / p.l1, 2) * std::sqrt(p.EI1 / rho1), 1e-9 * w[0]);
  EXPECT_NEAR(w[1], std::pow(2 * kPi / p.l1, 2) * std::sqrt(p.EI1 / rho1), 1e-9 * w[1]);
  EXPECT_NEAR(w[2], std::pow(kPi / p.l2, 2) * std::sqrt(p.EI2 / rho2), 1e-9 * w[2]);
  EXPECT_NEAR(w[3], std::pow(2 * kPi / p.l2, 2) * std::sqrt(p.EI2 / rho2), 1e-9 * w[3]);
}

TEST(Geometry, PlatformAndDeflectionFollowTheKinematics) {
  const Kinematics kin{VehicleParameters{}};
  const Vector6 x1 = (Vector6() << 2.0, 0.4, 0.01, -0.003, 0.02, 0.001).finished();
  const Eigen::Vector2d tip = kin.position(2, x1, kin.p.l2);
  EXPECT_LT((platform_position(kin.p, x1[0], x1[1]) - tip).norm(), 1e-12);
  for (double s : {0.0, 1.0, 3.3, 7.5}) {
    EXPECT_NEAR(boom_deflection(kin.p, 1, x1, s), kin.w(1, x1, s), 1e-15);
  }
  EXPECT_NEAR(boom_deflection(kin.p, 2, x1, kin.p.l2), 0.0, 1e-15);
}

TEST(Geometry, TheSlopeIsTheDerivativeOfTheDeflection) {
  const VehicleParameters p;
  const Vector6 x1 = (Vector6() << 2.0, 0.4, 0.01, -0.003, 0.02, 0.001).finished();
  const double h = 1e-5;
  for (int boom : {1, 2}) {
    for (double s : {0.0, 1.0, 3.3, 6.0}) {
      const double central =
          (boom_deflection(p, boom, x1, s + h) - boom_deflection(p, boom, x1, s - h)) / (2 * h);
      EXPECT_NEAR(boom_slope(p, boom, x1, s), central, 1e-9);
    }
  }
}

// The closed-form peak against a fine search along the boom (10^5 points): equal to within the
// search's own resolution, and never below it.
TEST(Geometry, ThePeakDeflectionIsTheMaximumAlongTheBoom) {
  const VehicleParameters p;
  RandomState random;
  for (int trial = 0; trial < 200; ++trial) {
    Vector6 x1 = random.configuration();
    if (trial % 5 == 0) x1[kQ12] = 0;  // one mode alone
    if (trial % 7 == 0) x1[kQ11] = 0;
    for (int boom : {1, 2}) {
      const double l = boom == 1 ? p.l1 : p.l2;
      double best = 0;
      for (int i = 0; i <= 100000; ++i) {
        best = std::max(best, std::abs(boom_deflection(p, boom, x1, l * i / 100000)));
      }
      const DeflectionPeak peak = peak_boom_deflection(p, boom, x1);
      EXPECT_GE(peak.value, best * (1 - 1e-12));
      EXPECT_NEAR(peak.value, best, 1e-8 * (best + 1e-30));
      EXPECT_NEAR(std::abs(boom_deflection(p, boom, x1, peak.at_s)), peak.value, 1e-15);
      EXPECT_GE(peak.at_s, 0.0);
      EXPECT_LE(peak.at_s, l);
    }
  }
}

}  // namespace
}  // namespace boomsim::sim

namespace boomsim::sim {
namespace {

TEST(Accelerations, TheBlockSolveMatchesAGeneralSolveOfTheMassMatrix) {
  RandomState random;
  for (ModelVariant m : {ModelVariant::paper, ModelVariant::full}) {
    const BoomModel model(with_model(m));
    for (int trial = 0; trial < 100; ++trial) {
      const Vector6 x1 = random.configuration(), x2 = random.velocity();
      const Vector6 Q = 1e5 * random.velocity();
      const Vector6 expected =
          model.mass_matrix(x1).fullPivLu().solve(Q - model.bias_forces(x1, x2));
      EXPECT_LT((model.accelerations(x1, x2, Q) - expected).norm(), 1e-9 * expected.norm());
    }
  }
}

}  // namespace
}  // namespace boomsim::sim
