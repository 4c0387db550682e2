// The vehicle's envelope during a run: the ground, the joint ranges, the platform's speed and
// acceleration. Each sample is checked as it is recorded; a run told to stop ends at the first
// sample outside, one told to warn runs on and lists every limit crossed.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "sim/enum_names.h"
#include "sim/parameters.h"
#include "sim/path.h"
#include "sim/trajectory.h"

namespace boomsim::sim {

using boomsim::to_string;

enum class OnViolation { stop, warn };

struct EnvelopeSettings {
  // The ground's height in the boom plane [m] (the boom foot at 0): no point of either boom, nor
  // the platform, may go below it.
  double ground = -2.0;
  // [m/s]; 0: none. EN 280 limits the platform to 0.4 m/s, but the job language's defaults are
  // the paper's job, whose move peaks at 14.5 m/s: a user sets the vehicle's own limit.
  double platform_speed = 0;
  double platform_accel = 0;  // [m/s²]; 0: none
  // The chassis's stability margin at least this, where [vehicle.chassis] is given.
  double min_stability_margin = 0;
  OnViolation on_violation = OnViolation::stop;
  // The static load cases of `boomsim stability` (sim/stability_cases.h), in the style of EN 280:
  // the rated load's factor, the manual force at the platform [N], the wind [m/s] and the step
  // along the reference [s]. The standard that applies to a vehicle sets its own figures.
  double overload_factor = 1.25;
  double manual_force = 200;
  double case_wind_speed = 12.5;
  double stability_step = 0.1;

  bool operator==(const EnvelopeSettings&) const = default;
};

// The lowest point of the bent booms and the platform at x1 (LowestPoint, sim/trajectory.h).
// Each boom at its ends and 64 points between (the deflection is two smooth modes: the lowest
// point between two of them lies within 1e-4 of the modes' amplitude of the one found).
LowestPoint lowest_point(const VehicleParameters& p, const Vector6& x1);

class EnvelopeMonitor {
 public:
  EnvelopeMonitor(const EnvelopeSettings& envelope, const JointRanges& ranges,
                  const VehicleParameters& vehicle, bool chassis)
      : envelope_(envelope), ranges_(ranges), vehicle_(vehicle), chassis_(chassis) {}

  // Checks the sample (interval: the time since the previous one); true where the run must stop.
  bool observe(const Sample& s, double interval);
  EnvelopeOutcome outcome() const { return outcome_; }

 private:
  // `value` against [lo, hi] (either may be absent) for the limit `key`.
  void check(const Sample& s, double interval, const char* key, const char* what, const char* unit,
             double value, std::optional<double> lo, std::optional<double> hi,
             const std::string& where);

  EnvelopeSettings envelope_;
  JointRanges ranges_;
  VehicleParameters vehicle_;
  bool chassis_ = false;
  EnvelopeOutcome outcome_;
  bool outside_now_ = false;
};

}  // namespace boomsim::sim

namespace boomsim {

template <>
struct EnumNames<sim::OnViolation> {
  static constexpr std::array<std::pair<sim::OnViolation, const char*>, 2> names = {{
      {sim::OnViolation::stop, "stop"},
      {sim::OnViolation::warn, "warn"},
  }};
};

}  // namespace boomsim
