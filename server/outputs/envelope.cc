// The envelope's outcome in the run's files and messages.
#include "server/outputs/envelope.h"

#include <cstdio>

#include "sim/envelope.h"

namespace boomsim::server {
namespace {

using nlohmann::json;

std::string g(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

}  // namespace

const char* run_ended(const sim::EnvelopeOutcome& envelope) {
  return envelope.stopped ? "envelope" : "end";
}

std::string violation_line(const sim::EnvelopeViolation& v) {
  std::string out = v.what + (v.below ? " below " : " above ") + v.key + " = " + g(v.limit) + " " +
                    v.unit + " from t = " + g(v.first_time) + " s";
  if (!v.first_where.empty()) out += " (" + v.first_where + ")";
  out += "; worst " + g(v.worst_value) + " " + v.unit + " at t = " + g(v.worst_time) + " s; " +
         g(v.time_outside) + " s outside";
  return out;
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
  sim::LowestPoint lowest{INFINITY, 0, 0};
  double lowest_t = 0;
  for (const sim::Sample& s : trajectory.samples) {
    speed = std::max(speed, s.platform_velocity.norm());
    accel = std::max(accel, s.platform_acceleration.norm());
    const sim::LowestPoint low = sim::lowest_point(trajectory.vehicle, s.x1);
    if (low.y < lowest.y) {
      lowest = low;
      lowest_t = s.t;
    }
  }
  json out = {
      {"on_violation", sim::to_string(e.on_violation)},
      {"stopped", outcome.stopped},
      {"checked", checked},
      {"checked_at", "every output sample"},
      {"violations", violations},
      {"peak_platform_speed", speed},
      {"peak_platform_accel", accel},
      {"lowest_point", {{"y", lowest.y}, {"t", lowest_t}, {"boom", lowest.boom}, {"s", lowest.s}}}};
  out["stopped_at"] = outcome.stopped ? json(outcome.stopped_at) : json(nullptr);
  return out;
}

}  // namespace boomsim::server
