// What the controller sees: the joint angle where the encoder reads it (the chord, as the paper
// assumes, or the boom's tangent at its root, where the modes leak in), encoder quantisation,
// and white Gaussian noise drawn once per controller sample from a seeded generator.
#pragma once

#include <cstdint>
#include <random>

#include "sim/enum_names.h"
#include "sim/parameters.h"

namespace boomsim::sim {

using boomsim::to_string;

// chord: θ_j, the model's coordinate; root_tangent: θ_j + Σ_i (iπ/l_j) q_ji, the tangent of the
// bent boom at its joint (what an encoder on the joint reads); θ_j itself for clamped-free modes,
// whose booms are clamped at their roots at θ_j.
enum class JointAngle { chord, root_tangent };

struct SensorSettings {
  // Standard deviations of the measurement noise [rad, rad/s, m, m/s]; 0: none.
  double sigma_theta = 0, sigma_theta_dot = 0, sigma_q = 0, sigma_q_dot = 0;
  std::uint64_t seed = 1;
  long counts_per_rev = 0;  // encoder resolution on θ; 0: exact
  JointAngle joint_angle = JointAngle::chord;

  bool noisy() const {
    return sigma_theta > 0 || sigma_theta_dot > 0 || sigma_q > 0 || sigma_q_dot > 0;
  }
  // Anything that makes what the controller sees differ from the state.
  bool any() const { return noisy() || counts_per_rev > 0 || joint_angle != JointAngle::chord; }
  bool operator==(const SensorSettings&) const = default;
};

// The joint angles and rates an encoder at each joint reads (x1, x2 with θ_j replaced by the
// root tangent): exact, without noise.
void root_tangent(const VehicleParameters& p, Vector6& x1, Vector6& x2);

// θ rounded to the nearest of counts_per_rev steps a revolution.
double quantise(double theta, long counts_per_rev);

// The measurement chain: angle definition, noise, quantisation (in that order: the encoder
// quantises what it reads).
class Sensors {
 public:
  Sensors(const SensorSettings& s, const VehicleParameters& vehicle);
  // What the controller sees of the state (x1, x2 replaced). Each call draws the next noise.
  void measure(Vector6& x1, Vector6& x2);

 private:
  double gaussian();  // standard normal, Marsaglia's polar method on the 64-bit Mersenne Twister

  SensorSettings s_;
  VehicleParameters vehicle_;
  std::mt19937_64 random_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace boomsim::sim

namespace boomsim {

template <>
struct EnumNames<sim::JointAngle> {
  static constexpr std::array<std::pair<sim::JointAngle, const char*>, 2> names = {{
      {sim::JointAngle::chord, "chord"},
      {sim::JointAngle::root_tangent, "root-tangent"},
  }};
};

}  // namespace boomsim
