// The joint drives between the controller and the plant (torque drives here; cylinders in
// sim/hydraulics.h): torque saturation, and (fed by a sampled
// controller) a first-order lag with a slew-rate limit, solved in closed form between the
// controller's ticks, so the plant keeps its 12 states and no step crosses a kink.
#pragma once

#include <array>

#include "sim/hydraulics.h"

namespace boomsim::sim {

// 0 (the default) means "none" for every torque field; `kind = hydraulic` drives the joints by
// cylinders instead (sim/hydraulics.h), and the torque fields are then unused.
struct ActuatorSettings {
  ActuatorKind kind = ActuatorKind::torque;
  HydraulicSettings hydraulic;                  // kind hydraulic only
  std::array<double, 2> torque_limit = {0, 0};  // |Q_j| at most this [N m]
  std::array<double, 2> rate_limit = {0, 0};    // |dQ_j/dt| at most this [N m/s]; needs bandwidth
  std::array<double, 2> bandwidth = {0, 0};     // 1 / time constant of the drive's lag [rad/s]

  bool hydraulic_drive() const { return kind == ActuatorKind::hydraulic; }
  // Torque drives with a limit, a lag or a slew.
  bool any() const {
    for (int j = 0; j < 2; ++j) {
      if (torque_limit[j] > 0 || rate_limit[j] > 0 || bandwidth[j] > 0) return true;
    }
    return false;
  }
  bool operator==(const ActuatorSettings&) const = default;
};

// The command clamped to the torque limit (a limit of 0: none).
double saturate(double command, double limit);

// One joint's drive following a constant target from (t0, value0): with no bandwidth it jumps to
// the target; with a bandwidth b it follows dQ/dt = b (target − Q), and with a rate limit R too,
// dQ/dt = clamp(b (target − Q), −R, R): a ramp at R until |target − Q| = R / b, then the
// exponential. Every value it takes lies between value0 and the target.
class Drive {
 public:
  Drive() = default;
  Drive(double bandwidth, double rate_limit) : bandwidth_(bandwidth), rate_limit_(rate_limit) {}

  void start(double t0, double value0, double target);
  double value(double t) const;
  // True while the rate limit binds (the ramp), in [t0, switch_time()).
  bool slewing(double t) const { return t < ramp_end_ && t >= t0_; }
  // Where the ramp ends and the exponential begins (t0 when there is no ramp): a kink of Q(t),
  // where the integration restarts.
  double switch_time() const { return ramp_end_; }
  double target() const { return target_; }

 private:
  double bandwidth_ = 0, rate_limit_ = 0;
  double t0_ = 0, value0_ = 0, target_ = 0;
  double ramp_end_ = 0;      // the ramp lasts [t0, ramp_end)
  double ramp_sign_ = 0;     // its direction
  double value_switch_ = 0;  // Q at ramp_end
};

}  // namespace boomsim::sim
