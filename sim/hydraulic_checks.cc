// The checks of hydraulic drives that need the values together or the motion
// (sim/hydraulic_checks.h).
#include "sim/hydraulic_checks.h"

#include <cmath>
#include <string>

#include "sim/hydraulics.h"
#include "sim/number_text.h"

namespace boomsim::sim {
namespace {

// The problems name their keys from [actuators] down, so that the reader finds their places.
std::string cylinder_key(int j, const char* key) {
  return "cylinder" + std::to_string(j + 1) + "." + key;
}

void add(std::vector<Problem>& out, std::string section, std::string key, std::string message,
         std::string accepted) {
  out.push_back({std::move(section), std::move(key), std::move(message), std::move(accepted), ""});
}

void check_values(const Scenario& sc, std::vector<Problem>& out) {
  const HydraulicSettings& h = sc.actuators.hydraulic;
  for (int j = 0; j < 2; ++j) {
    const Cylinder& c = h.cylinders[j];
    if (!(c.rod < c.bore)) {
      add(out, "actuators", cylinder_key(j, "rod"),
          "got " + number_text(c.rod) + " m, not thinner than the bore (" + number_text(c.bore) +
              " m)",
          "a rod diameter below the bore");
    }
    if (!(c.stroke[0] < c.stroke[1])) {
      add(out, "actuators", cylinder_key(j, "stroke"),
          "got [" + number_text(c.stroke[0]) + ", " + number_text(c.stroke[1]) + "]",
          "[L_min, L_max] with L_min < L_max, in m");
    }
  }
  const HydraulicSupply& o = h.supply;
  if (!(o.tank_pressure < o.supply_pressure)) {
    add(out, "actuators", "hydraulics.supply_pressure",
        "got " + number_text(o.supply_pressure) + " Pa, not above the tank's " +
            number_text(o.tank_pressure) + " Pa",
        "a supply pressure above tank_pressure");
  }
  if (!(o.supply_pressure <= o.relief_pressure)) {
    add(out, "actuators", "hydraulics.relief_pressure",
        "got " + number_text(o.relief_pressure) + " Pa, below the supply's " +
            number_text(o.supply_pressure) + " Pa",
        "a relief pressure at or above supply_pressure");
  }
  if (sc.controller.actuation != Actuation::joints) {
    add(out, "controller", "actuation",
        "is \"full\": cylinders drive the two joints only (actuators.kind = \"hydraulic\")",
        "\"joints\" with hydraulic drives");
  }
}

// The first rigid pose (the initial one, then the reference's) at which cylinder j leaves its
// stroke or its moment arm vanishes: a problem naming the key.
void check_reach(const Scenario& sc, int j, std::vector<Problem>& out) {
  const Cylinder& c = sc.actuators.hydraulic.cylinders[j];
  const VehicleParameters& p = sc.vehicle;
  const double T = sc.solver.duration;
  auto where = [](double t) {
    return t < 0 ? std::string("at the initial pose")
                 : "at t = " + number_text(t) + " s of the reference";
  };
  for (int k = -1; k <= kReachChecks; ++k) {
    const double t = k < 0 ? -1 : T * k / kReachChecks;
    Vector6 x1 = Vector6::Zero();
    x1.head<2>() = k < 0 ? Eigen::Vector2d(sc.initial.x1.head<2>())
                         : Eigen::Vector2d(evaluate(sc.reference, t).r.head<2>());
    const CylinderGeometry g = cylinder_geometry(p, c, j + 1, x1);
    if (g.length < c.stroke[0] || g.length > c.stroke[1]) {
      add(out, "actuators", cylinder_key(j, "stroke"),
          "the pin-to-pin length is " + number_text(g.length) + " m " + where(t) +
              " (theta1 = " + number_text(x1[0]) + ", theta2 = " + number_text(x1[1]) +
              " rad), outside the stroke [" + number_text(c.stroke[0]) + ", " +
              number_text(c.stroke[1]) + "]",
          "stroke limits that hold the initial pose and every pose of the reference, or pivots "
          "that keep the length within them");
      return;
    }
    // Cylinder 1 turns joint 1 (θ1), cylinder 2 joint 2 (θ2 − θ1, so ∂L2/∂θ2).
    const double arm = std::abs(g.gradient[j == 0 ? kTheta1 : kTheta2]);
    if (arm < kMinMomentArm) {
      add(out, "actuators", cylinder_key(j, "rod_end"),
          "the moment arm |dL/dtheta| is " + number_text(arm) + " m " + where(t) +
              ": the cylinder is nearly in line with its joint and cannot turn it",
          "pivots whose moment arm stays at least " + number_text(kMinMomentArm) +
              " m over the motion");
      return;
    }
  }
}

}  // namespace

void check_hydraulics(Scenario& sc, std::vector<Problem>& out) {
  if (!sc.actuators.hydraulic_drive()) return;
  const std::size_t before = out.size();
  check_values(sc, out);
  if (out.size() != before) return;
  for (int j = 0; j < 2; ++j) check_reach(sc, j, out);
  if (out.size() != before) return;
  HydraulicSettings& h = sc.actuators.hydraulic;
  const auto modes = hydraulic_modes(sc.vehicle, h, sc.initial.x1[kTheta1], sc.initial.x1[kTheta2]);
  for (int j = 0; j < 2; ++j)
    h.force_gain[j] = h.supply.force_gain ? *h.supply.force_gain : modes[j].force_gain;
}

}  // namespace boomsim::sim
