// The cylinders' geometry on the bent booms, the valve and chamber equations, the inner force
// loop and the hydraulic natural frequencies (sim/hydraulics.h).
#include "sim/hydraulics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/model.h"

namespace boomsim::sim {
namespace {

using Row6 = Eigen::Matrix<double, 1, 6>;
using Jacobian = Eigen::Matrix<double, 2, 6>;

Eigen::Matrix2d rotation(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return (Eigen::Matrix2d() << c, -s, s, c).finished();
}

Eigen::Vector2d perp(const Eigen::Vector2d& v) {
  return {-v.y(), v.x()};
}

// Mode i (0, 1) of boom j at s: its value and slope (boom_deflection is linear in the q's).
std::pair<double, double> mode(const VehicleParameters& p, int boom, int i, double s) {
  Vector6 unit = Vector6::Zero();
  unit[(boom == 1 ? kQ11 : kQ21) + i] = 1;
  return {boom_deflection(p, boom, unit, s), boom_slope(p, boom, unit, s)};
}

struct Pivot {
  Eigen::Vector2d position;
  Jacobian jacobian = Jacobian::Zero();
};

// A point of boom j at (s, d): R(θ_j) (s − d w', w + d) from the boom's root, the normal turned
// by the boom's slope (first order), and its Jacobian: the rotation's perp on θ_j, the modes'
// shapes on q_j, and for boom 2 the root's own motion (boom 1's bent tip P = R(θ1) (l1, W1)).
Pivot boom_pivot(const VehicleParameters& p, int boom, double s, double d, const Vector6& x1) {
  const double theta = x1[boom == 1 ? kTheta1 : kTheta2];
  const Eigen::Matrix2d R = rotation(theta);
  const double w = boom_deflection(p, boom, x1, s), slope = boom_slope(p, boom, x1, s);
  const Eigen::Vector2d local = R * Eigen::Vector2d(s - d * slope, w + d);
  Pivot out;
  out.position = local;
  out.jacobian.col(boom == 1 ? kTheta1 : kTheta2) = perp(local);
  const int first = boom == 1 ? kQ11 : kQ21;
  for (int i = 0; i < 2; ++i) {
    const auto [phi, dphi] = mode(p, boom, i, s);
    out.jacobian.col(first + i) = R * Eigen::Vector2d(-d * dphi, phi);
  }
  if (boom == 2) {
    const Eigen::Matrix2d R1 = rotation(x1[kTheta1]);
    const Eigen::Vector2d root = boom_point(p, 1, x1, p.l1);
    out.position += root;
    out.jacobian.col(kTheta1) = perp(root);
    for (int i = 0; i < 2; ++i)
      out.jacobian.col(kQ11 + i) = R1 * Eigen::Vector2d(0, mode(p, 1, i, p.l1).first);
  }
  return out;
}

// ±√|Δp|, smoothed near zero (Δp / (Δp² + δ²)^¼) so that the flow's slope stays finite.
double signed_root(double dp) {
  return dp / std::sqrt(std::sqrt(dp * dp + kOrificeSmoothing * kOrificeSmoothing));
}

}  // namespace

double Cylinder::piston_area() const {
  return std::numbers::pi / 4 * bore * bore;
}
double Cylinder::annulus_area() const {
  return std::numbers::pi / 4 * (bore * bore - rod * rod);
}
double HydraulicSupply::valve_coefficient() const {
  return valve_rated_flow / std::sqrt(valve_rated_drop);
}

CylinderGeometry cylinder_geometry(const VehicleParameters& p, const Cylinder& c, int cylinder,
                                   const Vector6& x1) {
  Pivot base, rod;
  if (cylinder == 1) {
    base.position = {c.base[0], c.base[1]};
    rod = boom_pivot(p, 1, c.rod_end[0], c.rod_end[1], x1);
  } else {
    base = boom_pivot(p, 1, p.l1 + c.base[0], c.base[1], x1);
    rod = boom_pivot(p, 2, c.rod_end[0], c.rod_end[1], x1);
  }
  const Eigen::Vector2d span = rod.position - base.position;
  CylinderGeometry out;
  out.length = span.norm();
  if (out.length > 0)
    out.gradient = (span / out.length).transpose() * (rod.jacobian - base.jacobian);
  return out;
}

Eigen::Vector2d pressure_forces(const HydraulicSettings& h, const Eigen::Vector4d& pressures) {
  Eigen::Vector2d F;
  for (int j = 0; j < 2; ++j) {
    const Cylinder& c = h.cylinders[j];
    F[j] = pressures[2 * j] * c.piston_area() - pressures[2 * j + 1] * c.annulus_area();
  }
  return F;
}

HydraulicForces hydraulic_forces(const VehicleParameters& p, const HydraulicSettings& h,
                                 const Vector6& x1, const Vector6& x2, const HydraulicState& s) {
  const HydraulicSupply& o = h.supply;
  const double K = o.valve_coefficient();
  const double relief_gain =
      kReliefFlowFactor * o.valve_rated_flow / ((1 - kReliefCrackFraction) * o.relief_pressure);
  const double crack = kReliefCrackFraction * o.relief_pressure;
  HydraulicForces out;
  for (int j = 0; j < 2; ++j) {
    const Cylinder& c = h.cylinders[j];
    const CylinderGeometry g = cylinder_geometry(p, c, j + 1, x1);
    const double L = g.length, v = g.gradient.dot(x2);
    const double AA = c.piston_area(), AB = c.annulus_area();
    const double pA = s.pressures[2 * j], pB = s.pressures[2 * j + 1], u = s.spool[j];
    // The 4/3 critical-centre valve: u > 0 opens P→A and B→T, u < 0 A→T and P→B.
    double qA = 0, qB = 0;  // into A, out of B
    if (u >= 0) {
      qA = K * u * signed_root(o.supply_pressure - pA);
      qB = K * u * signed_root(pB - o.tank_pressure);
    } else {
      qA = K * u * signed_root(pA - o.tank_pressure);
      qB = K * u * signed_root(o.supply_pressure - pB);
    }
    const double leak = o.leakage * (pA - pB);
    const double rA = relief_gain * std::max(0.0, pA - crack);
    const double rB = relief_gain * std::max(0.0, pB - crack);
    const double VA = o.dead_volume + AA * std::max(0.0, L - c.stroke[0]);
    const double VB = o.dead_volume + AB * std::max(0.0, c.stroke[1] - L);
    double dA = o.bulk_modulus / VA * (qA - AA * v - leak - rA);
    double dB = o.bulk_modulus / VB * (-qB + AB * v + leak - rB);
    // No negative pressure: a chamber emptying below kCavitationPressure slows to a stop at 0
    // (a vapour cavity takes the volume; it is not tracked, so refilling is immediate).
    if (dA < 0) dA *= std::clamp(pA / kCavitationPressure, 0.0, 1.0);
    if (dB < 0) dB *= std::clamp(pB / kCavitationPressure, 0.0, 1.0);
    double F = pA * AA - pB * AB - o.friction.viscous * v -
               o.friction.coulomb * std::tanh(v / kCoulombSpeed);
    if (L > c.stroke[1]) F -= kEndStopStiffness * (L - c.stroke[1]) + kEndStopDamping * v;
    if (L < c.stroke[0]) F += kEndStopStiffness * (c.stroke[0] - L) - kEndStopDamping * v;
    out.Q += F * g.gradient.transpose();
    out.length[j] = L;
    out.speed[j] = v;
    out.force[j] = F;
    out.pressure_rate.segment<2>(2 * j) << dA, dB;
    out.valve_flow.segment<2>(2 * j) << qA, qB;
    out.relief_flow.segment<2>(2 * j) << rA, rB;
    // The pump delivers into the supply edge, the tank takes the return edge.
    const double from_pump = u >= 0 ? qA : -qB, to_tank = u >= 0 ? qB : -qA;
    out.supply_power[j] = o.supply_pressure * from_pump - o.tank_pressure * to_tank;
  }
  return out;
}

Eigen::Vector2d spool_commands(const VehicleParameters& p, const HydraulicSettings& h,
                               const Vector6& x1_measured, const Eigen::Vector2d& U,
                               const Eigen::Vector4d& pressures, const ReferenceSample& ref) {
  const HydraulicSupply& o = h.supply;
  Vector6 rigid = Vector6::Zero(), reference = Vector6::Zero();
  rigid.head<2>() = x1_measured.head<2>();
  reference.head<2>() = ref.r.head<2>();
  Eigen::Matrix2d J, J_ref;  // J(i, k) = ∂L_i/∂θ_k
  for (int j = 0; j < 2; ++j) {
    J.row(j) = cylinder_geometry(p, h.cylinders[j], j + 1, rigid).gradient.head<2>();
    J_ref.row(j) = cylinder_geometry(p, h.cylinders[j], j + 1, reference).gradient.head<2>();
  }
  const Eigen::Vector2d demanded = J.transpose().partialPivLu().solve(U);
  const Eigen::Vector2d speed_ref = J_ref * ref.r_dot.head<2>();
  const Eigen::Vector2d measured = pressure_forces(h, pressures);
  const double K = o.valve_coefficient();
  const double floor = 0.05 * (o.supply_pressure - o.tank_pressure);
  Eigen::Vector2d u;
  for (int j = 0; j < 2; ++j) {
    const Cylinder& c = h.cylinders[j];
    // The supply edge's flow A L̇ at the pressure drop across it now.
    const double v = speed_ref[j];
    const double drop =
        v >= 0 ? o.supply_pressure - pressures[2 * j] : o.supply_pressure - pressures[2 * j + 1];
    const double area = v >= 0 ? c.piston_area() : c.annulus_area();
    const double feed_forward = area * v / (K * std::sqrt(std::max(drop, floor)));
    u[j] = std::clamp(feed_forward + h.force_gain[j] * (demanded[j] - measured[j]), -1.0, 1.0);
  }
  return u;
}

std::array<HydraulicMode, 2> hydraulic_modes(const VehicleParameters& p, const HydraulicSettings& h,
                                             double theta1, double theta2) {
  Vector6 x1 = Vector6::Zero();
  x1[kTheta1] = theta1;
  x1[kTheta2] = theta2;
  const Matrix6 M = BoomModel(p).mass_matrix(x1);
  const HydraulicSupply& o = h.supply;
  const double K = o.valve_coefficient();
  const double flow_gain = K * std::sqrt(0.5 * (o.supply_pressure - o.tank_pressure));
  const double valve_omega = 2 * std::numbers::pi * o.valve_bandwidth;
  std::array<HydraulicMode, 2> out;
  for (int j = 0; j < 2; ++j) {
    const Cylinder& c = h.cylinders[j];
    const CylinderGeometry g = cylinder_geometry(p, c, j + 1, x1);
    const double AA = c.piston_area(), AB = c.annulus_area();
    const double VA = o.dead_volume + AA * std::max(0.0, g.length - c.stroke[0]);
    const double VB = o.dead_volume + AB * std::max(0.0, c.stroke[1] - g.length);
    HydraulicMode& m = out[j];
    m.stiffness = o.bulk_modulus * (AA * AA / VA + AB * AB / VB);
    // Cylinder 2 turns θ2 alone; cylinder 1 turns both booms together (joint 2 held).
    const double inertia = j == 1 ? M(1, 1) : M(0, 0) + 2 * M(0, 1) + M(1, 1);
    const double arm = j == 1 ? g.gradient[kTheta2] : g.gradient[kTheta1] + g.gradient[kTheta2];
    m.mass = inertia / (arm * arm);
    m.omega = std::sqrt(m.stiffness / m.mass);
    // Ḟ = g u − k_h L̇ with g = β K_q (A_A/V_A + A_B/V_B), m_eq L̈ = F: s² + g k_f s + ω_h² with
    // u = k_f (F_d − F); k_f for a damping ratio of 0.7, the force loop's crossover g k_f kept
    // at or below half the spool's bandwidth.
    const double gain = o.bulk_modulus * flow_gain * (AA / VA + AB / VB);
    m.force_gain = std::min(2 * 0.7 * m.omega, 0.5 * valve_omega) / gain;
  }
  return out;
}

Eigen::Vector4d holding_pressures(const VehicleParameters& p, const HydraulicSettings& h,
                                  const Vector6& x1) {
  const Vector6 rest = BoomModel(p).bias_forces(x1, Vector6::Zero());
  Eigen::Matrix2d J;
  for (int j = 0; j < 2; ++j)
    J.row(j) = cylinder_geometry(p, h.cylinders[j], j + 1, x1).gradient.head<2>();
  const Eigen::Vector2d F = J.transpose().partialPivLu().solve(rest.head<2>());
  const HydraulicSupply& o = h.supply;
  const double sum = o.supply_pressure + o.tank_pressure;
  Eigen::Vector4d out;
  for (int j = 0; j < 2; ++j) {
    // p_A A_A − p_B A_B = F with p_A + p_B = p_S + p_T: the null of a matched valve, loaded.
    const Cylinder& c = h.cylinders[j];
    const double AA = c.piston_area(), AB = c.annulus_area();
    const double pA = (F[j] + sum * AB) / (AA + AB);
    out[2 * j] = pA;
    out[2 * j + 1] = sum - pA;
  }
  return out;
}

}  // namespace boomsim::sim
