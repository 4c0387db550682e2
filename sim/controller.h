// The backstepping law (6) of the paper, computed with the controller's own model of the vehicle.
#pragma once

#include "sim/enum_names.h"
#include "sim/model.h"
#include "sim/parameters.h"
#include "sim/reference.h"

namespace boomsim::sim {

using boomsim::to_string;

enum class ControllerKind { backstepping, none };
// Which generalized forces reach the plant: all six (the paper) or the joint torques Q1, Q2 only.
enum class Actuation { full, joints };

struct ControllerSettings {
  ControllerKind kind = ControllerKind::backstepping;
  double c1 = 20.0;
  double c2 = 20.0;
  Actuation actuation = Actuation::full;
  // The law as it runs: evaluated every sample_period (0: continuously) and applied `delay`
  // after its sample, held in between (zero-order hold).
  double sample_period = 0;  // [s]
  double delay = 0;          // [s]
  VehicleParameters
      model;  // the controller's model; the plant's values unless a job says otherwise

  bool operator==(const ControllerSettings&) const = default;
};

// Backstepping errors z1 = x1 − r, z2 = x2 − α1 − ṙ with α1 = −c1 z1.
struct TrackingErrors {
  Vector6 z1;
  Vector6 z2;
};
TrackingErrors tracking_errors(double c1, const Vector6& x1, const Vector6& x2,
                               const ReferenceSample& ref);

// V2 = ½ z1ᵀz1 + ½ z2ᵀz2.
double lyapunov_function(double c1, const Vector6& x1, const Vector6& x2,
                         const ReferenceSample& ref);

// Law (6) with the controller's own model (kind "none" applies nothing).
class BacksteppingController {
 public:
  explicit BacksteppingController(const ControllerSettings& settings);

  const ControllerSettings& settings() const { return settings_; }
  // The generalized forces the law commands (zeros where the actuation has no actuator).
  Vector6 forces(const Vector6& x1, const Vector6& x2, const ReferenceSample& ref) const;

 private:
  ControllerSettings settings_;
  BoomModel model_;
};

}  // namespace boomsim::sim

namespace boomsim {

template <>
struct EnumNames<sim::ControllerKind> {
  static constexpr std::array<std::pair<sim::ControllerKind, const char*>, 2> names = {{
      {sim::ControllerKind::backstepping, "backstepping"},
      {sim::ControllerKind::none, "none"},
  }};
};

template <>
struct EnumNames<sim::Actuation> {
  static constexpr std::array<std::pair<sim::Actuation, const char*>, 2> names = {{
      {sim::Actuation::full, "full"},
      {sim::Actuation::joints, "joints"},
  }};
};

}  // namespace boomsim
