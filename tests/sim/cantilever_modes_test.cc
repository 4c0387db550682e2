// Tests sim/cantilever_modes.cc: the frequency equation's roots against published values and
// limits, the modes' orthogonality, the modal integrals against closed forms and a finer rule,
// the peak search, and prints the default vehicle's mode table (docs/MODEL.md).
#include "sim/cantilever_modes.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include <gtest/gtest.h>

namespace boomsim::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// The unscaled frequency equation, written directly.
double frequency_equation(double x, double mu) {
  return 1 + std::cos(x) * std::cosh(x) +
         mu * x * (std::cos(x) * std::sinh(x) - std::sin(x) * std::cosh(x));
}

// Published to four decimals: the clamped-free beam's 1.8751, 4.6941, 7.8548 (Blevins, Formulas
// for Natural Frequency and Mode Shape, gives 1.87510407, 4.69409113, 7.85475744) and, with a tip
// mass equal to the beam's, 1.2479 (the value issue 26 quotes).
TEST(CantileverRoots, MatchThePublishedValues) {
  EXPECT_NEAR(cantilever_root(1, 0), 1.8751, 1e-4);
  EXPECT_NEAR(cantilever_root(2, 0), 4.6941, 1e-4);
  EXPECT_NEAR(cantilever_root(3, 0), 7.8548, 1e-4);
  EXPECT_NEAR(cantilever_root(1, 1), 1.2479, 1e-4);
  // Known to more digits for μ = 0.
  EXPECT_NEAR(cantilever_root(1, 0), 1.875104068711961, 1e-13);
  EXPECT_NEAR(cantilever_root(2, 0), 4.694091132974175, 1e-13);
  EXPECT_NEAR(cantilever_root(3, 0), 7.854757438237613, 1e-13);
}

// Each root satisfies the unscaled equation to rounding, relative to the size of its terms.
TEST(CantileverRoots, SolveTheEquationForEveryTipMass) {
  for (double mu : {0.0, 1e-3, 0.27, 1.0, 1.08, 10.0, 1e3, 1e6, 1e9}) {
    double previous = 0;
    for (int k = 1; k <= 3; ++k) {
      const double x = cantilever_root(k, mu);
      const double scale = 1 + std::cosh(x) * (1 + mu * x);
      EXPECT_LT(std::abs(frequency_equation(x, mu)) / scale, 1e-14) << "mu " << mu << " k " << k;
      EXPECT_GT(x, previous);
      previous = x;
    }
  }
}

// A heavy tip mass: the first mode is the massless spring 3EI/l³ carrying M plus Rayleigh's
// 33/140 of the boom's mass, λ1⁴ ≈ 3/(μ + 33/140); the second tends to the clamped-pinned beam's
// root of tan λ = tanh λ, 3.926602312047919.
TEST(CantileverRoots, ApproachTheHeavyTipMassLimits) {
  for (double mu : {1e3, 1e6}) {
    const double rayleigh = std::pow(3 / (mu + 33.0 / 140), 0.25);
    std::printf("mu %g: lambda1 %.15g (Rayleigh %.15g), lambda2 %.15g\n", mu,
                cantilever_root(1, mu), rayleigh, cantilever_root(2, mu));
    EXPECT_NEAR(cantilever_root(1, mu) / rayleigh, 1, 1e-6 / mu) << mu;
    EXPECT_NEAR(cantilever_root(2, mu), 3.926602312047919, 2.0 / mu) << mu;
  }
  EXPECT_LT(cantilever_root(1, 1e3), cantilever_root(1, 1));
}

double tip_mass_inner(const CantileverBoom& b, int i, int k) {
  return b.C(i, k) + b.tip_mass * b.modes[i].value(b.length) * b.modes[k].value(b.length);
}

TEST(CantileverModes, AreNormalisedAtTheTipAndClampedAtTheRoot) {
  const CantileverBoom b = cantilever_boom(7.5, 650, 6e8, 700);
  for (const CantileverMode& mode : b.modes) {
    EXPECT_NEAR(mode.value(b.length), 1, 1e-14);
    EXPECT_EQ(mode.value(0), 0);
    EXPECT_EQ(mode.slope(0), 0);
    EXPECT_NEAR(mode.curvature(b.length) / (mode.beta() * mode.beta()), 0, 1e-13);
  }
  EXPECT_NEAR(b.mode_peak[0], 1, 1e-14);  // the first mode grows monotonically to the tip
  EXPECT_GE(b.mode_peak[1], 1);
}

// Orthogonal in ∫ρ φi φk + M φi(l) φk(l) and in ∫EI φi'' φk'', for light to heavy tip masses.
TEST(CantileverModes, AreOrthogonalInMassWithTheTipMassAndInStiffness) {
  for (double tip : {0.0, 150.0, 700.0, 6500.0, 6.5e5}) {
    const CantileverBoom b = cantilever_boom(7.5, 650, 6e8, tip);
    const double mass =
        tip_mass_inner(b, 0, 1) / std::sqrt(tip_mass_inner(b, 0, 0) * tip_mass_inner(b, 1, 1));
    const double stiffness = b.K(0, 1) / std::sqrt(b.K(0, 0) * b.K(1, 1));
    EXPECT_LT(std::abs(mass), 1e-10) << tip;
    EXPECT_LT(std::abs(stiffness), 1e-10) << tip;
    std::printf("tip %g kg: mass %.2e, stiffness %.2e (relative coupling)\n", tip, mass, stiffness);
  }
}

