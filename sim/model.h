// The flexible two-boom model as a pure function of (parameters, x1, x2, Q):
// M̄(x1) ẋ2 = Q − h(x1, x2), with h = V̄ x2² + N̄ x1 + R̄ (+ modal damping) in the paper's notation.
#pragma once

#include <Eigen/Dense>

#include "sim/parameters.h"

namespace boomsim::sim {

// M̄(x1): symmetric positive definite generalized mass matrix.
Matrix6 mass_matrix(const VehicleParameters& p, const Vector6& x1);

// h(x1, x2): every generalized force except the applied Q, moved to the left-hand side
// (velocity terms, elastic and gravity forces, modal damping).
Vector6 bias_forces(const VehicleParameters& p, const Vector6& x1, const Vector6& x2);

// ẋ2 = M̄⁻¹ (Q − h).
Vector6 accelerations(const VehicleParameters& p, const Vector6& x1, const Vector6& x2,
                      const Vector6& Q);

// ½ x2ᵀ M̄ x2.
double kinetic_energy(const VehicleParameters& p, const Vector6& x1, const Vector6& x2);
// Gravity plus elastic potential; zero gravity potential at the horizontal.
double potential_energy(const VehicleParameters& p, const Vector6& x1);

// The work platform (tip of boom 2). The pinned-pinned modes vanish at the boom ends, so it
// depends on θ1, θ2 only.
Eigen::Vector2d platform_position(const VehicleParameters& p, double theta1, double theta2);

// Transverse deflection w_j(s) of boom j (1 or 2) at arc position s ∈ [0, l_j] [m].
double boom_deflection(const VehicleParameters& p, int boom, const Vector6& x1, double s);

}  // namespace boomsim::sim
