// Equations of motion of the three model variants (docs/MODEL.md gives the corrections to the
// printed equations and the terms the paper leaves out).
#include "sim/model.h"

#include <cmath>
#include <numbers>

#include "sim/cantilever_model.h"
#include "sim/cantilever_modes.h"

namespace boomsim::sim {
namespace {

constexpr double kPi = std::numbers::pi;

bool clamped_free(const VehicleParameters& p) {
  return p.modes == ModeFamily::clamped_free;
}

// Boom j's modal coordinates [q_j1 q_j2].
Eigen::Vector2d boom_q(int boom, const Vector6& x1) {
  return x1.segment<2>(boom == 1 ? kQ11 : kQ21);
}

}  // namespace

BoomModel::BoomModel(const VehicleParameters& p) : p_(p) {
  a_ = (0.5 * p.m2 + p.load) * p.l1 * p.l2;
  b_ = 2.0 / kPi * p.m2 * p.l1;
  G11_ = (p.m1 / 3 + p.m2 + p.load) * p.l1 * p.l1;
  G22_ = (p.m2 / 3 + p.load) * p.l2 * p.l2;
  H11_ = p.m1 * p.l1 / kPi;
  H12_ = -0.5 * p.m1 * p.l1 / kPi;
  H23_ = p.m2 * p.l2 / kPi;
  H24_ = -0.5 * p.m2 * p.l2 / kPi;
  gravity1_ = (0.5 * p.m1 + p.m2 + p.load) * p.g * p.l1;
  gravity2_ = (0.5 * p.m2 + p.load) * p.g * p.l2;
  stiffness_ = modal_stiffness(p);
  modal_mass_ = modal_mass(p);
  inverse_modal_mass_ = modal_mass_.cwiseInverse();
  for (int i = 0; i < 4; ++i) {
    damping_[i] = 2 * p.damping[i / 2] * std::sqrt(stiffness_[i] * modal_mass_[i]);
  }
  if (clamped_free(p)) cantilever_ = std::make_shared<const CantileverModel>(p);
}

BoomModel::Angles::Angles(const Vector6& x1)
    : s1(std::sin(x1[kTheta1])),
      c1(std::cos(x1[kTheta1])),
      s2(std::sin(x1[kTheta2])),
      c2(std::cos(x1[kTheta2])),
      sd(s1 * c2 - c1 * s2),  // sin(θ1 − θ2)
      cd(c1 * c2 + s1 * s2) {}

BoomModel::MassBlocks BoomModel::mass_blocks(const Angles& angles, const Vector6& x1) const {
  const double c = angles.cd;
  MassBlocks m;
  m.G << G11_, a_ * c, a_ * c, G22_;
  m.H << H11_, H12_, b_ * c, 0, 0, 0, H23_, H24_;
  if (p_.model == ModelVariant::full) {
    m.G(0, 0) += 0.5 * p_.m1 * (x1[kQ11] * x1[kQ11] + x1[kQ12] * x1[kQ12]);
    m.G(1, 1) += 0.5 * p_.m2 * (x1[kQ21] * x1[kQ21] + x1[kQ22] * x1[kQ22]);
    m.G(0, 1) += b_ * angles.sd * x1[kQ21];
    m.G(1, 0) = m.G(0, 1);
  }
  return m;
}

Matrix6 BoomModel::mass_matrix(const Vector6& x1) const {
  if (cantilever_) return cantilever_->mass_matrix(x1);
  return assemble(mass_blocks(Angles(x1), x1));
}

Matrix6 BoomModel::assemble(const MassBlocks& m) const {
  Matrix6 M = Matrix6::Zero();
  M.topLeftCorner<2, 2>() = m.G;
  M.topRightCorner<2, 4>() = m.H;
  M.bottomLeftCorner<4, 2>() = m.H.transpose();
  M.bottomRightCorner<4, 4>().diagonal() = modal_mass_;
  return M;
}

// The printed equations, with or without the errata's two corrections.
Vector6 BoomModel::paper_bias(const Angles& angles, const Vector6& x1, const Vector6& x2,
                              bool consistent) const {
  const double s = angles.sd;
  const double w1 = x2[kTheta1], w2 = x2[kTheta2];
  const double U12 = a_ * s;
  const double U21 = consistent ? -a_ * s : -0.5 * (p_.m2 + p_.load) * p_.l1 * p_.l2 * s;
  const double r1_rate = consistent ? w2 : (w1 + w2);

  Vector6 h;
  h[kTheta1] = U12 * w2 * w2 + b_ * s * r1_rate * x2[kQ21] + gravity1_ * angles.c1;
  h[kTheta2] = U21 * w1 * w1 + gravity2_ * angles.c2;
  h.tail<4>() = stiffness_.cwiseProduct(x1.tail<4>());
  h[kQ21] += -b_ * s * w1 * w1;  // Vᵀ θ̇²
  return h;
}

// The complete Lagrangian of the assumed-mode kinematics: h = Ṁ x2 − ½ ∂(x2ᵀ M x2)/∂x1 + ∂P/∂x1.
// M depends on δ = θ1 − θ2 through M12 = a cos δ + b sin δ q21 and M13 = b cos δ, and on q
// through M11 += ½ m1 (q11² + q12²) and M22 += ½ m2 (q21² + q22²).
Vector6 BoomModel::full_bias(const Angles& angles, const Vector6& x1, const Vector6& x2) const {
  const double s = angles.sd, co = angles.cd;
  const double w1 = x2[kTheta1], w2 = x2[kTheta2];
  const double delta_dot = w1 - w2;
  const double q11 = x1[kQ11], q12 = x1[kQ12], q21 = x1[kQ21], q22 = x1[kQ22];
  const double v11 = x2[kQ11], v12 = x2[kQ12], v21 = x2[kQ21], v22 = x2[kQ22];
  const double m1 = p_.m1, m2 = p_.m2, g = p_.g;

  const double dM11 = m1 * (q11 * v11 + q12 * v12);
  const double dM22 = m2 * (q21 * v21 + q22 * v22);
  const double dM12 = (-a_ * s + b_ * co * q21) * delta_dot + b_ * s * v21;
  const double dM13 = -b_ * s * delta_dot;
  // ½ ∂(x2ᵀ M x2)/∂δ
  const double half_dK_ddelta = (-a_ * s + b_ * co * q21) * w1 * w2 - b_ * s * w1 * v21;

  const double s1 = angles.s1, c1 = angles.c1, s2 = angles.s2, c2 = angles.c2;
  const Eigen::Vector4d& k = stiffness_;

  Vector6 h;
  h[kTheta1] = dM11 * w1 + dM12 * w2 + dM13 * v21 - half_dK_ddelta + gravity1_ * c1 -
               2 / kPi * g * m1 * s1 * q11;
  h[kTheta2] =
      dM12 * w1 + dM22 * w2 + half_dK_ddelta + gravity2_ * c2 - 2 / kPi * g * m2 * s2 * q21;
  h[kQ11] = -0.5 * m1 * q11 * w1 * w1 + 2 / kPi * g * m1 * c1 + k[0] * q11;
  h[kQ12] = -0.5 * m1 * q12 * w1 * w1 + k[1] * q12;
  h[kQ21] =
      dM13 * w1 - 0.5 * m2 * q21 * w2 * w2 - b_ * s * w1 * w2 + 2 / kPi * g * m2 * c2 + k[2] * q21;
  h[kQ22] = -0.5 * m2 * q22 * w2 * w2 + k[3] * q22;
  return h;
}

Vector6 BoomModel::bias(const Angles& angles, const Vector6& x1, const Vector6& x2) const {
  Vector6 h = p_.model == ModelVariant::full
                  ? full_bias(angles, x1, x2)
                  : paper_bias(angles, x1, x2, p_.model == ModelVariant::consistent);
  h.tail<4>() += damping_.cwiseProduct(x2.tail<4>());
  return h;
}

Vector6 BoomModel::bias_forces(const Vector6& x1, const Vector6& x2) const {
  if (cantilever_) return cantilever_->bias_forces(x1, x2);
  return bias(Angles(x1), x1, x2);
}

BoomModel::Terms BoomModel::terms(const Vector6& x1, const Vector6& x2) const {
  if (cantilever_) {
    CantileverModel::Terms t = cantilever_->terms(x1, x2);
    return {t.mass, t.bias};
  }
  const Angles angles(x1);
  return {assemble(mass_blocks(angles, x1)), bias(angles, x1, x2)};
}

// M ẍ = f with M = [G H; Hᵀ D], D diagonal: the Schur complement S = G − H D⁻¹ Hᵀ (2 × 2) gives
// the joint accelerations and D the modal ones. H's zeros are spelt out (row θ1 couples q11, q12
// and q21; row θ2 couples q21 and q22): this is most of the right-hand side's cost.
Vector6 BoomModel::accelerations(const Vector6& x1, const Vector6& x2, const Vector6& Q) const {
  if (cantilever_) return cantilever_->accelerations(x1, x2, Q);
  const Angles angles(x1);
  const MassBlocks m = mass_blocks(angles, x1);
  const Vector6 f = Q - bias(angles, x1, x2);
  const Eigen::Vector4d& d = inverse_modal_mass_;
  const double h13 = m.H(0, 2);  // b cos δ
  const double s00 = m.G(0, 0) - (H11_ * H11_ * d[0] + H12_ * H12_ * d[1] + h13 * h13 * d[2]);
  const double s01 = m.G(0, 1) - h13 * H23_ * d[2];
  const double s11 = m.G(1, 1) - (H23_ * H23_ * d[2] + H24_ * H24_ * d[3]);
  const double r0 =
      f[kTheta1] - (H11_ * d[0] * f[kQ11] + H12_ * d[1] * f[kQ12] + h13 * d[2] * f[kQ21]);
  const double r1 = f[kTheta2] - (H23_ * d[2] * f[kQ21] + H24_ * d[3] * f[kQ22]);
  const double inverse_det = 1.0 / (s00 * s11 - s01 * s01);
  Vector6 acc;
  acc[kTheta1] = (s11 * r0 - s01 * r1) * inverse_det;
  acc[kTheta2] = (s00 * r1 - s01 * r0) * inverse_det;
  acc[kQ11] = (f[kQ11] - H11_ * acc[kTheta1]) * d[0];
  acc[kQ12] = (f[kQ12] - H12_ * acc[kTheta1]) * d[1];
  acc[kQ21] = (f[kQ21] - h13 * acc[kTheta1] - H23_ * acc[kTheta2]) * d[2];
  acc[kQ22] = (f[kQ22] - H24_ * acc[kTheta2]) * d[3];
  return acc;
}

double BoomModel::kinetic_energy(const Vector6& x1, const Vector6& x2) const {
  if (cantilever_) return cantilever_->kinetic_energy(x1, x2);
  return 0.5 * x2.dot(mass_matrix(x1) * x2);
}

double BoomModel::potential_energy(const Vector6& x1) const {
  if (cantilever_) return cantilever_->potential_energy(x1);
  const double s1 = std::sin(x1[kTheta1]), s2 = std::sin(x1[kTheta2]);
  double gravity = gravity1_ * s1 + gravity2_ * s2;
  if (p_.model == ModelVariant::full) {
    gravity +=
        2 / kPi * p_.g *
        (p_.m1 * std::cos(x1[kTheta1]) * x1[kQ11] + p_.m2 * std::cos(x1[kTheta2]) * x1[kQ21]);
  }
  const Eigen::Vector4d q = x1.tail<4>();
  return gravity + 0.5 * q.dot(stiffness_.cwiseProduct(q));
}

Eigen::Vector2d platform_position(const VehicleParameters& p, double theta1, double theta2) {
  return {p.l1 * std::cos(theta1) + p.l2 * std::cos(theta2),
          p.l1 * std::sin(theta1) + p.l2 * std::sin(theta2)};
}

Eigen::Vector2d platform_position(const VehicleParameters& p, const Vector6& x1) {
  if (!clamped_free(p)) return platform_position(p, x1[kTheta1], x1[kTheta2]);
  const double t1 = x1[kTheta1], t2 = x1[kTheta2];
  const double W1 = x1[kQ11] + x1[kQ12], W2 = x1[kQ21] + x1[kQ22];
  const Eigen::Vector2d e1(std::cos(t1), std::sin(t1)), n1(-e1.y(), e1.x());
  const Eigen::Vector2d e2(std::cos(t2), std::sin(t2)), n2(-e2.y(), e2.x());
  return p.l1 * e1 + W1 * n1 + p.l2 * e2 + W2 * n2;
}

Eigen::Matrix<double, 2, 6> platform_jacobian(const VehicleParameters& p, const Vector6& x1) {
  const double t1 = x1[kTheta1], t2 = x1[kTheta2];
  const Eigen::Vector2d e1(std::cos(t1), std::sin(t1)), n1(-e1.y(), e1.x());
  const Eigen::Vector2d e2(std::cos(t2), std::sin(t2)), n2(-e2.y(), e2.x());
  Eigen::Matrix<double, 2, 6> J = Eigen::Matrix<double, 2, 6>::Zero();
  J.col(kTheta1) = p.l1 * n1;
  J.col(kTheta2) = p.l2 * n2;
  if (!clamped_free(p)) return J;
  // de/dθ = n and dn/dθ = −e: the deflections W_j n_j turn with their booms.
  J.col(kTheta1) -= (x1[kQ11] + x1[kQ12]) * e1;
  J.col(kTheta2) -= (x1[kQ21] + x1[kQ22]) * e2;
  J.col(kQ11) = J.col(kQ12) = n1;
  J.col(kQ21) = J.col(kQ22) = n2;
  return J;
}

Eigen::Vector2d platform_acceleration(const VehicleParameters& p, const Vector6& x1,
                                      const Vector6& x2, const Vector6& a) {
  Eigen::Vector2d out = platform_jacobian(p, x1) * a;
  const double speed = x2.norm();
  if (speed == 0) return out;
  const double h = 1e-5;
  const Vector6 u = x2 / speed;
  const Eigen::Matrix<double, 2, 6> dJ =
      (platform_jacobian(p, x1 + h * u) - platform_jacobian(p, x1 - h * u)) / (2 * h);
  return out + speed * (dJ * x2);
}

// δ(joint 1) = δθ1 + Σ φ1i'(0) δq1i, δ(joint 2) = δθ2 + Σ φ2i'(0) δq2i − δθ1 − Σ φ1i'(l1) δq1i.
Vector6 pin_forces(const VehicleParameters& p, const Vector6& /*x1*/, double tau1, double tau2) {
  Eigen::Vector2d root1 = Eigen::Vector2d::Zero(), tip1, root2 = Eigen::Vector2d::Zero();
  if (clamped_free(p)) {
    tip1 = cantilever_boom(p, 1).tip_slope;
  } else {
    // φ_i' = (iπ/l) cos(iπs/l): iπ/l at the root, (−1)^i iπ/l at the tip.
    root1 << kPi / p.l1, 2 * kPi / p.l1;
    tip1 << -kPi / p.l1, 2 * kPi / p.l1;
    root2 << kPi / p.l2, 2 * kPi / p.l2;
  }
  Vector6 Q;
  Q[kTheta1] = tau1 - tau2;
  Q[kTheta2] = tau2;
  Q.segment<2>(kQ11) = tau1 * root1 - tau2 * tip1;
  Q.segment<2>(kQ21) = tau2 * root2;
  return Q;
}

double boom_deflection(const VehicleParameters& p, int boom, const Vector6& x1, double s) {
  if (clamped_free(p)) return cantilever_boom(p, boom).deflection(boom_q(boom, x1), s);
  const double l = boom == 1 ? p.l1 : p.l2;
  const int first = boom == 1 ? kQ11 : kQ21;
  return x1[first] * std::sin(kPi * s / l) + x1[first + 1] * std::sin(2 * kPi * s / l);
}

Eigen::Vector2d boom_point(const VehicleParameters& p, int boom, const Vector6& x1, double s) {
  auto axis = [](double theta) { return Eigen::Vector2d(std::cos(theta), std::sin(theta)); };
  auto normal = [](double theta) { return Eigen::Vector2d(-std::sin(theta), std::cos(theta)); };
  const double t1 = x1[kTheta1];
  if (boom == 1) return s * axis(t1) + boom_deflection(p, 1, x1, s) * normal(t1);
  const double t2 = x1[kTheta2];
  const Eigen::Vector2d root = p.l1 * axis(t1) + boom_deflection(p, 1, x1, p.l1) * normal(t1);
  return root + s * axis(t2) + boom_deflection(p, 2, x1, s) * normal(t2);
}

double boom_slope(const VehicleParameters& p, int boom, const Vector6& x1, double s) {
  if (clamped_free(p)) return cantilever_boom(p, boom).slope(boom_q(boom, x1), s);
  const double l = boom == 1 ? p.l1 : p.l2, k = kPi / l;
  const int first = boom == 1 ? kQ11 : kQ21;
  return x1[first] * k * std::cos(k * s) + x1[first + 1] * 2 * k * std::cos(2 * k * s);
}

DeflectionPeak peak_boom_deflection(const VehicleParameters& p, int boom, const Vector6& x1) {
  if (clamped_free(p)) {
    const CantileverBoom::Peak peak = cantilever_boom(p, boom).peak(boom_q(boom, x1));
    return {peak.value, peak.at_s};
  }
  // With u = πs/l and c = cos u, w = a sin u + b sin 2u has dw/du = 4b c² + a c − 2b, zero at
  // c = (−a ± √(a² + 32 b²)) / 8b (c = 0 when b = 0); w vanishes at both ends.
  const int first = boom == 1 ? kQ11 : kQ21;
  const double a = x1[first], b = x1[first + 1], l = boom == 1 ? p.l1 : p.l2;
  double roots[2] = {0, 0};
  int n = 1;
  if (b != 0) {
    const double d = std::sqrt(a * a + 32 * b * b);
    roots[0] = (-a + d) / (8 * b);
    roots[1] = (-a - d) / (8 * b);
    n = 2;
  }
  DeflectionPeak peak;
  for (int i = 0; i < n; ++i) {
    if (!(roots[i] >= -1 && roots[i] <= 1)) continue;
    const double u = std::acos(roots[i]);
    const double w = std::abs(a * std::sin(u) + b * std::sin(2 * u));
    if (w > peak.value) peak = {w, l * u / kPi};
  }
  return peak;
}

std::optional<DeflectionPeak> deflection_past(const VehicleParameters& p, int boom, double fraction,
                                              const Vector6& x1) {
  const int first = boom == 1 ? kQ11 : kQ21;
  const double limit = fraction * (boom == 1 ? p.l1 : p.l2);
  // |q_j1| max|φ_j1| + |q_j2| max|φ_j2| bounds the deflection (max|sin| = 1): the exact peak is
  // only sought near the limit.
  if (clamped_free(p)) {
    const Eigen::Vector2d bound = cantilever_boom(p, boom).mode_peak;
    if (std::abs(x1[first]) * bound[0] + std::abs(x1[first + 1]) * bound[1] <= limit) {
      return std::nullopt;
    }
  } else if (std::abs(x1[first]) + std::abs(x1[first + 1]) <= limit) {
    return std::nullopt;
  }
  const DeflectionPeak peak = peak_boom_deflection(p, boom, x1);
  if (peak.value <= limit) return std::nullopt;
  return peak;
}

Vector6 static_deflection(const VehicleParameters& p, const Vector6& x1, bool torques_at_pins) {
  const BoomModel model(p);
  // z = (U1, U2, q11, q12, q21, q22); F(z) = h(x1(q), 0) − Q(x1(q), U).
  const auto residual = [&](const Vector6& z) {
    Vector6 x = x1;
    x.tail<4>() = z.tail<4>();
    const Vector6 Q = torques_at_pins ? pin_forces(p, x, z[0] + z[1], z[1])
                                      : (Vector6() << z[0], z[1], 0, 0, 0, 0).finished();
    return Vector6(model.bias_forces(x, Vector6::Zero()) - Q);
  };
  Vector6 z = Vector6::Zero();
  z.tail<4>() = x1.tail<4>();
  for (int iteration = 0; iteration < 20; ++iteration) {
    const Vector6 f = residual(z);
    Matrix6 J;
    for (int k = 0; k < 6; ++k) {
      const double step = k < 2 ? 1.0 : 1e-6;  // N m on the commands, m on the modes
      Vector6 plus = z, minus = z;
      plus[k] += step;
      minus[k] -= step;
      J.col(k) = (residual(plus) - residual(minus)) / (2 * step);
    }
    const Vector6 dz = J.fullPivLu().solve(-f);
    z += dz;
    if (dz.tail<4>().norm() <= 1e-15 + 1e-13 * z.tail<4>().norm()) break;
  }
  Vector6 out = x1;
  out.tail<4>() = z.tail<4>();
  return out;
}

}  // namespace boomsim::sim
