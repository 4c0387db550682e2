// The warnings of a valid job: each rule reads what the job wrote (so that it has a place in the
// file) and the compiled scenario (what the run will do), and says what is suspected and the unit.
#include "server/job/warnings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>

#include <toml++/toml.h>

#include "server/base/number_format.h"
#include "server/base/text.h"
#include "server/job/job.h"
#include "sim/model.h"

namespace boomsim::server {
namespace {

class Warnings {
 public:
  Warnings(const toml::table& root, std::string_view file) : root_(root), file_(file) {}

  // The node of a dotted path as written ("vehicle.theta1_range[0]"), or null.
  const toml::node* written(std::string_view path) const { return root_.at_path(path).node(); }
  std::optional<double> number(std::string_view path) const {
    const toml::node* node = written(path);
    return node ? node->value<double>() : std::nullopt;
  }

  // A warning at the first of `places` the job wrote (else the file's start), named `key`.
  void add(std::initializer_list<std::string_view> places, std::string_view key,
           std::string message) {
    JobWarning w{file_, 1, 1, std::string(key), std::move(message)};
    for (std::string_view place : places) {
      if (const toml::node* node = written(place)) {
        w.line = std::max<long>(node->source().begin.line, 1);
        w.column = std::max<long>(node->source().begin.column, 1);
        break;
      }
    }
    out_.push_back(std::move(w));
  }
  std::vector<JobWarning> take() {
    std::stable_sort(out_.begin(), out_.end(), [](const JobWarning& a, const JobWarning& b) {
      return std::pair(a.line, a.column) < std::pair(b.line, b.column);
    });
    return std::move(out_);
  }

