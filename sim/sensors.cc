// The measurement chain. The generator is the standard's mt19937_64 (its output sequence is fixed
// by the standard); the normal deviates are drawn here, not by std::normal_distribution, whose
// algorithm each library chooses: the same seed gives the same run everywhere.
#include "sim/sensors.h"

#include <cmath>
#include <numbers>

namespace boomsim::sim {

void root_tangent(const VehicleParameters& p, Vector6& x1, Vector6& x2) {
  if (p.modes == ModeFamily::clamped_free) return;  // θ_j is the tangent at the clamped root
  const double k1 = std::numbers::pi / p.l1, k2 = std::numbers::pi / p.l2;
  x1[kTheta1] += k1 * (x1[kQ11] + 2 * x1[kQ12]);
  x1[kTheta2] += k2 * (x1[kQ21] + 2 * x1[kQ22]);
  x2[kTheta1] += k1 * (x2[kQ11] + 2 * x2[kQ12]);
  x2[kTheta2] += k2 * (x2[kQ21] + 2 * x2[kQ22]);
}

double quantise(double theta, long counts_per_rev) {
  if (counts_per_rev <= 0) return theta;
  const double step = 2 * std::numbers::pi / static_cast<double>(counts_per_rev);
  return step * std::round(theta / step);
}

Sensors::Sensors(const SensorSettings& s, const VehicleParameters& vehicle)
    : s_(s), vehicle_(vehicle), random_(s.seed) {}

double Sensors::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Uniform on (-1, 1) from the top 53 bits.
  auto uniform = [&] { return 2.0 * static_cast<double>(random_() >> 11) * 0x1p-53 - 1.0; };
  double u = 0, v = 0, r2 = 0;
  do {
    u = uniform();
    v = uniform();
    r2 = u * u + v * v;
  } while (r2 >= 1.0 || r2 == 0.0);
  const double scale = std::sqrt(-2.0 * std::log(r2) / r2);
  spare_ = v * scale;
  has_spare_ = true;
  return u * scale;
}

void Sensors::measure(Vector6& x1, Vector6& x2) {
  if (s_.joint_angle == JointAngle::root_tangent) root_tangent(vehicle_, x1, x2);
  if (s_.noisy()) {
    // One draw per channel and sample, in a fixed order, whether or not its sigma is zero: the
    // sequence of one channel does not depend on the others' settings.
    for (int i = 0; i < 6; ++i) x1[i] += (i < 2 ? s_.sigma_theta : s_.sigma_q) * gaussian();
    for (int i = 0; i < 6; ++i) x2[i] += (i < 2 ? s_.sigma_theta_dot : s_.sigma_q_dot) * gaussian();
  }
  for (int i = 0; i < 2; ++i) x1[i] = quantise(x1[i], s_.counts_per_rev);
}

}  // namespace boomsim::sim