// The Rayleigh quotient of an exact mode is its eigenvalue: ω = λ² √(EI / (ρ l⁴)).
TEST(CantileverModes, FrequenciesAreTheEulerBernoulliOnes) {
  for (double tip : {0.0, 150.0, 700.0, 6500.0}) {
    const double l = 8.5, m = 550, EI = 5e8;
    const CantileverBoom b = cantilever_boom(l, m, EI, tip);
    for (int i = 0; i < 2; ++i) {
      const double lambda = cantilever_root(i + 1, tip / m);
      const double expected = lambda * lambda * std::sqrt(EI / (m / l * std::pow(l, 4)));
      EXPECT_NEAR(b.frequency[i] / expected, 1, 1e-12) << tip << " " << i;
    }
  }
}

// ∫ φ and ∫ s φ in closed form (antiderivatives of the cosh/cos pairs), for λ ≥ 1.
TEST(CantileverModes, IntegralsMatchTheirClosedForms) {
  for (double tip : {0.0, 150.0, 700.0}) {
    const double l = 7.5, m = 650, rho = m / l;
    const CantileverBoom b = cantilever_boom(l, m, 6e8, tip);
    for (int i = 0; i < 2; ++i) {
      const double x = b.modes[i].lambda(), beta = x / l;
      const double k0 = std::cosh(x) + std::cos(x), k1 = std::sinh(x) + std::sin(x);
      const double k2 = std::cosh(x) - std::cos(x), k3 = std::sinh(x) - std::sin(x);
      const double sigma = k0 / k1, scale = 1 / (k2 - sigma * k3);
      const double A = rho * scale * (k3 - sigma * (k0 - 2)) / beta;
      const double B = rho * scale *
                       ((l * k3 / beta - (k0 - 2) / (beta * beta)) -
                        sigma * (l * k0 / beta - k1 / (beta * beta)));
      const double tip_slope = scale * beta * (k1 - sigma * k2);
      EXPECT_NEAR(b.A[i] / A, 1, 1e-13) << tip << " " << i;
      EXPECT_NEAR(b.B[i] / B, 1, 1e-13) << tip << " " << i;
      EXPECT_NEAR(b.tip_slope[i] / tip_slope, 1, 1e-13) << tip << " " << i;
    }
  }
}

// The 32-point rule against 64 points: the same to rounding.
TEST(CantileverModes, TheQuadratureHasConverged) {
  const CantileverBoom b = cantilever_boom(7.5, 650, 6e8, 700);
  const GaussLegendreRule rule = gauss_legendre(64);
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero(), K = Eigen::Matrix2d::Zero();
  for (int n = 0; n < rule.nodes.size(); ++n) {
    const double s = 3.75 * (rule.nodes[n] + 1), w = 3.75 * rule.weights[n];
    const Eigen::Vector2d phi(b.modes[0].value(s), b.modes[1].value(s));
    const Eigen::Vector2d ddphi(b.modes[0].curvature(s), b.modes[1].curvature(s));
    C += w * 650 / 7.5 * phi * phi.transpose();
    K += w * 6e8 * ddphi * ddphi.transpose();
  }
  const double dC = (C - b.C).cwiseAbs().maxCoeff() / b.C.cwiseAbs().maxCoeff();
  const double dK = (K - b.K).cwiseAbs().maxCoeff() / b.K.cwiseAbs().maxCoeff();
  std::printf("32 vs 64 points: C %.2e, K %.2e (relative)\n", dC, dK);
  EXPECT_LT(dC, 1e-13);
  EXPECT_LT(dK, 1e-13);
}

TEST(GaussLegendre, IntegratesPolynomialsOfDegreeTwoNMinusOneExactly) {
  const GaussLegendreRule rule = gauss_legendre(32);
  for (int degree : {0, 2, 10, 40, 62}) {
    double sum = 0;
    for (int n = 0; n < rule.nodes.size(); ++n)
      sum += rule.weights[n] * std::pow(rule.nodes[n], degree);
    EXPECT_NEAR(sum, 2.0 / (degree + 1), 1e-15) << degree;
  }
}

