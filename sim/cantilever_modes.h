// Clamped-free (cantilever) Euler-Bernoulli modes of a uniform boom carrying a tip point mass,
// and the modal integrals the clamped-free model needs (docs/MODEL.md, "Clamped-free modes").
#pragma once

#include <array>

#include <Eigen/Dense>

#include "sim/parameters.h"

namespace boomsim::sim {

// The k-th root (k = 1, 2 or 3) λ = βl of the frequency equation of a clamped-free beam with a
// tip point mass M = μ m (no rotary inertia),
//     1 + cos λ cosh λ + μ λ (cos λ sinh λ − sin λ cosh λ) = 0,
// found by bisection in a bracket that holds for every μ ≥ 0. ω = β² √(EI/ρ).
double cantilever_root(int k, double mu);

// One mode φ(s) = cosh βs − cos βs − σ (sinh βs − sin βs), σ = (cosh βl + cos βl)/(sinh βl +
// sin βl), scaled so that φ(l) = 1.
class CantileverMode {
 public:
  CantileverMode() = default;
  CantileverMode(double lambda, double length);

  double lambda() const { return lambda_; }
  double beta() const { return beta_; }
  double value(double s) const;      // φ(s)
  double slope(double s) const;      // φ'(s)
  double curvature(double s) const;  // φ''(s)

 private:
  double lambda_ = 0, beta_ = 0, sigma_ = 0, scale_ = 0;
};

// A boom's first two cantilever modes with its tip mass, and their integrals over the boom
// (ρ = m/l, by 32-point Gauss-Legendre quadrature, exact to rounding for these entire functions).
struct CantileverBoom {
  double length = 0, mass = 0, EI = 0, tip_mass = 0;
  std::array<CantileverMode, 2> modes;
  Eigen::Vector2d A = Eigen::Vector2d::Zero();          // ∫ ρ φ_i ds
  Eigen::Vector2d B = Eigen::Vector2d::Zero();          // ∫ ρ s φ_i ds
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();          // ∫ ρ φ_i φ_k ds
  Eigen::Matrix2d K = Eigen::Matrix2d::Zero();          // EI ∫ φ_i'' φ_k'' ds
  Eigen::Vector2d tip_slope = Eigen::Vector2d::Zero();  // φ_i'(l)
  Eigen::Vector2d frequency = Eigen::Vector2d::Zero();  // √(K_ii / (C_ii + M φ_i(l)²)) [rad/s]
  Eigen::Vector2d mode_peak = Eigen::Vector2d::Zero();  // max |φ_i(s)| along the boom (≥ 1)

  // w(s) = Σ φ_i(s) q_i and its slope, for the modal coordinates q.
  double deflection(const Eigen::Vector2d& q, double s) const;
  double slope(const Eigen::Vector2d& q, double s) const;
  // The largest |w(s)| and where: the roots of w' bracketed on 256 intervals and bisected to
  // 1e-13 l, and the tip (w(0) = 0).
  struct Peak {
    double value = 0, at_s = 0;
  };
  Peak peak(const Eigen::Vector2d& q) const;
};

CantileverBoom cantilever_boom(double length, double mass, double EI, double tip_mass);

// Boom j (1 or 2) of a vehicle with what it carries at its tip: M1 = m2 + load, M2 = load.
// Remembers the last parameters of each boom (per thread), so callers may ask per sample.
CantileverBoom cantilever_boom(const VehicleParameters& p, int boom);

// The coordinates in `to`'s modes of a deflection given in `from`'s (the same boom carrying
// another tip mass, as after a payload step): q' = T q with the tip deflection kept exactly
// (φ(l) = 1 in both families, so q'1 + q'2 = q1 + q2) and the rest the least-squares fit along
// the boom, min ∫ (Σ ψ_i q'_i − Σ φ_i q_i)² ds subject to that (32-point Gauss-Legendre).
Eigen::Matrix2d modal_map(const CantileverBoom& from, const CantileverBoom& to);

// A payload step's change of basis for clamped-free booms: x1's and x2's modal coordinates of
// both booms from the modes of `from`'s tip masses to those of `to`'s (modal_map; the platform
// and the tip deflections do not move). Nothing for pinned-pinned modes, which do not depend on
// the load.
void carry_modal_state(const VehicleParameters& from, const VehicleParameters& to, Vector6& x1,
                       Vector6& x2);

// Nodes and weights of n-point Gauss-Legendre quadrature on [−1, 1] (Newton on P_n).
struct GaussLegendreRule {
  Eigen::VectorXd nodes, weights;
};
GaussLegendreRule gauss_legendre(int n);

}  // namespace boomsim::sim
