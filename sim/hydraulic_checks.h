// compile's checks of hydraulic drives: the values together (areas, pressures, the actuation),
// the cylinders' reach at the initial pose and along the reference, and the default force gains.
#pragma once

#include <vector>

#include "sim/compile.h"

namespace boomsim::sim {

// Times along the reference at which the reach is checked: this many, evenly over the run, and
// its end (a stated resolution: duration / kReachChecks).
inline constexpr int kReachChecks = 2000;

// With actuators.kind = "hydraulic": the problems of the cylinders and supply as written, of
// their reach (each cylinder's length within its stroke and its moment arm |∂L/∂θ| at least
// kMinMomentArm at the initial pose and at the rigid poses of the reference); where there are
// none, the force gains resolved (the job's, or each cylinder's default at the initial pose).
void check_hydraulics(Scenario& sc, std::vector<Problem>& out);

}  // namespace boomsim::sim
