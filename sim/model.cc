// Equations of motion of the three model variants (see shared/paper/ERRATA.md for the
// corrections and the terms the paper leaves out).
#include "sim/model.h"

#include <cmath>
#include <numbers>

namespace boomsim::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// The coefficients that recur in every variant.
struct Coefficients {
  double a;  // (½ m2 + m) l1 l2: rigid coupling of the two booms
  double b;  // (2/π) m2 l1: coupling of boom 1's rotation with boom 2's first mode
  double G11, G22;
  double H1[2];  // θ1 row, boom 1 modes: m1 l1/π, −½ m1 l1/π
  double H2[2];  // θ2 row, boom 2 modes: m2 l2/π, −½ m2 l2/π
};

Coefficients coefficients(const VehicleParameters& p) {
  Coefficients c{};
  c.a = (0.5 * p.m2 + p.load) * p.l1 * p.l2;
  c.b = 2.0 / kPi * p.m2 * p.l1;
  c.G11 = (p.m1 / 3 + p.m2 + p.load) * p.l1 * p.l1;
  c.G22 = (p.m2 / 3 + p.load) * p.l2 * p.l2;
  c.H1[0] = p.m1 * p.l1 / kPi;
  c.H1[1] = -0.5 * p.m1 * p.l1 / kPi;
  c.H2[0] = p.m2 * p.l2 / kPi;
  c.H2[1] = -0.5 * p.m2 * p.l2 / kPi;
  return c;
}

Vector6 modal_damping_forces(const VehicleParameters& p, const Vector6& x2) {
  const Eigen::Vector4d k = modal_stiffness(p);
  const Eigen::Vector4d m = modal_mass(p);
  Vector6 f = Vector6::Zero();
  for (int i = 0; i < 4; ++i) {
    const double zeta = p.damping[i / 2];
    f[kQ11 + i] = 2 * zeta * std::sqrt(k[i] * m[i]) * x2[kQ11 + i];
  }
  return f;
}

// The printed equations, with or without the errata's two corrections.
Vector6 paper_bias(const VehicleParameters& p, const Vector6& x1, const Vector6& x2,
                   bool consistent) {
  const Coefficients c = coefficients(p);
  const double s = std::sin(x1[kTheta1] - x1[kTheta2]);
  const double w1 = x2[kTheta1], w2 = x2[kTheta2];
  const double U12 = c.a * s;
  const double U21 = consistent ? -c.a * s : -0.5 * (p.m2 + p.load) * p.l1 * p.l2 * s;
  const double r1_rate = consistent ? w2 : (w1 + w2);
  const Eigen::Vector4d k = modal_stiffness(p);

  Vector6 h;
  h[kTheta1] = U12 * w2 * w2 + c.b * s * r1_rate * x2[kQ21] +
               (0.5 * p.m1 + p.m2 + p.load) * p.g * p.l1 * std::cos(x1[kTheta1]);
  h[kTheta2] = U21 * w1 * w1 + (0.5 * p.m2 + p.load) * p.g * p.l2 * std::cos(x1[kTheta2]);
  h.tail<4>() = k.cwiseProduct(x1.tail<4>());
  h[kQ21] += -c.b * s * w1 * w1;  // Vᵀ θ̇²
  return h;
}

// The complete Lagrangian of the assumed-mode kinematics: h = Ṁ x2 − ½ ∂(x2ᵀ M x2)/∂x1 + ∂P/∂x1.
// M depends on δ = θ1 − θ2 through M12 = a cos δ + b sin δ q21 and M13 = b cos δ, and on q
// through M11 += ½ m1 (q11² + q12²) and M22 += ½ m2 (q21² + q22²).
Vector6 full_bias(const VehicleParameters& p, const Vector6& x1, const Vector6& x2) {
  const Coefficients c = coefficients(p);
  const double delta = x1[kTheta1] - x1[kTheta2];
  const double s = std::sin(delta), co = std::cos(delta);
  const double w1 = x2[kTheta1], w2 = x2[kTheta2];
  const double delta_dot = w1 - w2;
  const double q11 = x1[kQ11], q12 = x1[kQ12], q21 = x1[kQ21], q22 = x1[kQ22];
  const double v11 = x2[kQ11], v12 = x2[kQ12], v21 = x2[kQ21], v22 = x2[kQ22];

  const double dM11 = p.m1 * (q11 * v11 + q12 * v12);
  const double dM22 = p.m2 * (q21 * v21 + q22 * v22);
  const double dM12 = (-c.a * s + c.b * co * q21) * delta_dot + c.b * s * v21;
  const double dM13 = -c.b * s * delta_dot;
  const double dM12_ddelta = -c.a * s + c.b * co * q21;
  const double dM13_ddelta = -c.b * s;
  // ½ ∂(x2ᵀ M x2)/∂δ
  const double half_dK_ddelta = dM12_ddelta * w1 * w2 + dM13_ddelta * w1 * v21;

  const double s1 = std::sin(x1[kTheta1]), c1 = std::cos(x1[kTheta1]);
  const double s2 = std::sin(x1[kTheta2]), c2 = std::cos(x1[kTheta2]);
  const Eigen::Vector4d k = modal_stiffness(p);

  Vector6 h;
  h[kTheta1] = dM11 * w1 + dM12 * w2 + dM13 * v21 - half_dK_ddelta +
               p.g * ((0.5 * p.m1 + p.m2 + p.load) * p.l1 * c1 - 2 / kPi * p.m1 * s1 * q11);
  h[kTheta2] = dM12 * w1 + dM22 * w2 + half_dK_ddelta +
               p.g * ((0.5 * p.m2 + p.load) * p.l2 * c2 - 2 / kPi * p.m2 * s2 * q21);
  h[kQ11] = -0.5 * p.m1 * q11 * w1 * w1 + 2 / kPi * p.g * p.m1 * c1 + k[0] * q11;
  h[kQ12] = -0.5 * p.m1 * q12 * w1 * w1 + k[1] * q12;
  h[kQ21] = dM13 * w1 - 0.5 * p.m2 * q21 * w2 * w2 - c.b * s * w1 * w2 + 2 / kPi * p.g * p.m2 * c2 +
            k[2] * q21;
  h[kQ22] = -0.5 * p.m2 * q22 * w2 * w2 + k[3] * q22;
  return h;
}

}  // namespace

