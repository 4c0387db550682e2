// The envelope's outcome in the run's files and messages.
#include "server/outputs/envelope.h"

#include "server/outputs/report.h"
#include "sim/envelope.h"

namespace boomsim::server {
namespace {

using nlohmann::json;

}  // namespace

const char* run_ended(const sim::EnvelopeOutcome& envelope) {
  return envelope.stopped ? "envelope" : "end";
}

std::string violation_line(const sim::EnvelopeViolation& v) {
  const std::string unit = v.unit.empty() ? "" : " " + v.unit;
  std::string out = v.what + (v.below ? " below " : " above ") + v.key + " = " +
                    format_metric(v.limit) + unit + " from t = " + format_metric(v.first_time) +
                    " s";
  if (!v.first_where.empty()) out += " (" + v.first_where + ")";
  out += "; worst " + format_metric(v.worst_value) + unit +
         " at t = " + format_metric(v.worst_time) + " s; " + format_metric(v.time_outside) +
         " s outside";
  return out;
}

json stability_json(const sim::Scenario& scenario, const sim::Trajectory& trajectory) {
  if (!scenario.chassis.given() || trajectory.samples.empty())
    return {{"applies", false}, {"why", "no [vehicle.chassis] (its mass is 0)"}};
  const sim::Sample* worst = &trajectory.samples.front();
  double rear = INFINITY, front = INFINITY;
  for (const sim::Sample& s : trajectory.samples) {
    if (s.stability_margin < worst->stability_margin) worst = &s;
    rear = std::min(rear, s.supports[0]);
    front = std::min(front, s.supports[1]);
  }
  const bool rear_lighter = worst->supports[0] < worst->supports[1];
  return {{"applies", true},
          {"min_margin", worst->stability_margin},
          {"t", worst->t},
          {"lighter_pad", rear_lighter ? "rear" : "front"},
          {"tipping_line", rear_lighter ? "front" : "rear"},
          {"min_R_rear", rear},
          {"min_R_front", front},
          {"units", {{"min_margin", "of the total weight"}, {"min_R_rear, min_R_front", "N"}}},
          {"checked_at", "every output sample"}};
}

std::string what_stopped(const json& manifest) {
  const json* e = manifest.contains("envelope") ? &manifest["envelope"] : nullptr;
  if (e && e->is_object() && e->contains("violations") && (*e)["violations"].is_array() &&
      !(*e)["violations"].empty() && (*e)["violations"][0].is_string())
    return (*e)["violations"][0].get<std::string>();
  return "the run left its envelope";
}

json envelope_json(const sim::Scenario& scenario, const sim::Trajectory& trajectory) {
  const sim::EnvelopeSettings& e = scenario.envelope;
  const sim::EnvelopeOutcome& outcome = trajectory.envelope;
  json checked = {{"ground", e.ground}};
  checked["platform_speed"] = e.platform_speed > 0 ? json(e.platform_speed) : json("none");
  checked["platform_accel"] = e.platform_accel > 0 ? json(e.platform_accel) : json("none");
  checked["min_stability_margin"] =
      scenario.chassis.given() ? json(e.min_stability_margin) : json("no [vehicle.chassis]");
  auto range = [&](const char* name, const auto& r) {
    checked[name] = r ? json::array({(*r)[0], (*r)[1]}) : json("none");
  };
  range("theta1_range", scenario.joint_ranges.theta1);
  range("theta2_range", scenario.joint_ranges.theta2);
  range("joint2_range", scenario.joint_ranges.joint2);
  json violations = json::array();
  for (const sim::EnvelopeViolation& v : outcome.violations) {
    violations.push_back({{"key", v.key},
                          {"what", v.what},
                          {"unit", v.unit},
                          {"limit", v.limit},
                          {"side", v.below ? "below" : "above"},
                          {"first_time", v.first_time},
                          {"first_where", v.first_where},
                          {"worst_value", v.worst_value},
                          {"worst_time", v.worst_time},
                          {"time_outside", v.time_outside},
                          {"text", violation_line(v)}});
  }
  double speed = 0, accel = 0;
  for (const sim::Sample& s : trajectory.samples) {
    speed = std::max(speed, s.platform_velocity.norm());
    accel = std::max(accel, s.platform_acceleration.norm());
  }
  const sim::LowestPoint& lowest = outcome.lowest;
  json out = {{"on_violation", sim::to_string(e.on_violation)},
              {"stopped", outcome.stopped},
              {"checked", checked},
              {"checked_at", "every output sample"},
              {"violations", violations},
              {"peak_platform_speed", speed},
              {"peak_platform_accel", accel},
              {"lowest_point",
               {{"y", lowest.y}, {"t", outcome.lowest_t}, {"boom", lowest.boom}, {"s", lowest.s}}}};
  out["stopped_at"] = outcome.stopped ? json(outcome.stopped_at) : json(nullptr);
  return out;
}

}  // namespace boomsim::server
