// Roots of the clamped-free frequency equation with a tip mass, the mode shapes and their
// integrals.
#include "sim/cantilever_modes.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace boomsim::sim {
namespace {

// The four Krylov functions k0 = cosh x + cos x, k1 = sinh x + sin x, k2 = cosh x − cos x,
// k3 = sinh x − sin x (k0' = k3, k1' = k0, k2' = k1, k3' = k2). Below x = 1 from their series,
// whose terms are all positive (2 x^n / n! with n ≡ 0, 1, 2, 3 mod 4): no cancellation, so
// k2 ≈ x² and k3 ≈ x³/3 keep their relative precision at the small βs of a heavy tip mass.
struct Krylov {
  double k0, k1, k2, k3;
};

Krylov krylov(double x) {
  if (std::abs(x) < 1) {
    double sum[4] = {0, 0, 0, 0};
    double term = 2;
    for (int n = 0; n < 28; ++n) {
      sum[n % 4] += term;
      term *= x / (n + 1);
    }
    return {sum[0], sum[1], sum[2], sum[3]};
  }
  const double ch = std::cosh(x), sh = std::sinh(x), c = std::cos(x), s = std::sin(x);
  return {ch + c, sh + s, ch - c, sh - s};
}

// The frequency equation divided by cosh λ (1 + μλ), which keeps it of order one for every λ
// and μ and does not move its roots. Below λ = 1, cos λ sinh λ − sin λ cosh λ = ½(k0 k3 − k1 k2)
// (≈ −⅔ λ³, computed without the cancellation of the direct form) and 1 + cos λ cosh λ =
// 1 + ¼(k0² − k2²).
double frequency_function(double lambda, double mu) {
  const double weight = mu * lambda;
  if (lambda < 1) {
    const Krylov k = krylov(lambda);
    const double one_plus = 1 + 0.25 * (k.k0 * k.k0 - k.k2 * k.k2);
    const double odd = 0.5 * (k.k0 * k.k3 - k.k1 * k.k2);
    return (one_plus + weight * odd) / (std::cosh(lambda) * (1 + weight));
  }
  const double c = std::cos(lambda), s = std::sin(lambda);
  const double scaled = 1 / std::cosh(lambda) + c + weight * (c * std::tanh(lambda) - s);
  return scaled / (1 + weight);
}

double bisect(double lo, double hi, double mu) {
  double f_lo = frequency_function(lo, mu);
  for (int i = 0; i < 200 && hi - lo > 1e-16 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const double f_mid = frequency_function(mid, mu);
    if (f_mid == 0) return mid;
    if ((f_mid > 0) == (f_lo > 0)) {
      lo = mid;
      f_lo = f_mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace

// The roots interlace between μ = ∞ (the tip pinned: tan λ = tanh λ, λ = 0, 3.9266, 7.0686)
// and μ = 0 (1.8751, 4.6941, 7.8548). The scaled equation has a sign at each end of these
// brackets that does not depend on μ ≥ 0: positive, negative; negative, positive; positive,
// negative (both of its terms share it there).
double cantilever_root(int k, double mu) {
  static constexpr double kBrackets[3][2] = {{0.0, 1.9}, {3.9, 4.75}, {7.0, 7.9}};
  if (k < 1 || k > 3 || !(mu >= 0) || !std::isfinite(mu)) {
    std::fprintf(stderr, "boomsim: internal error: cantilever_root(%d, %g)\n", k, mu);
    std::abort();
  }
  return bisect(kBrackets[k - 1][0], kBrackets[k - 1][1], mu);
}

CantileverMode::CantileverMode(double lambda, double length)
    : lambda_(lambda), beta_(lambda / length) {
  const Krylov k = krylov(lambda);
  sigma_ = k.k0 / k.k1;
  scale_ = 1 / (k.k2 - sigma_ * k.k3);
}

double CantileverMode::value(double s) const {
  const Krylov k = krylov(beta_ * s);
  return scale_ * (k.k2 - sigma_ * k.k3);
}

double CantileverMode::slope(double s) const {
  const Krylov k = krylov(beta_ * s);
  return scale_ * beta_ * (k.k1 - sigma_ * k.k2);
}

double CantileverMode::curvature(double s) const {
  const Krylov k = krylov(beta_ * s);
  return scale_ * beta_ * beta_ * (k.k0 - sigma_ * k.k1);
}

double CantileverBoom::deflection(const Eigen::Vector2d& q, double s) const {
  return modes[0].value(s) * q[0] + modes[1].value(s) * q[1];
}

double CantileverBoom::slope(const Eigen::Vector2d& q, double s) const {
  return modes[0].slope(s) * q[0] + modes[1].slope(s) * q[1];
}

CantileverBoom::Peak CantileverBoom::peak(const Eigen::Vector2d& q) const {
  constexpr int kIntervals = 256;
  const double h = length / kIntervals;
  Peak best{std::abs(deflection(q, length)), length};
  auto consider = [&](double s) {
    const double w = std::abs(deflection(q, s));
    if (w > best.value) best = {w, s};
  };
  double s_lo = 0, d_lo = slope(q, 0);
  for (int k = 1; k <= kIntervals; ++k) {
    const double s_hi = k == kIntervals ? length : k * h, d_hi = slope(q, s_hi);
    if (d_hi == 0) consider(s_hi);
    if ((d_lo < 0 && d_hi > 0) || (d_lo > 0 && d_hi < 0)) {
      double a = s_lo, b = s_hi;
      const bool rising = d_lo < 0;
      while (b - a > 1e-13 * length) {
        const double mid = 0.5 * (a + b);
        ((slope(q, mid) < 0) == rising ? a : b) = mid;
      }
      consider(0.5 * (a + b));
    }
    s_lo = s_hi;
    d_lo = d_hi;
  }
  return best;
}

GaussLegendreRule gauss_legendre(int n) {
  GaussLegendreRule rule{Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double derivative = 1;
    for (int iteration = 0; iteration < 100; ++iteration) {
      // P_n(x) and P_n'(x) by the three-term recurrence.
      double p0 = 1, p1 = x;
      for (int j = 2; j <= n; ++j) {
        const double p2 = ((2 * j - 1) * x * p1 - (j - 1) * p0) / j;
        p0 = p1;
        p1 = p2;
      }
      derivative = n * (x * p1 - p0) / (x * x - 1);
      const double step = p1 / derivative;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    rule.nodes[i] = x;
    rule.weights[i] = 2 / ((1 - x * x) * derivative * derivative);
  }
  return rule;
}

CantileverBoom cantilever_boom(double length, double mass, double EI, double tip_mass) {
  CantileverBoom b;
  b.length = length;
  b.mass = mass;
  b.EI = EI;
  b.tip_mass = tip_mass;
  for (int i = 0; i < 2; ++i)
    b.modes[i] = CantileverMode(cantilever_root(i + 1, tip_mass / mass), length);
  // 32 points integrate polynomials of degree 63 exactly; the integrands are entire, of growth
  // e^{2λ s/l} with λ < 4.7, so the rule's error is far below rounding (docs/MODEL.md says how
  // this was checked).
  static const GaussLegendreRule rule = gauss_legendre(32);
  const double rho = mass / length, half = 0.5 * length;
  for (int n = 0; n < rule.nodes.size(); ++n) {
    const double s = half * (rule.nodes[n] + 1), w = half * rule.weights[n];
    const Eigen::Vector2d phi(b.modes[0].value(s), b.modes[1].value(s));
    const Eigen::Vector2d curvature(b.modes[0].curvature(s), b.modes[1].curvature(s));
    b.A += w * rho * phi;
    b.B += w * rho * s * phi;
    b.C += w * rho * phi * phi.transpose();
    b.K += w * EI * curvature * curvature.transpose();
  }
  for (int i = 0; i < 2; ++i) {
    b.tip_slope[i] = b.modes[i].slope(length);
    b.frequency[i] = std::sqrt(b.K(i, i) / (b.C(i, i) + tip_mass));  // φ_i(l) = 1
    b.mode_peak[i] = b.peak(Eigen::Vector2d::Unit(i)).value;
  }
  return b;
}

CantileverBoom cantilever_boom(const VehicleParameters& p, int boom) {
  struct Entry {
    double length = -1, mass = -1, EI = -1, tip_mass = -1;
    CantileverBoom boom;
  };
  thread_local Entry cache[2];
  const bool first = boom == 1;
  const double l = first ? p.l1 : p.l2, m = first ? p.m1 : p.m2, EI = first ? p.EI1 : p.EI2;
  const double tip = first ? p.m2 + p.load : p.load;
  Entry& e = cache[first ? 0 : 1];
  if (e.length != l || e.mass != m || e.EI != EI || e.tip_mass != tip) {
    e = {l, m, EI, tip, cantilever_boom(l, m, EI, tip)};
  }
  return e.boom;
}

Eigen::Matrix2d modal_map(const CantileverBoom& from, const CantileverBoom& to) {
  static const GaussLegendreRule rule = gauss_legendre(32);
  const double half = 0.5 * to.length;
  Eigen::Matrix2d G = Eigen::Matrix2d::Zero(), C = Eigen::Matrix2d::Zero();
  for (int n = 0; n < rule.nodes.size(); ++n) {
    const double s = half * (rule.nodes[n] + 1), w = half * rule.weights[n];
    const Eigen::Vector2d psi(to.modes[0].value(s), to.modes[1].value(s));
    const Eigen::Vector2d phi(from.modes[0].value(s), from.modes[1].value(s));
    G += w * psi * psi.transpose();
    C += w * psi * phi.transpose();
  }
  // The stationary point of ½ q'ᵀG q' − q'ᵀC q + λ (1ᵀq' − 1ᵀq): [G 1; 1ᵀ 0] [q'; λ] = [C; 1ᵀ] q.
  Eigen::Matrix3d kkt = Eigen::Matrix3d::Zero();
  kkt.topLeftCorner<2, 2>() = G;
  kkt.topRightCorner<2, 1>().setOnes();
  kkt.bottomLeftCorner<1, 2>().setOnes();
  Eigen::Matrix<double, 3, 2> rhs;
  rhs.topRows<2>() = C;
  rhs.bottomRows<1>().setOnes();
  const Eigen::Matrix<double, 3, 2> solved = kkt.fullPivLu().solve(rhs);
  return solved.topRows<2>();
}

void carry_modal_state(const VehicleParameters& from, const VehicleParameters& to, Vector6& x1,
                       Vector6& x2) {
  if (from.modes != ModeFamily::clamped_free || to.modes != ModeFamily::clamped_free) return;
  for (int boom = 1; boom <= 2; ++boom) {
    const Eigen::Matrix2d T = modal_map(cantilever_boom(from, boom), cantilever_boom(to, boom));
    const int at = boom == 1 ? 2 : 4;  // q11, q12 or q21, q22
    x1.segment<2>(at) = T * x1.segment<2>(at);
    x2.segment<2>(at) = T * x2.segment<2>(at);
  }
}

}  // namespace boomsim::sim
