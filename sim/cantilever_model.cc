// Equations of motion of the clamped-free booms. Boom 1's point r1(s) = s e1 + w1(s) n1; boom
// 2's root P = l1 e1 + W1 n1 and its point r2(s) = P + s e2 + w2(s) n2; the load at r2(l2).
// Lagrange's equations are written as the projection of Newton's law on each coordinate's
// Jacobian J_a: h_a = Σ∫ dm J_a·c + ∂V/∂a, c = J̇ ẋ1 the velocity-product acceleration of the
// point. Boom 2's integrals include the load (a point mass at s = l2, where φ = 1).
#include "sim/cantilever_model.h"

#include <cmath>

namespace boomsim::sim {

CantileverModel::CantileverModel(const VehicleParameters& p)
    : boom1_(cantilever_boom(p, 1)), boom2_(cantilever_boom(p, 2)), l1_(p.l1), g_(p.g) {
  m2_total_ = p.m2 + p.load;
  S1_ = 0.5 * p.m1 * p.l1;
  I1_ = p.m1 * p.l1 * p.l1 / 3;
  S2_ = 0.5 * p.m2 * p.l2 + p.load * p.l2;
  I2_ = p.m2 * p.l2 * p.l2 / 3 + p.load * p.l2 * p.l2;
  A2_ = boom2_.A + Eigen::Vector2d::Constant(p.load);
  B2_ = boom2_.B + Eigen::Vector2d::Constant(p.load * p.l2);
  C2_ = boom2_.C + Eigen::Matrix2d::Constant(p.load);
  for (int i = 0; i < 2; ++i) {
    damping_[i] = 2 * p.damping[0] * std::sqrt(boom1_.K(i, i) * (boom1_.C(i, i) + m2_total_));
    damping_[2 + i] = 2 * p.damping[1] * std::sqrt(boom2_.K(i, i) * (boom2_.C(i, i) + p.load));
  }
}

CantileverModel::Kinematics::Kinematics(const CantileverModel& m, const Vector6& x1)
    : s1(std::sin(x1[kTheta1])),
      c1(std::cos(x1[kTheta1])),
      s2(std::sin(x1[kTheta2])),
      c2(std::cos(x1[kTheta2])),
      sd(s1 * c2 - c1 * s2),
      cd(c1 * c2 + s1 * s2),
      q1(x1[kQ11], x1[kQ12]),
      q2(x1[kQ21], x1[kQ22]),
      W1(q1.sum()),
      A2q(m.A2_.dot(q2)),
      u_n2(m.l1_ * cd - W1 * sd),
      u_e2(-m.l1_ * sd - W1 * cd) {}

Matrix6 CantileverModel::mass(const Kinematics& k) const {
  const CantileverBoom& b1 = boom1_;
  Matrix6 M;
  M(0, 0) = I1_ + k.q1.dot(b1.C * k.q1) + m2_total_ * (l1_ * l1_ + k.W1 * k.W1);
  M(0, 1) = k.u_n2 * S2_ - k.u_e2 * k.A2q;
  M.block<1, 2>(0, 2) = (b1.B.array() + m2_total_ * l1_).matrix().transpose();
  M.block<1, 2>(0, 4) = k.u_n2 * A2_.transpose();
  M(1, 1) = I2_ + k.q2.dot(C2_ * k.q2);
  M.block<1, 2>(1, 2).setConstant(k.cd * S2_ + k.sd * k.A2q);
  M.block<1, 2>(1, 4) = B2_.transpose();
  M.block<2, 2>(2, 2) = b1.C + Eigen::Matrix2d::Constant(m2_total_);
  M.block<2, 2>(2, 4).rowwise() = k.cd * A2_.transpose();
  M.block<2, 2>(4, 4) = C2_;
  for (int i = 1; i < 6; ++i) {
    for (int j = 0; j < i; ++j) M(i, j) = M(j, i);
  }
  return M;
}

// With α e1 + γ n1 the velocity-product acceleration of boom 2's root (α = −θ̇1² l1 − 2θ̇1Ẇ1,
// γ = −θ̇1² W1).
Vector6 CantileverModel::bias(const Kinematics& k, const Vector6& x2) const {
  const CantileverBoom &b1 = boom1_, &b2 = boom2_;
  const double w1 = x2[kTheta1], w2 = x2[kTheta2];
  const Eigen::Vector2d v1(x2[kQ11], x2[kQ12]), v2(x2[kQ21], x2[kQ22]);
  const double W1_dot = v1.sum(), A2v = A2_.dot(v2);
  const Eigen::Vector2d C1q1 = b1.C * k.q1, C2q2 = C2_ * k.q2;
  const double alpha = -w1 * w1 * l1_ - 2 * w1 * W1_dot, gamma = -w1 * w1 * k.W1;
  const double root_n2 = alpha * k.sd + gamma * k.cd;  // n2·(α e1 + γ n1)
  const double root_e2 = alpha * k.cd - gamma * k.sd;  // e2·(α e1 + γ n1)

  Vector6 h;
  h[kTheta1] = 2 * w1 * C1q1.dot(v1) + 2 * m2_total_ * w1 * W1_dot * k.W1 -
               w2 * w2 * (k.u_e2 * S2_ + k.u_n2 * k.A2q) - 2 * w2 * k.u_e2 * A2v +
               g_ * (S1_ * k.c1 - k.s1 * b1.A.dot(k.q1)) +
               g_ * m2_total_ * (l1_ * k.c1 - k.W1 * k.s1);
  h[kTheta2] = S2_ * root_n2 - k.A2q * root_e2 + 2 * w2 * k.q2.dot(C2_ * v2) +
               g_ * (S2_ * k.c2 - k.A2q * k.s2);
  const double q1_common = -m2_total_ * w1 * w1 * k.W1 + w2 * w2 * k.sd * S2_ -
                           w2 * w2 * k.cd * k.A2q + 2 * w2 * k.sd * A2v;
  const Eigen::Vector2d K1q1 = b1.K * k.q1, K2q2 = b2.K * k.q2;
  for (int i = 0; i < 2; ++i) {
    h[kQ11 + i] = -w1 * w1 * C1q1[i] + q1_common + g_ * k.c1 * (b1.A[i] + m2_total_) + K1q1[i];
    h[kQ21 + i] = A2_[i] * root_n2 - w2 * w2 * C2q2[i] + g_ * A2_[i] * k.c2 + K2q2[i];
  }
  h.tail<4>() += damping_.cwiseProduct(x2.tail<4>());
  return h;
}

Matrix6 CantileverModel::mass_matrix(const Vector6& x1) const {
  return mass(Kinematics(*this, x1));
}

Vector6 CantileverModel::bias_forces(const Vector6& x1, const Vector6& x2) const {
  return bias(Kinematics(*this, x1), x2);
}

CantileverModel::Terms CantileverModel::terms(const Vector6& x1, const Vector6& x2) const {
  const Kinematics k(*this, x1);
  return {mass(k), bias(k, x2)};
}

Vector6 CantileverModel::accelerations(const Vector6& x1, const Vector6& x2,
                                       const Vector6& Q) const {
  const Kinematics k(*this, x1);
  return mass(k).ldlt().solve(Q - bias(k, x2));
}

double CantileverModel::kinetic_energy(const Vector6& x1, const Vector6& x2) const {
  return 0.5 * x2.dot(mass_matrix(x1) * x2);
}

double CantileverModel::potential_energy(const Vector6& x1) const {
  const Kinematics k(*this, x1);
  const double gravity = S1_ * k.s1 + k.c1 * boom1_.A.dot(k.q1) +
                         m2_total_ * (l1_ * k.s1 + k.W1 * k.c1) + S2_ * k.s2 + k.c2 * k.A2q;
  const double bending = 0.5 * (k.q1.dot(boom1_.K * k.q1) + k.q2.dot(boom2_.K * k.q2));
  return g_ * gravity + bending;
}

}  // namespace boomsim::sim