// The peak search against 2·10^5 samples along the boom: never below them, and above them by no
// more than the sampling can miss (½ |w''| (Δs/2)² < 1e-11 m here).
TEST(CantileverBoomPeak, IsTheLargestDeflectionAlongTheBoom) {
  const CantileverBoom b = cantilever_boom(7.5, 650, 6e8, 700);
  const Eigen::Vector2d cases[] = {{0.01, 0},      {0, 0.01},    {0.01, -0.01},
                                   {-0.003, 0.02}, {0.02, 0.05}, {-1e-6, 3e-4}};
  for (const Eigen::Vector2d& q : cases) {
    const int n = 200000;
    double best = 0, at = 0;
    for (int k = 0; k <= n; ++k) {
      const double s = b.length * k / n, w = std::abs(b.deflection(q, s));
      if (w > best) best = w, at = s;
    }
    const CantileverBoom::Peak peak = b.peak(q);
    EXPECT_GE(peak.value, best - 1e-15) << q.transpose();
    EXPECT_NEAR(peak.value, best, 1e-9) << q.transpose();
    EXPECT_NEAR(std::abs(b.deflection(q, peak.at_s)), peak.value, 1e-15);
    EXPECT_NEAR(peak.at_s, at, 1e-3) << q.transpose();
  }
}

// The default vehicle (Section IV): boom 1 carries m2 + load = 700 kg, boom 2 the load, 150 kg.
// docs/MODEL.md's mode table is this test's output.
TEST(CantileverModes, PrintTheDefaultVehiclesModeTable) {
  const VehicleParameters p;
  for (int j : {1, 2}) {
    const CantileverBoom b = cantilever_boom(p, j);
    for (int i = 0; i < 2; ++i) {
      std::printf(
          "boom %d mode %d: mu %.6f lambda %.6f omega %.4f rad/s f %.4f Hz "
          "tip slope %.6f 1/m peak %.6f\n",
          j, i + 1, b.tip_mass / b.mass, b.modes[i].lambda(), b.frequency[i],
          b.frequency[i] / (2 * kPi), b.tip_slope[i], b.mode_peak[i]);
    }
    std::printf("boom %d: A %.6f %.6f B %.6f %.6f C %.6f %.3e %.6f K %.6e %.3e %.6e\n", j, b.A[0],
                b.A[1], b.B[0], b.B[1], b.C(0, 0), b.C(0, 1), b.C(1, 1), b.K(0, 0), b.K(0, 1),
                b.K(1, 1));
  }
  const Eigen::Vector4d pinned = modal_frequencies(p) / (2 * kPi);
  std::printf("pinned-pinned, for comparison: %.4f %.4f Hz (boom 1), %.4f %.4f Hz (boom 2)\n",
              pinned[0], pinned[1], pinned[2], pinned[3]);
  EXPECT_NEAR(cantilever_boom(p, 1).tip_mass, 700, 0);
  EXPECT_NEAR(cantilever_boom(p, 2).tip_mass, 150, 0);
}

// modal_map, against the constrained least squares solved another way: with the tip kept,
// q' = (a, W − a) and the fit is one number, a = ∫ (ψ1 − ψ2)(w − W ψ2) / ∫ (ψ1 − ψ2)² (Simpson,
// 4000 intervals: 1e-12 of these smooth integrands). For boom 2 from 200 kg to 650 kg and boom 1
// from 750 kg to 1200 kg of tip mass, and the other way; the same modes give the identity.
TEST(CantileverModes, TheMapToAnotherTipMassKeepsTheTipAndFitsTheShape) {
  const std::pair<CantileverBoom, CantileverBoom> cases[] = {
      {cantilever_boom(8.5, 550, 5e6, 200), cantilever_boom(8.5, 550, 5e6, 650)},
      {cantilever_boom(7.5, 650, 2e7, 1200), cantilever_boom(7.5, 650, 2e7, 750)},
      {cantilever_boom(7.5, 650, 2e7, 0), cantilever_boom(7.5, 650, 2e7, 1e4)}};
  for (const auto& [from, to] : cases) {
    const Eigen::Matrix2d T = modal_map(from, to);
    for (const Eigen::Vector2d& q :
         {Eigen::Vector2d(0.1, 0), Eigen::Vector2d(0, 0.1), Eigen::Vector2d(-0.15, 0.002)}) {
      const double W = q.sum(), l = from.length;
      double num = 0, den = 0;
      for (int i = 0; i <= 4000; ++i) {
        const double s = l * i / 4000.0, weight = i == 0 || i == 4000 ? 1 : (i % 2 ? 4 : 2);
        const double d = to.modes[0].value(s) - to.modes[1].value(s);
        num += weight * d * (from.deflection(q, s) - W * to.modes[1].value(s));
        den += weight * d * d;
      }
      const Eigen::Vector2d expected(num / den, W - num / den);
      const Eigen::Vector2d got = T * q;
      EXPECT_NEAR(got.sum(), W, 1e-15) << from.tip_mass << " to " << to.tip_mass;
      EXPECT_NEAR((got - expected).norm(), 0, 1e-10 * q.norm())
          << from.tip_mass << " to " << to.tip_mass << ": " << got.transpose() << " against "
          << expected.transpose();
    }
    EXPECT_LT((modal_map(from, from) - Eigen::Matrix2d::Identity()).norm(), 1e-12);
    std::printf("tip mass %g -> %g kg: T = [%.6f %.6f; %.6f %.6f]\n", from.tip_mass, to.tip_mass,
                T(0, 0), T(0, 1), T(1, 0), T(1, 1));
  }
}

}  // namespace
}  // namespace boomsim::sim
