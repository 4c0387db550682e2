// Static load cases of the chassis on its outriggers, in the style of EN 280: along the job's
// reference, the booms held at their joints with their modes at rest under the case's loads,
// the rated load times an overload factor, a horizontal manual force at the platform and wind on
// basket and booms, in each direction that can reduce stability. Each case gives the support
// reactions and the stability margin at every step; the smallest over all cases is the worst.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "sim/chassis.h"
#include "sim/simulate.h"

namespace boomsim::sim {

// One load case: the load at the platform (the job's rated load times `load_factor`), and the
// horizontal manual force [N] and wind speed [m/s] at the platform and on the booms, signed
// along x (+: toward the front pad).
struct StabilityCase {
  std::string name;  // e.g. "overload+front"
  std::string description;
  double load_factor = 1;
  double manual_force = 0;
  double wind_speed = 0;
};

// The cases of a scenario: the rated load alone; the load times [envelope] overload_factor; and
// with each of those loads, the manual force and the wind both toward the front, and both toward
// the rear (each leaves out what is 0 or 1).
std::vector<StabilityCase> stability_cases(const Scenario& s);

struct StabilityPoint {
  double t = 0;                                        // on the reference [s]
  Vector6 pose = Vector6::Zero();                      // θ1, θ2 and the modes' static deflection
  Eigen::Vector2d platform = Eigen::Vector2d::Zero();  // true, with the static deflection [m]
  SupportReactions reactions;
  bool solved = true;  // the static sag settled and everything is finite
};

struct StabilityCaseResult {
  StabilityCase load_case;
  std::vector<StabilityPoint> points;
  std::size_t worst = 0;  // the point of the smallest margin
};

struct StabilityStudy {
  std::vector<StabilityCaseResult> cases;
  std::size_t worst_case = 0;     // the case of the smallest margin
  double step = 0;                // [s]
  bool booms_catch_wind = false;  // [disturbance] boom_area_per_length > 0
};

// The margin of one case at the reference's pose at t: the modes' static deflection solved by
// Newton's method on the modal equations (to 1e-12 of the modes' scale).
StabilityPoint static_point(const Scenario& s, const StabilityCase& c, double t);

// `boomsim stability`'s poses along the reference (duration / envelope.stability_step) at most.
inline constexpr double kMaxStabilityPoses = 1e5;

// What makes the cases impossible to evaluate: no chassis, or a step giving more than
// kMaxStabilityPoses poses; {key, what, accepted}, none where they can be.
struct StabilityRefusal {
  std::string key, what, accepted;
};
std::optional<StabilityRefusal> stability_refusal(const Scenario& s);

// The poses' times: 0, step, 2 step, …, and the duration (once: a multiple of the step that
// rounds just below it is the duration); their count, without making them.
std::vector<double> stability_times(double duration, double step);
double stability_pose_count(double duration, double step);

// Every case at every one of stability_times. Needs [vehicle.chassis]. An error names the case
// and the time where the static sag did not settle.
tl::expected<StabilityStudy, std::string> evaluate_stability_cases(const Scenario& s);

}  // namespace boomsim::sim
