// Closed-form drive responses: the ramp of a slew-limited lag, then its exponential.
#include "sim/actuators.h"

#include <algorithm>
#include <cmath>

namespace boomsim::sim {

double saturate(double command, double limit) {
  return limit > 0 ? std::clamp(command, -limit, limit) : command;
}

void Drive::start(double t0, double value0, double target) {
  t0_ = t0;
  value0_ = value0;
  target_ = target;
  ramp_end_ = t0;
  ramp_sign_ = 0;
  value_switch_ = value0;
  if (bandwidth_ > 0 && rate_limit_ > 0) {
    const double gap = std::abs(target - value0);
    const double linear = rate_limit_ / bandwidth_;  // where b |target − Q| = R
    if (gap > linear) {
      ramp_sign_ = target > value0 ? 1.0 : -1.0;
      ramp_end_ = t0 + (gap - linear) / rate_limit_;
      value_switch_ = target - ramp_sign_ * linear;
    }
  }
}

double Drive::value(double t) const {
  if (!(bandwidth_ > 0)) return target_;
  if (t < ramp_end_) return value0_ + ramp_sign_ * rate_limit_ * (t - t0_);
  const double from = ramp_end_, v = value_switch_;
  return target_ + (v - target_) * std::exp(-bandwidth_ * (t - from));
}

}  // namespace boomsim::sim