 private:
  const toml::table& root_;
  std::string file_;
  std::vector<JobWarning> out_;
};

constexpr double kPi = std::numbers::pi;

// A derived number as a message shows it: 5 significant digits (37668.75 N·m, 1.0472 rad).
std::string shown(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.5g", v);
  return text;
}

// Angles beyond ±2π (a whole number of tens, 60 or 90, is the common case): degrees.
void check_angles(Warnings& w) {
  static const char* const kAngles[] = {
      "initial.theta1",          "initial.theta2",          "reference.theta1",
      "reference.theta2",        "reference.theta1_start",  "reference.theta1_end",
      "reference.theta2_start",  "reference.theta2_end",    "vehicle.theta1_range[0]",
      "vehicle.theta1_range[1]", "vehicle.theta2_range[0]", "vehicle.theta2_range[1]",
      "vehicle.joint2_range[0]", "vehicle.joint2_range[1]"};
  for (const char* key : kAngles) {
    const std::optional<double> v = w.number(key);
    if (!v || std::abs(*v) <= kMaxLikelyAngle) continue;
    const bool tens = std::abs(*v) > kPi && *v == 10 * std::round(*v / 10);
    w.add({key}, key,
          format_number(*v) + " rad is beyond ±2π" + (tens ? ", a whole number of tens" : "") +
              ": degrees? the unit is rad (" + format_number(*v) + "° is " + shown(*v * kPi / 180) +
              " rad)");
  }
}

// A controller period or delay of 50 ms or more, written as a whole number of ms: ms.
void check_periods(Warnings& w) {
  for (const char* key : {"controller.sample_period", "controller.delay"}) {
    const std::optional<double> v = w.number(key);
    if (!v || *v < kMinLikelyMilliseconds) continue;
    w.add({key}, key,
          format_number(*v) + " s is " + format_number(kMinLikelyMilliseconds) +
              " s or more, slow for a boom controller: ms? the unit is s (" + format_number(*v) +
              " ms is " + shown(*v / 1000) + " s)");
  }
}

// A torque limit below what holds the booms at the initial pose: kN·m.
void check_torque_limits(Warnings& w, const sim::Scenario& sc) {
  const Eigen::Vector2d hold = holding_torques(sc.vehicle, sc.initial.x1);
  const bool array = w.written("actuators.torque_limit[0]") != nullptr;
  for (int j = 0; j < 2; ++j) {
    const double limit = sc.actuators.torque_limit[j];
    if (limit <= 0 || limit >= std::abs(hold[j])) continue;
    const std::string key =
        array ? "actuators.torque_limit[" + std::to_string(j) + "]" : "actuators.torque_limit";
    w.add({key}, key,
          "joint " + std::to_string(j + 1) + "'s limit " + format_number(limit) +
              " N·m is below the " + shown(std::abs(hold[j])) +
              " N·m that gravity needs at the initial pose: it cannot hold the booms: kN·m? the "
              "unit is N·m");
  }
}

// An initial pose more than 1 cm from a path's first waypoint. The pose is the joints' (the rigid
// kinematics of θ1, θ2, as the path's inverse kinematics has it): a start with the booms' static
// sag (clamped-free modes) is on the path.
void check_path_start(Warnings& w, const sim::Scenario& sc) {
  const sim::PlatformPath* path = sc.reference.path();
  if (!path || path->waypoints.empty()) return;
  const Eigen::Vector2d start =
      sim::platform_position(sc.vehicle, sc.initial.x1[0], sc.initial.x1[1]);
  const double off = (start - path->waypoints.front()).norm();
  if (off <= kMaxStartOffPath) return;
  // Named by what the job wrote of the start, else by the waypoint.
  std::string key = "reference.waypoints[0]";
  for (const char* place : {"initial.platform", "initial.theta1", "initial.theta2"}) {
    if (w.written(place)) {
      key = place;
      break;
    }
  }
  w.add({key}, key,
        "the initial platform [" + shown(start.x()) + ", " + shown(start.y()) + "] is " +
            shown(off) + " m from the path's first waypoint [" +
            format_number(path->waypoints.front().x()) + ", " +
            format_number(path->waypoints.front().y()) +
            "]: the booms jump to the path at the start (the unit is m; [initial] platform = the "
            "first waypoint starts on it)");
}

// A run that ends before its move does.
void check_duration(Warnings& w, const sim::Scenario& sc) {
  const double end = move_end(sc.reference);
  const double duration = sc.solver.duration;
  if (end <= duration) return;
  const bool path = sc.reference.path() != nullptr;
  w.add({"simulation.duration", path ? "reference.waypoints" : "reference.end_time"},
        "simulation.duration",
        "the run ends at " + format_number(duration) + " s, before the " +
            (path ? "path" : "move") + " does at " + shown(end) + " s: too short? the unit is s");
}

}  // namespace

std::string JobWarning::text() const {
  std::ostringstream out;
  out << printable(file) << ':' << line << ':' << column << ": " << printable(key)
      << ": warning: " << printable(message);
  return out.str();
}

Eigen::Vector2d holding_torques(const sim::VehicleParameters& vehicle, const sim::Vector6& x1) {
  const sim::Vector6 h = sim::BoomModel(vehicle).bias_forces(x1, sim::Vector6::Zero());
  return h.head<2>();
}

double move_end(const sim::Reference& reference) {
  double end = 0;
  if (const auto* q = std::get_if<sim::Quintic>(&reference.form)) end = q->end_time;
  if (const sim::PlatformPath* path = reference.path()) end = path->plan.end;
  if (end > 0) {
    if (const sim::Shaping* s = reference.shaping()) {
      end += sim::shaper_impulses(s->shaper, s->frequency, s->damping).back().t;
    }
  }
  return end;
}

std::vector<JobWarning> job_warnings(std::string_view text, std::string_view source_name,
                                     const Job& job) {
  toml::table root;
  try {
    root = toml::parse(text);
  } catch (const toml::parse_error&) {
    return {};  // not a valid job: its problems are the validator's
  }
  Warnings w(root, source_name);
  check_angles(w);
  check_periods(w);
  check_torque_limits(w, job.scenario);
  check_path_start(w, job.scenario);
  check_duration(w, job.scenario);
  return w.take();
}

std::string warnings_text(const std::vector<JobWarning>& warnings) {
  std::string out;
  for (const JobWarning& w : warnings) out += w.text() + "\n";
  return out;
}

}  // namespace boomsim::server
