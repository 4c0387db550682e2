// The equations of motion of the two booms bending in their clamped-free modes with the tip
// masses (docs/MODEL.md, "Clamped-free modes"): what BoomModel computes when
// VehicleParameters::modes is clamped_free. M(x1) ẋ2 = Q − h(x1, x2), from the complete
// Lagrangian of the kinematics.
#pragma once

#include <Eigen/Dense>

#include "sim/cantilever_modes.h"
#include "sim/parameters.h"

namespace boomsim::sim {

class CantileverModel {
 public:
  explicit CantileverModel(const VehicleParameters& p);

  const CantileverBoom& boom(int j) const { return j == 1 ? boom1_ : boom2_; }

  // M(x1), symmetric positive definite; its modal block couples q1 and q2 (not diagonal).
  Matrix6 mass_matrix(const Vector6& x1) const;
  // h(x1, x2): velocity terms, gravity, bending stiffness and modal damping.
  Vector6 bias_forces(const Vector6& x1, const Vector6& x2) const;
  struct Terms {
    Matrix6 mass;
    Vector6 bias;
  };
  Terms terms(const Vector6& x1, const Vector6& x2) const;
  // ẋ2 = M⁻¹ (Q − h) by an LDLT factorization of the 6 × 6 M.
  Vector6 accelerations(const Vector6& x1, const Vector6& x2, const Vector6& Q) const;

  double kinetic_energy(const Vector6& x1, const Vector6& x2) const;
  // Gravity (zero at the height of the turntable's pin) plus bending energy.
  double potential_energy(const Vector6& x1) const;

 private:
  // What M and h share at one state: trigonometry and the modal sums.
  struct Kinematics {
    double s1, c1, s2, c2, sd, cd;  // of θ1, θ2 and θ1 − θ2
    Eigen::Vector2d q1, q2;
    double W1;    // boom 1's tip deflection q11 + q12
    double A2q;   // A2'ᵀ q2
    double u_n2;  // u·n2 with u = l1 n1 − W1 e1, the velocity of boom 2's root per θ̇1
    double u_e2;  // u·e2
    explicit Kinematics(const CantileverModel& m, const Vector6& x1);
  };
  Matrix6 mass(const Kinematics& k) const;
  Vector6 bias(const Kinematics& k, const Vector6& x2) const;

  CantileverBoom boom1_, boom2_;
  double l1_, g_;
  double m2_total_;          // m2' = m2 + load
  double S1_, I1_;           // ∫ρ1 s, ∫ρ1 s² of boom 1
  double S2_, I2_;           // of boom 2 with the load: S2' = m2 l2/2 + load l2, I2'
  Eigen::Vector2d A2_, B2_;  // A2' = A2 + load, B2' = B2 + load l2
  Eigen::Matrix2d C2_;       // C2' = C2 + load 11ᵀ
  Eigen::Vector4d damping_;  // 2 ζ_j √(K_ii (C_ii + M_j)), q11 q12 q21 q22
};

}  // namespace boomsim::sim