Matrix6 mass_matrix(const VehicleParameters& p, const Vector6& x1) {
  const Coefficients c = coefficients(p);
  const double delta = x1[kTheta1] - x1[kTheta2];
  Matrix6 M = Matrix6::Zero();
  M(kTheta1, kTheta1) = c.G11;
  M(kTheta2, kTheta2) = c.G22;
  M(kTheta1, kTheta2) = c.a * std::cos(delta);
  M(kTheta1, kQ11) = c.H1[0];
  M(kTheta1, kQ12) = c.H1[1];
  M(kTheta1, kQ21) = c.b * std::cos(delta);
  M(kTheta2, kQ21) = c.H2[0];
  M(kTheta2, kQ22) = c.H2[1];
  if (p.model == ModelVariant::full) {
    M(kTheta1, kTheta1) += 0.5 * p.m1 * (x1[kQ11] * x1[kQ11] + x1[kQ12] * x1[kQ12]);
    M(kTheta2, kTheta2) += 0.5 * p.m2 * (x1[kQ21] * x1[kQ21] + x1[kQ22] * x1[kQ22]);
    M(kTheta1, kTheta2) += c.b * std::sin(delta) * x1[kQ21];
  }
  M.bottomRightCorner<4, 4>().diagonal() = modal_mass(p);
  M.bottomLeftCorner<4, 2>() = M.topRightCorner<2, 4>().transpose();
  M(kTheta2, kTheta1) = M(kTheta1, kTheta2);
  return M;
}

Vector6 bias_forces(const VehicleParameters& p, const Vector6& x1, const Vector6& x2) {
  const Vector6 h = p.model == ModelVariant::full
                        ? full_bias(p, x1, x2)
                        : paper_bias(p, x1, x2, p.model == ModelVariant::consistent);
  return h + modal_damping_forces(p, x2);
}

Vector6 accelerations(const VehicleParameters& p, const Vector6& x1, const Vector6& x2,
                      const Vector6& Q) {
  return mass_matrix(p, x1).llt().solve(Q - bias_forces(p, x1, x2));
}

double kinetic_energy(const VehicleParameters& p, const Vector6& x1, const Vector6& x2) {
  return 0.5 * x2.dot(mass_matrix(p, x1) * x2);
}

double potential_energy(const VehicleParameters& p, const Vector6& x1) {
  const double s1 = std::sin(x1[kTheta1]), s2 = std::sin(x1[kTheta2]);
  double gravity = (0.5 * p.m1 + p.m2 + p.load) * p.l1 * s1 + (0.5 * p.m2 + p.load) * p.l2 * s2;
  if (p.model == ModelVariant::full) {
    gravity += 2 / kPi *
               (p.m1 * std::cos(x1[kTheta1]) * x1[kQ11] + p.m2 * std::cos(x1[kTheta2]) * x1[kQ21]);
  }
  const Eigen::Vector4d q = x1.tail<4>();
  return p.g * gravity + 0.5 * q.dot(modal_stiffness(p).cwiseProduct(q));
}

Eigen::Vector2d platform_position(const VehicleParameters& p, double theta1, double theta2) {
  return {p.l1 * std::cos(theta1) + p.l2 * std::cos(theta2),
          p.l1 * std::sin(theta1) + p.l2 * std::sin(theta2)};
}

double boom_deflection(const VehicleParameters& p, int boom, const Vector6& x1, double s) {
  const double l = boom == 1 ? p.l1 : p.l2;
  const int first = boom == 1 ? kQ11 : kQ21;
  return x1[first] * std::sin(kPi * s / l) + x1[first + 1] * std::sin(2 * kPi * s / l);
}

}  // namespace boomsim::sim
