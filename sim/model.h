// The flexible two-boom model as a pure function of (parameters, x1, x2, Q):
// M̄(x1) ẋ2 = Q − h(x1, x2), with h = V̄ x2² + N̄ x1 + R̄ (+ modal damping) in the paper's notation.
#pragma once

#include <memory>
#include <optional>

#include <Eigen/Dense>

#include "sim/parameters.h"

namespace boomsim::sim {

class CantileverModel;

// The equations of one model variant for one set of parameters. Construction precomputes the
// coefficients; every method is a pure function of its arguments. With clamped-free modes
// (p.modes) the equations are CantileverModel's (sim/cantilever_model.h), M̄ has a coupled modal
// block and accelerations() solves the 6 × 6 system.
class BoomModel {
 public:
  explicit BoomModel(const VehicleParameters& p);

  const VehicleParameters& parameters() const { return p_; }

  // M̄(x1): symmetric positive definite generalized mass matrix.
  Matrix6 mass_matrix(const Vector6& x1) const;
  // h(x1, x2): every generalized force except the applied Q, moved to the left-hand side
  // (velocity terms, elastic and gravity forces, modal damping).
  Vector6 bias_forces(const Vector6& x1, const Vector6& x2) const;
  // M̄ and h together, sharing the trigonometry (what the controller needs).
  struct Terms {
    Matrix6 mass;
    Vector6 bias;
  };
  Terms terms(const Vector6& x1, const Vector6& x2) const;
  // ẋ2 = M̄⁻¹ (Q − h), solved through the 2x2 Schur complement (the modal block is diagonal).
  Vector6 accelerations(const Vector6& x1, const Vector6& x2, const Vector6& Q) const;

  // ½ x2ᵀ M̄ x2.
  double kinetic_energy(const Vector6& x1, const Vector6& x2) const;
  // Gravity plus elastic potential; zero gravity potential at the horizontal.
  double potential_energy(const Vector6& x1) const;

 private:
  // M̄ = [[G, H], [Hᵀ, diag(modal mass)]].
  struct MassBlocks {
    Eigen::Matrix2d G;
    Eigen::Matrix<double, 2, 4> H;
  };
  // sin and cos of θ1, θ2 and δ = θ1 − θ2, computed once per state.
  struct Angles {
    double s1, c1, s2, c2, sd, cd;
    explicit Angles(const Vector6& x1);
  };
  MassBlocks mass_blocks(const Angles& a, const Vector6& x1) const;
  Matrix6 assemble(const MassBlocks& m) const;
  Vector6 bias(const Angles& a, const Vector6& x1, const Vector6& x2) const;
  Vector6 paper_bias(const Angles& a, const Vector6& x1, const Vector6& x2, bool consistent) const;
  Vector6 full_bias(const Angles& a, const Vector6& x1, const Vector6& x2) const;

  VehicleParameters p_;
  std::shared_ptr<const CantileverModel> cantilever_;  // set for clamped-free modes only
  double a_;  // (½ m2 + m) l1 l2: rigid coupling of the two booms
  double b_;  // (2/π) m2 l1: coupling of boom 1's rotation with boom 2's first mode
  double G11_, G22_;
  double H11_, H12_, H23_, H24_;  // the constant entries of H
  double gravity1_, gravity2_;    // (½ m1 + m2 + m) g l1 and (½ m2 + m) g l2
  Eigen::Vector4d stiffness_, modal_mass_, inverse_modal_mass_, damping_;
};

// The work platform (tip of boom 2) by the rigid kinematics of θ1, θ2: the true position for
// pinned-pinned modes, which vanish at the boom ends.
Eigen::Vector2d platform_position(const VehicleParameters& p, double theta1, double theta2);
// The platform's true position with bending: P + l2 e2 + W2 n2 for clamped-free modes (P boom 1's
// deflected tip, W_j = q_j1 + q_j2 boom j's tip deflection); the rigid one for pinned-pinned.
Eigen::Vector2d platform_position(const VehicleParameters& p, const Vector6& x1);
// Its Jacobian ∂p/∂x1: l_j n_j on θ_j for pinned-pinned modes (which do not move the platform);
// for clamped-free ones l_j n_j − W_j e_j on θ_j and n_j on q_j1 and q_j2.
Eigen::Matrix<double, 2, 6> platform_jacobian(const VehicleParameters& p, const Vector6& x1);
// The platform's acceleration J(x1) a + J̇ ẋ1 for the rates x2 and accelerations a, J̇ ẋ1 by a
// central difference of J along ẋ1 (step 1e-5 of its direction: error ~1e-10 relative).
Eigen::Vector2d platform_acceleration(const VehicleParameters& p, const Vector6& x1,
                                      const Vector6& x2, const Vector6& a);

// Generalized forces of the motor torques τ1 (turntable on boom 1's root) and τ2 (boom 1's tip on
// boom 2's root) by virtual work on the relative angles at the pins: joint 1 turns by
// θ1 + w1'(0), joint 2 by θ2 + w2'(0) − θ1 − w1'(l1). For clamped-free modes (w'(0) = 0)
// Q = [τ1 − τ2, τ2, −τ2 φ11'(l1), −τ2 φ12'(l1), 0, 0]; for pinned-pinned the sine modes' slopes
// at both pins enter.
Vector6 pin_forces(const VehicleParameters& p, const Vector6& x1, double tau1, double tau2);

// The booms at rest under gravity at x1's angles (θ1, θ2 kept), held by joints-only commands
// U1, U2: as motor torques at the pins (`torques_at_pins`: τ1 = U1 + U2, τ2 = U2 through
// pin_forces, whose reactions reach the modes) or on θ alone (the chord map). Returns x1 with
// the modal coordinates that solve h(x1, 0) = Q(U) (the bias forces at rest, gravity and bending,
// against what holds them), by Newton's method on (U1, U2, q) with a Jacobian by differences (h
// is nearly linear in q: three iterations reach rounding). `[initial] deflection = "static"`.
Vector6 static_deflection(const VehicleParameters& p, const Vector6& x1, bool torques_at_pins);

// Transverse deflection w_j(s) of boom j (1 or 2) at arc position s ∈ [0, l_j] [m]:
// q_j1 sin(πs/l_j) + q_j2 sin(2πs/l_j), or Σ φ_ji(s) q_ji in the clamped-free modes. The one
// implementation the metrics and the video use.
double boom_deflection(const VehicleParameters& p, int boom, const Vector6& x1, double s);
// The point of boom j at arc position s ∈ [0, l_j] in the boom plane, bent: s e1 + w1(s) n1 for
// boom 1, P + s e2 + w2(s) n2 for boom 2 with P = l1 e1 + w1(l1) n1 its root at boom 1's tip (the
// platform is boom 2's point at l2).
Eigen::Vector2d boom_point(const VehicleParameters& p, int boom, const Vector6& x1, double s);
// Its slope dw_j/ds at s.
double boom_slope(const VehicleParameters& p, int boom, const Vector6& x1, double s);

// The largest |w_j(s)| along boom j and where it is, exactly: for pinned-pinned modes the roots of
// dw/ds in closed form; for clamped-free ones the roots of dw/ds bracketed on a fine grid and
// bisected, and the tip (to ~1e-12 of the boom's length in s, far finer in w).
struct DeflectionPeak {
  double value = 0;  // |w| [m]
  double at_s = 0;   // [m] from the boom's root
};
DeflectionPeak peak_boom_deflection(const VehicleParameters& p, int boom, const Vector6& x1);

// Boom j's peak deflection at x1 where it is more than `fraction` of the boom's length, none
// otherwise: what simulation.divergence_deflection checks, in the run and in the initial state.
std::optional<DeflectionPeak> deflection_past(const VehicleParameters& p, int boom, double fraction,
                                              const Vector6& x1);

}  // namespace boomsim::sim
