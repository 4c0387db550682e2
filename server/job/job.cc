// Job-file parsing and validation: every problem names the file, line, column and key, and says
// what is accepted. Unknown keys are errors (they are typos), checked before anything runs.
#include "server/job/job.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <optional>
#include <sstream>
#include <tuple>
#include <utility>

#include <toml++/toml.h>

#include "server/base/number_format.h"
#include "server/job/validator.h"
#include "sim/integrators.h"
#include "sim/method_choice.h"

namespace boomsim::server {
namespace {

constexpr Bound kLength{0, 1000, true};
constexpr Bound kMass{0, 1e7, true};
constexpr Bound kLoad{0, 1e7};
constexpr Bound kGravity{0, 1000};
constexpr Bound kStiffness{0, 1e15, true};
constexpr Bound kDampingRatio{0, 100};
constexpr Bound kAngle{-100, 100};
constexpr Bound kRate{-1e4, 1e4};
constexpr Bound kDeflection{-10, 10};
constexpr Bound kGain{0, 1e12, true};
constexpr Bound kTime{0, 1e6};
constexpr Bound kTorque{0, 1e9};
constexpr Bound kTorqueRate{0, 1e12};
constexpr Bound kBandwidth{0, 1e6};
constexpr std::size_t kMaxPayloadSteps = 1000;
// Commands computed and not yet applied (delay / sample_period): each is held until it applies.
constexpr double kMaxCommandsInFlight = 1e5;

// "1.5", "an array of 3", "a string": what a node holds, for "got ..." messages.
std::string describe_node(const toml::node& node) {
  if (auto value = node.value<double>(); node.is_number() && value) return format_number(*value);
  if (const toml::array* arr = node.as_array()) return "an array of " + std::to_string(arr->size());
  return type_name(node.type());
}

// A number for both joints (or booms), or an array of two: damping = 0.02, torque_limit = [a, b].
void number_pair(Validator& v, const toml::table& t, std::string_view path, std::string_view name,
                 std::array<double, 2>& out, Bound bound, std::string_view what,
                 std::string_view pair) {
  const toml::node* node = t.get(name);
  if (!node) return;
  const std::string key = Validator::join(path, name);
  const std::string accepted = std::string(what) + " (" + bound.describe() +
                               ") for both, or an array of two: " + std::string(pair);
  if (node->is_number()) {
    double value = 0;
    if (v.number(t, path, name, value, bound)) out = {value, value};
  } else if (auto arr = node->as_array(); arr && arr->size() == 2) {
    for (std::size_t i = 0; i < 2; ++i) {
      const toml::node& item = *arr->get(i);
      auto value = item.value<double>();
      if (!item.is_number() || !value || !std::isfinite(*value) || !bound.contains(*value)) {
        v.problem(item.source(), key + "[" + std::to_string(i) + "]",
                  std::string("got ") +
                      (item.is_number() ? format_number(*value) : type_name(item.type())),
                  accepted);
      } else {
        out[i] = *value;
      }
    }
  } else {
    v.problem(node->source(), key,
              "got " + (node->is_array() ? "an array of " + std::to_string(node->as_array()->size())
                                         : std::string(type_name(node->type()))),
              accepted);
  }
}

const std::vector<std::string_view> kVehicleKeys = {"model", "l1", "l2",  "m1",  "m2",
                                                    "load",  "g",  "EI1", "EI2", "damping"};

void read_vehicle(Validator& v, const toml::table& t, std::string_view path,
                  sim::VehicleParameters& p, sim::JointRanges* ranges = nullptr) {
  std::vector<std::string_view> keys = kVehicleKeys;
  if (ranges) keys.insert(keys.end(), {"theta1_range", "theta2_range"});
  v.reject_unknown_keys(t, path, keys);
  if (ranges) {
    for (auto [key, out] :
         {std::pair{"theta1_range", &ranges->theta1}, {"theta2_range", &ranges->theta2}}) {
      std::array<double, 2> range = {0, 0};
      const toml::node* node = t.get(key);
      if (!node) continue;
      const std::size_t before = v.problems().size();
      number_pair(v, t, path, key, range, kAngle, "an angle in rad", "[lo, hi]");
      if (v.problems().size() != before) continue;
      if (!node->is_array() || !(range[0] < range[1])) {
        v.problem(node->source(), Validator::join(path, key), "got " + describe_node(*node),
                  "an array [lo, hi] of angles in rad with lo < hi");
        continue;
      }
      *out = range;
    }
  }
  v.choice(t, path, "model", p.model);
  v.number(t, path, "l1", p.l1, kLength);
  v.number(t, path, "l2", p.l2, kLength);
  v.number(t, path, "m1", p.m1, kMass);
  v.number(t, path, "m2", p.m2, kMass);
  v.number(t, path, "load", p.load, kLoad);
  v.number(t, path, "g", p.g, kGravity);
  v.number(t, path, "EI1", p.EI1, kStiffness);
  v.number(t, path, "EI2", p.EI2, kStiffness);
  number_pair(v, t, path, "damping", p.damping, kDampingRatio, "a modal damping ratio",
              "[boom1, boom2]");
}

void read_initial(Validator& v, const toml::table& t, sim::InitialState& init) {
  std::vector<std::string> names;
  for (const char* c : sim::kCoordinateNames) names.emplace_back(c);
  for (const char* c : sim::kCoordinateNames) names.push_back(std::string(c) + "_dot");
  names.emplace_back("platform");
  v.reject_unknown_keys(t, "initial", std::vector<std::string_view>(names.begin(), names.end()));
  for (int i = 0; i < 6; ++i) {
    v.number(t, "initial", names[i], init.x1[i], i < 2 ? kAngle : kDeflection);
    v.number(t, "initial", names[i + 6], init.x2[i], kRate);
  }
}

// A point [x, y] in metres; false (with a problem) when it is not one.
bool read_point(Validator& v, const toml::node& node, const std::string& key, Eigen::Vector2d& out,
                std::string_view accepted) {
  const toml::array* arr = node.as_array();
  bool ok = arr && arr->size() == 2;
  for (std::size_t i = 0; ok && i < 2; ++i) {
    auto value = arr->get(i)->value<double>();
    ok = arr->get(i)->is_number() && value && std::isfinite(*value) && std::abs(*value) <= 1e4;
    if (ok) out[static_cast<int>(i)] = *value;
  }
  if (!ok) v.problem(node.source(), key, "got " + describe_node(node), accepted);
  return ok;
}

// reference.kind = "platform-path": the waypoints (checked against the reach of the booms and
// their singular poses, exactly along each segment) and the time law (checked against the limits).
void read_platform_path(Validator& v, const toml::table& t, sim::PlatformPath& path) {
  using sim::PathProfile;
  v.choice(t, "reference", "profile", path.profile);
  v.number(t, "reference", "max_speed", path.max_speed, {0, 100, true});
  v.number(t, "reference", "max_accel", path.max_accel, {0, 1000, true});
  v.number(t, "reference", "dwell", path.dwell, kTime);
  v.number(t, "reference", "start_time", path.start_time, kTime);
  v.choice(t, "reference", "elbow", path.elbow);
  const double l1 = path.l1, l2 = path.l2;
  const std::string reach =
      "a point [x, y] in m with |l1 - l2| < |p| < l1 + l2 (" + format_number(std::abs(l1 - l2)) +
      " to " + format_number(l1 + l2) +
      " m from the boom foot) and |sin(theta1 - theta2)| >= " + format_number(sim::kMinElbowSine) +
      " there";
  const toml::node* node = t.get("waypoints");
  const toml::array* arr = node ? node->as_array() : nullptr;
  if (!arr || arr->size() < 2 || arr->size() > 1000) {
    v.problem(node ? node->source() : t.source(), "reference.waypoints",
              node ? "got " + describe_node(*node) : std::string("is missing"),
              "an array of 2 to 1000 points [x, y] (m, from the boom foot, in the boom plane)");
    return;
  }
  path.waypoints.clear();
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string key = "reference.waypoints[" + std::to_string(i) + "]";
    Eigen::Vector2d p;
    if (!read_point(v, *arr->get(i), key, p, reach)) continue;
    const double d = p.norm();
    if (d <= std::abs(l1 - l2) || d >= l1 + l2) {
      v.problem(arr->get(i)->source(), key,
                "is " + format_number(d) + " m from the boom foot, outside the reach annulus",
                reach);
      continue;
    }
    if (const double sine = sim::elbow_sine(l1, l2, d); sine < sim::kMinElbowSine) {
      v.problem(arr->get(i)->source(), key,
                "is too near a singular pose there: |sin(theta1 - theta2)| = " +
                    format_number(sine) + " (the booms nearly aligned or folded)",
                reach);
      continue;
    }
    if (!path.waypoints.empty() && (p - path.waypoints.back()).norm() < 1e-6) {
      v.problem(arr->get(i)->source(), key, "repeats the waypoint before it",
                "distinct consecutive waypoints (use dwell to wait at one)");
      continue;
    }
    if (!path.waypoints.empty()) {
      // Along the segment |p| ranges from its closest approach to the foot to its far end; the
      // elbow's sine is smallest at one end of that range.
      const Eigen::Vector2d a = path.waypoints.back(), b = p;
      const double u = std::clamp(-a.dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      const double d_min = (a + u * (b - a)).norm(), d_max = std::max(a.norm(), b.norm());
      const double sine = std::min(sim::elbow_sine(l1, l2, d_min), sim::elbow_sine(l1, l2, d_max));
      if (d_min <= std::abs(l1 - l2) || sine < sim::kMinElbowSine) {
        v.problem(arr->get(i)->source(), key,
                  "the segment from waypoint " + std::to_string(i - 1) +
                      " passes too near a singular pose: |sin(theta1 - theta2)| falls to " +
                      format_number(sine) + " (at " + format_number(d_min) + " m from the foot)",
                  "segments that keep |sin(theta1 - theta2)| >= " +
                      format_number(sim::kMinElbowSine) + " (add a waypoint to go around)");
      }
    }
    path.waypoints.push_back(p);
  }
  if (const toml::node* times = t.get("segment_times")) {
    const toml::array* list = times->as_array();
    const std::size_t segments = arr->size() - 1;
    if (!list || list->size() != segments) {
      v.problem(times->source(), "reference.segment_times", "got " + describe_node(*times),
                "an array of " + std::to_string(segments) + " durations in s, one a segment");
    } else {
      path.segment_times.clear();
      for (std::size_t i = 0; i < list->size(); ++i) {
        const std::string key = "reference.segment_times[" + std::to_string(i) + "]";
        auto value = list->get(i)->value<double>();
        if (!list->get(i)->is_number() || !value || !std::isfinite(*value) || *value <= 0 ||
            *value > 1e6) {
          v.problem(list->get(i)->source(), key, "got " + describe_node(*list->get(i)),
                    "a duration > 0 and <= 1e6 s");
          path.segment_times.push_back(1);
          continue;
        }
        path.segment_times.push_back(*value);
        if (path.waypoints.size() != arr->size()) continue;  // a waypoint was refused
        const double length = (path.waypoints[i + 1] - path.waypoints[i]).norm();
        const auto law = sim::law_for_duration(path.profile, length, *value, path.max_accel);
        if (!law) {
          v.problem(list->get(i)->source(), key,
                    "is too short for a trapezoid at max_accel = " + format_number(path.max_accel) +
                        " m/s^2 over " + format_number(length) + " m",
                    "at least " + format_number(2 * std::sqrt(length / path.max_accel)) + " s");
        } else if (law->peak_speed() > path.max_speed * (1 + 1e-9)) {
          v.problem(
              list->get(i)->source(), key,
              "makes the platform reach " + format_number(law->peak_speed()) +
                  " m/s, above max_speed = " + format_number(path.max_speed),
              "at least " +
                  format_number(
                      sim::fastest_law(path.profile, length, path.max_speed, 1e300).duration) +
                  " s for this segment");
        } else if (law->peak_accel() > path.max_accel * (1 + 1e-9)) {
          v.problem(list->get(i)->source(), key,
                    "makes the platform accelerate at " + format_number(law->peak_accel()) +
                        " m/s^2, above max_accel = " + format_number(path.max_accel),
                    "a longer duration for this segment");
        }
      }
    }
  }
  path.plan = sim::plan_path(path);
}

// [vehicle] theta1_range, theta2_range along a platform path: each segment's IK at 400 points
// and its ends (a stated resolution: 1/400 of the segment).
void check_joint_ranges(Validator& v, const toml::table& root, const sim::Scenario& sc) {
  const sim::PlatformPath& path = sc.reference.path;
  if (sc.reference.kind != sim::ReferenceKind::platform_path) return;
  const toml::node* ref = root.get("reference");
  const toml::node* wp = ref && ref->as_table() ? ref->as_table()->get("waypoints") : nullptr;
  const toml::array* arr = wp ? wp->as_array() : nullptr;
  if (!arr || arr->size() != path.waypoints.size()) return;  // already refused
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    bool reported = false;
    for (int k = 0; k <= 400 && !reported; ++k) {
      const Eigen::Vector2d p =
          path.waypoints[i - 1] + (k / 400.0) * (path.waypoints[i] - path.waypoints[i - 1]);
      const auto theta = sim::inverse_kinematics(path.l1, path.l2, path.elbow, p);
      if (!theta) continue;
      for (int j = 0; j < 2 && !reported; ++j) {
        const auto& range = j == 0 ? sc.joint_ranges.theta1 : sc.joint_ranges.theta2;
        if (!range || ((*theta)[j] >= (*range)[0] && (*theta)[j] <= (*range)[1])) continue;
        const std::string name = j == 0 ? "theta1" : "theta2";
        v.problem(arr->get(i)->source(), "reference.waypoints[" + std::to_string(i) + "]",
                  "the segment from waypoint " + std::to_string(i - 1) + " takes " + name + " to " +
                      format_number((*theta)[j]) + " rad at [" + format_number(p.x()) + ", " +
                      format_number(p.y()) + "], outside vehicle." + name + "_range [" +
                      format_number((*range)[0]) + ", " + format_number((*range)[1]) + "]",
                  "waypoints whose segments keep both joints within their ranges");
        reported = true;
      }
    }
  }
}

// shaper, shaper_frequency (Hz or "auto": resolved once the whole job is read) and
// shaper_damping (default: boom 2's modal damping, set by the caller).
void read_shaper(Validator& v, const toml::table& t, sim::Reference& ref, bool& shaper_auto) {
  v.choice(t, "reference", "shaper", ref.shaper);
  // As wide as a modal damping ratio, which gives the default; a shaper needs one below 1.
  v.number(t, "reference", "shaper_damping", ref.shaper_damping, kDampingRatio);
  if (const toml::node* f = t.get("shaper_frequency")) {
    if (auto s = f->as_string(); s && s->get() == "auto") {
      shaper_auto = true;
    } else if (!f->as_string()) {
      v.number(t, "reference", "shaper_frequency", ref.shaper_frequency, {0, 1e4, true});
    } else {
      v.problem(f->source(), "reference.shaper_frequency", "got \"" + s->get() + "\"",
                "\"auto\" or a frequency in Hz > 0 and <= 1e4");
    }
  }
}

void read_reference(Validator& v, const toml::table& t, sim::Reference& ref, bool& shaper_auto) {
  using sim::ReferenceKind;
  v.choice(t, "reference", "kind", ref.kind);
  switch (ref.kind) {
    case ReferenceKind::platform_path:
      v.reject_unknown_keys(
          t, "reference",
          {"kind", "waypoints", "profile", "max_speed", "max_accel", "segment_times", "dwell",
           "start_time", "elbow", "shaper", "shaper_frequency", "shaper_damping"});
      read_platform_path(v, t, ref.path);
      read_shaper(v, t, ref, shaper_auto);
      break;
    case ReferenceKind::paper_ramp:
      v.reject_unknown_keys(t, "reference", {"kind"});
      break;
    case ReferenceKind::ramp:
      v.reject_unknown_keys(t, "reference",
                            {"kind", "theta1", "theta2", "theta1_rate", "theta2_rate"});
      v.number(t, "reference", "theta1", ref.theta1, kAngle);
      v.number(t, "reference", "theta2", ref.theta2, kAngle);
      v.number(t, "reference", "theta1_rate", ref.theta1_rate, kRate);
      v.number(t, "reference", "theta2_rate", ref.theta2_rate, kRate);
      break;
    case ReferenceKind::quintic:
      v.reject_unknown_keys(
          t, "reference",
          {"kind", "theta1_start", "theta1_end", "theta2_start", "theta2_end", "start_time",
           "end_time", "shaper", "shaper_frequency", "shaper_damping"});
      read_shaper(v, t, ref, shaper_auto);
      v.number(t, "reference", "theta1_start", ref.theta1_start, kAngle);
      v.number(t, "reference", "theta1_end", ref.theta1_end, kAngle);
      v.number(t, "reference", "theta2_start", ref.theta2_start, kAngle);
      v.number(t, "reference", "theta2_end", ref.theta2_end, kAngle);
      v.number(t, "reference", "start_time", ref.start_time, kTime);
      v.number(t, "reference", "end_time", ref.end_time, kTime);
      if (!(ref.end_time > ref.start_time)) {
        const toml::node* node = t.get("end_time");
        v.problem(node ? node->source() : t.source(), "reference.end_time",
                  "got " + format_number(ref.end_time),
                  "a time later than reference.start_time (" + format_number(ref.start_time) + ")");
      }
      break;
  }
}

void read_controller(Validator& v, const toml::table& t, const sim::InitialState& initial,
                     sim::ControllerSettings& c) {
  using sim::ControllerKind;
  v.choice(t, "controller", "kind", c.kind);
  std::vector<std::string_view> keys = {"kind", "actuation", "sample_period", "delay", "model"};
  const bool baseline = c.kind == ControllerKind::pd || c.kind == ControllerKind::computed_torque;
  // c1 also sets the V2 every run records.
  if (c.kind == ControllerKind::backstepping || c.kind == ControllerKind::none)
    keys.insert(keys.end(), {"c1", "c2"});
  if (baseline) keys.insert(keys.end(), {"kp", "kd"});
  if (c.kind == ControllerKind::pd)
    keys.insert(keys.end(), {"ki", "integral_limit", "gravity_compensation"});
  v.reject_unknown_keys(t, "controller", keys);
  if (!baseline) {
    v.number(t, "controller", "c1", c.c1, kGain);
    v.number(t, "controller", "c2", c.c2, kGain);
  }
  if (baseline) c.actuation = sim::Actuation::joints;  // they apply Q1, Q2 only
  v.choice(t, "controller", "actuation", c.actuation);
  if (baseline && c.actuation != sim::Actuation::joints) {
    v.problem(t.get("actuation")->source(), "controller.actuation",
              "got \"full\" with kind = \"" + std::string(sim::to_string(c.kind)) +
                  "\", which applies the joint torques only",
              "\"joints\" (the default for pd and computed-torque)");
  }
  v.number(t, "controller", "sample_period", c.sample_period, kTime);
  v.number(t, "controller", "delay", c.delay, kTime);
  if (const toml::table* model = v.table(t, "controller", "model")) {
    read_vehicle(v, *model, "controller.model", c.model);
  }
  if (c.kind == ControllerKind::pd) sim::pd_gains(c, c.model, initial.x1.head<2>());
  if (c.kind == ControllerKind::computed_torque) sim::computed_torque_gains(c);
  if (!baseline) return;
  const char* gain_unit = c.kind == ControllerKind::pd ? "N m/rad" : "1/s^2";
  number_pair(v, t, "controller", "kp", c.kp, kGain, std::string("a gain in ") + gain_unit,
              "[joint1, joint2]");
  number_pair(v, t, "controller", "kd", c.kd, {0, 1e12},
              c.kind == ControllerKind::pd ? "a gain in N m s/rad" : "a gain in 1/s",
              "[joint1, joint2]");
  if (c.kind != ControllerKind::pd) return;
  number_pair(v, t, "controller", "ki", c.ki, {0, 1e12}, "a gain in N m/(rad s), 0 for none",
              "[joint1, joint2]");
  number_pair(v, t, "controller", "integral_limit", c.integral_limit, kTorque,
              "the most torque the integral may add [N m], 0 for no clamp", "[joint1, joint2]");
  v.boolean(t, "controller", "gravity_compensation", c.gravity_compensation);
}

void read_actuators(Validator& v, const toml::table& t, sim::ActuatorSettings& a) {
  v.reject_unknown_keys(t, "actuators", {"torque_limit", "rate_limit", "bandwidth"});
  number_pair(v, t, "actuators", "torque_limit", a.torque_limit, kTorque,
              "a joint torque limit in N m, 0 for none", "[Q1max, Q2max]");
  number_pair(v, t, "actuators", "rate_limit", a.rate_limit, kTorqueRate,
              "a slew-rate limit in N m/s, 0 for none", "[joint1, joint2]");
  number_pair(v, t, "actuators", "bandwidth", a.bandwidth, kBandwidth,
              "the drive's lag bandwidth in rad/s, 0 for none", "[joint1, joint2]");
}

void read_sensors(Validator& v, const toml::table& t, sim::SensorSettings& s) {
  v.reject_unknown_keys(t, "sensors", {"sigma", "seed", "counts_per_rev", "joint_angle"});
  if (const toml::table* sigma = v.table(t, "sensors", "sigma")) {
    v.reject_unknown_keys(*sigma, "sensors.sigma", {"theta", "theta_dot", "q", "q_dot"});
    v.number(*sigma, "sensors.sigma", "theta", s.sigma_theta, {0, 1});
    v.number(*sigma, "sensors.sigma", "theta_dot", s.sigma_theta_dot, {0, 10});
    v.number(*sigma, "sensors.sigma", "q", s.sigma_q, {0, 1});
    v.number(*sigma, "sensors.sigma", "q_dot", s.sigma_q_dot, {0, 100});
  }
  long seed = static_cast<long>(s.seed), counts = s.counts_per_rev;
  v.integer(t, "sensors", "seed", seed, 0, std::numeric_limits<long>::max());
  v.integer(t, "sensors", "counts_per_rev", counts, 0, 1L << 40);
  s.seed = static_cast<std::uint64_t>(seed);
  s.counts_per_rev = counts;
  v.choice(t, "sensors", "joint_angle", s.joint_angle);
}

void read_disturbance(Validator& v, const toml::table& t, sim::DisturbanceSettings& d) {
  v.reject_unknown_keys(
      t, "disturbance",
      {"wind_speed", "wind_start", "gust_amplitude", "gust_period", "basket_area",
       "drag_coefficient", "air_density", "boom_area_per_length", "payload_steps"});
  v.number(t, "disturbance", "wind_speed", d.wind_speed, {-100, 100});
  v.number(t, "disturbance", "wind_start", d.wind_start, kTime);
  v.number(t, "disturbance", "gust_amplitude", d.gust_amplitude, {-100, 100});
  v.number(t, "disturbance", "gust_period", d.gust_period, kTime);
  v.number(t, "disturbance", "basket_area", d.basket_area, {0, 100});
  v.number(t, "disturbance", "drag_coefficient", d.drag_coefficient, {0, 10});
  v.number(t, "disturbance", "air_density", d.air_density, {0, 10});
  v.number(t, "disturbance", "boom_area_per_length", d.boom_area_per_length, {0, 10});
  const toml::node* steps = t.get("payload_steps");
  if (!steps) return;
  const std::string accepted = "an array of at most " + std::to_string(kMaxPayloadSteps) +
                               " tables { time = s, load = kg }, in increasing time";
  const toml::array* arr = steps->as_array();
  if (!arr || arr->size() > kMaxPayloadSteps) {
    v.problem(steps->source(), "disturbance.payload_steps",
              "got " + (arr ? std::to_string(arr->size()) + " items"
                            : std::string(type_name(steps->type()))),
              accepted);
    return;
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string path = "disturbance.payload_steps[" + std::to_string(i) + "]";
    const toml::table* item = arr->get(i)->as_table();
    if (!item) {
      v.problem(arr->get(i)->source(), path, std::string("got ") + type_name(arr->get(i)->type()),
                accepted);
      continue;
    }
    v.reject_unknown_keys(*item, path, {"time", "load"});
    sim::PayloadStep step{-1, -1};
    v.number(*item, path, "time", step.time, kTime);
    v.number(*item, path, "load", step.load, kLoad);
    if (!item->get("time") || !item->get("load")) {
      v.problem(item->source(), path, "needs both time and load", accepted);
      continue;
    }
    d.payload_steps.push_back(step);
  }
}

void read_simulation(Validator& v, const toml::table& t, sim::SolverSettings& s) {
  v.reject_unknown_keys(t, "simulation",
                        {"duration", "sample_interval", "method", "max_order", "erk_table", "rtol",
                         "atol", "max_step", "max_steps", "divergence_deflection"});
  // Bounds a run can meet: a duration below a microsecond or an atol in the denormals (1e-320)
  // passed validation and always failed in the solver. Below atol = 1e-20 the paper job needs
  // more than max_steps even for 0.1 s (measured: 1e-22 fails at t = 0.03 s, 1e-20 runs).
  v.number(t, "simulation", "duration", s.duration, {1e-6, 1e6});
  v.number(t, "simulation", "sample_interval", s.sample_interval, {0, 1e6, true});
  v.choice(t, "simulation", "method", s.method);
  v.choice(t, "simulation", "erk_table", s.erk_table);
  if (const toml::node* order = t.get("max_order")) {
    // bdf's orders are 1-5, adams' 1-12; with auto the bound is bdf's (the method auto may pick
    // that has one); erk's order is its table's.
    const long top = s.method == sim::IntegrationMethod::adams ? 12 : 5;
    long value = 0;
    v.integer(t, "simulation", "max_order", value, 0, top);
    if (s.method == sim::IntegrationMethod::erk && value != 0) {
      v.problem(
          order->source(), "simulation.max_order",
          "got " + std::to_string(value) + " with method = \"erk\", whose order is its table's",
          "max_order with method = \"bdf\", \"adams\" or \"auto\" (0: the method's highest)");
    } else {
      s.max_order = static_cast<int>(value);
    }
  }
  v.number(t, "simulation", "rtol", s.rtol, {1e-14, 0.1});
  v.number(t, "simulation", "atol", s.atol, {1e-20, 1});
  v.number(t, "simulation", "max_step", s.max_step, {0, 1e6});
  // A fraction of the boom's length; 0 turns the check off.
  v.number(t, "simulation", "divergence_deflection", s.divergence_deflection, {0, 10});
  // Each step is a row of steps.csv (about 35 bytes) and 24 bytes of memory while the run lasts:
  // 20 million steps are 700 MB of file and 480 MB of memory, the most a job may ask for.
  if (const toml::node* steps = t.get("max_steps");
      steps && steps->as_integer() &&
      (steps->as_integer()->get() < 1 || steps->as_integer()->get() > kMaxSteps)) {
    v.problem(steps->source(), "simulation.max_steps",
              "got " + std::to_string(steps->as_integer()->get()),
              "an integer from 1 to " + std::to_string(kMaxSteps) +
                  " (each step is a row of steps.csv, about 35 bytes, and 24 bytes of memory)");
  } else {
    v.integer(t, "simulation", "max_steps", s.max_steps, 1, kMaxSteps);
  }
  const toml::node* interval = t.get("sample_interval");
  const toml::source_region where = interval ? interval->source() : t.source();
  if (s.sample_interval > s.duration) {
    v.problem(where, "simulation.sample_interval", "got " + format_number(s.sample_interval),
              "at most simulation.duration (" + format_number(s.duration) + ")");
  } else if (const double intervals = s.duration / s.sample_interval;
             intervals > 1e12 || sim::sample_count(s) > kMaxSamples) {
    // The count the run would make (sample_count), so that exactly kMaxSamples is accepted.
    v.problem(where, "simulation.sample_interval",
              "duration / sample_interval asks for " +
                  (intervals > 1e12 ? format_number(std::floor(intervals) + 1)
                                    : std::to_string(sim::sample_count(s))) +
                  " samples; at most " + std::to_string(kMaxSamples) +
                  " are accepted (raise sample_interval or shorten duration)");
  }
}

// An array of distinct choices, e.g. sets = ["paper", "modes"]; empty arrays are refused.
template <class E>
void choice_list(Validator& v, const toml::table& t, std::string_view key, std::vector<E>& out,
                 const std::vector<std::pair<std::string, E>>& options) {
  const toml::node* node = t.get(key);
  if (!node) return;
  const std::string path = Validator::join("figures", key);
  std::string list;
  for (const auto& [name, value] : options) list += (list.empty() ? "\"" : ", \"") + name + "\"";
  const std::string accepted = "a non-empty array of distinct values from " + list;
  const toml::array* arr = node->as_array();
  if (!arr || arr->empty()) {
    v.problem(node->source(), path,
              "got " + (arr ? std::string("an empty array") : type_name(node->type())), accepted);
    return;
  }
  std::vector<E> values;
  bool ok = true;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& item = *arr->get(i);
    const std::string item_path = path + "[" + std::to_string(i) + "]";
    auto s = item.as_string();
    auto match = s ? std::find_if(options.begin(), options.end(),
                                  [&](const auto& o) { return o.first == s->get(); })
                   : options.end();
    if (match == options.end()) {
      v.problem(item.source(), item_path,
                "got " + (s ? "\"" + s->get() + "\"" : std::string(type_name(item.type()))),
                "one of " + list);
      ok = false;
    } else if (std::find(values.begin(), values.end(), match->second) != values.end()) {
      v.problem(item.source(), item_path, "\"" + match->first + "\" is listed twice",
                "each value once");
      ok = false;
    } else {
      values.push_back(match->second);
    }
  }
  if (ok) out = values;
}

void read_figures(Validator& v, const toml::table& t, render::FigureSpec& f) {
  v.reject_unknown_keys(t, "figures", {"sets", "formats", "width", "height", "dpi"});
  std::vector<std::pair<std::string, std::string>> sets;
  for (const std::string& name : render::figure_set_names()) sets.emplace_back(name, name);
  choice_list(v, t, "sets", f.sets, sets);
  std::vector<std::pair<std::string, render::FigureFormat>> formats;
  for (const auto& [value, name] : EnumNames<render::FigureFormat>::names) {
    formats.emplace_back(name, value);
  }
  choice_list(v, t, "formats", f.formats, formats);
  long width = f.canvas.width, height = f.canvas.height, dpi = f.canvas.dpi;
  v.integer(t, "figures", "width", width, 200, 8000);
  v.integer(t, "figures", "height", height, 200, 8000);
  v.integer(t, "figures", "dpi", dpi, 50, 1200);
  f.canvas = {static_cast<int>(width), static_cast<int>(height), static_cast<int>(dpi)};
}

// A number or the string "auto" (nullopt).
void number_or_auto(Validator& v, const toml::table& t, std::string_view key,
                    std::optional<double>& out, Bound bound) {
  const toml::node* node = t.get(key);
  if (!node) return;
  if (auto s = node->as_string()) {
    if (s->get() == "auto") {
      out.reset();
    } else {
      v.problem(node->source(), Validator::join("video", key), "got \"" + s->get() + "\"",
                "\"auto\" or " + bound.describe());
    }
    return;
  }
  double value = 0;
  if (v.number(t, "video", key, value, bound)) out = value;
}

void read_video(Validator& v, const toml::table& t, double duration, render::VideoSpec& video) {
  v.reject_unknown_keys(
      t, "video",
      {"width", "height", "fps", "speed", "exaggeration", "camera", "fov", "distance", "insets",
       "antialias", "stills", "queue_frames", "basket_opacity"});
  long width = video.width, height = video.height, fps = video.fps, queue = video.queue_frames;
  for (auto [key, value, hi] : {std::tuple{"width", &width, 3840L}, {"height", &height, 2160L}}) {
    v.integer(t, "video", key, *value, 64, hi);
    if (*value % 2 != 0) {
      v.problem(t.get(key)->source(), Validator::join("video", key),
                "got " + std::to_string(*value),
                "an even number of pixels (H.264 yuv420p halves the colour planes)");
    }
  }
  v.integer(t, "video", "fps", fps, 1, 120);
  v.integer(t, "video", "queue_frames", queue, 2, 64);
  video.width = static_cast<int>(width);
  video.height = static_cast<int>(height);
  video.fps = static_cast<int>(fps);
  video.queue_frames = static_cast<int>(queue);
  std::optional<double> speed = video.speed;  // a number, or "auto"
  number_or_auto(v, t, "speed", speed, {1e-3, 1e3});
  video.auto_speed = !speed.has_value();
  if (speed) video.speed = *speed;
  number_or_auto(v, t, "exaggeration", video.exaggeration, {0, 1e9, true});
  number_or_auto(v, t, "distance", video.distance, {0.5, 1e4});
  v.number(t, "video", "fov", video.fov, {5, 150});
  v.number(t, "video", "basket_opacity", video.basket_opacity, {0.05, 1});
  v.choice(t, "video", "camera", video.camera);
  v.choice(t, "video", "antialias", video.antialias);
  v.boolean(t, "video", "insets", video.insets);
  const toml::node* stills = t.get("stills");
  if (!stills) return;
  const toml::array* arr = stills->as_array();
  const std::string accepted = "an array of at most " + std::to_string(kMaxStills) +
                               " distinct times from 0 to simulation.duration (" +
                               format_number(duration) + " s)";
  if (!arr || arr->size() > kMaxStills) {
    v.problem(stills->source(), "video.stills",
              "got " + (arr ? std::to_string(arr->size()) + " items"
                            : std::string(type_name(stills->type()))),
              accepted);
    return;
  }
  std::vector<double> times;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& item = *arr->get(i);
    const std::string path = "video.stills[" + std::to_string(i) + "]";
    std::optional<double> value;
    if (auto f = item.as_floating_point()) value = f->get();
    if (auto n = item.as_integer()) value = static_cast<double>(n->get());
    if (!value || !std::isfinite(*value) || *value < 0 || *value > duration) {
      v.problem(item.source(), path,
                "got " + (value ? format_number(*value) : std::string(type_name(item.type()))),
                "a time from 0 to simulation.duration (" + format_number(duration) + " s)");
      continue;
    }
    const std::string name = render::still_file_name(*value);
    for (double earlier : times) {
      if (render::still_file_name(earlier) == name) {
        v.problem(item.source(), path,
                  "gives the same file " + name + " as " + format_number(earlier),
                  "times that differ to the millisecond (stills are named so)");
      }
    }
    times.push_back(*value);
  }
  video.stills = times;
}

std::string too_many_frames(long frames) {
  return "simulation.duration x video.fps / video.speed asks for " + std::to_string(frames) +
         " frames; at most " + std::to_string(kMaxVideoFrames) + " are accepted";
}

// A job whose outputs include the video may ask for at most kMaxVideoFrames frames, whether
// its [video] table is written out or defaulted (the resolved job writes it out, and must read
// back). The problem points at what sets the length: fps, speed, or the run's duration.
void check_video_length(Validator& v, const toml::table& root, const toml::table* video,
                        const Job& job) {
  if (!job.makes("video")) return;
  const long frames = render::video_frame_count(job.video, job.scenario.solver.duration);
  if (frames <= kMaxVideoFrames) return;
  const toml::node* where = nullptr;
  std::string key = "video.fps";
  if (video) where = video->get("fps");
  if (!where && video && (where = video->get("speed"))) key = "video.speed";
  if (!where) where = video;
  if (!where) {
    const toml::node* simulation = root.get("simulation");
    const toml::table* t = simulation ? simulation->as_table() : nullptr;
    if (t && (where = t->get("duration"))) key = "simulation.duration";
  }
  v.problem(where ? where->source() : root.source(), key,
            too_many_frames(frames) +
                " (lower fps, raise speed, shorten the run, or leave \"video\" out of outputs)");
}

// The default stills: the start, 0.1 s and 0.5 s into the transient, and the end; each time a
// distinct file (a run that ends within a millisecond of 0.1 s keeps the still at 0.1 s).
std::vector<double> default_stills(double duration) {
  std::vector<double> times;
  for (double t : {0.0, 0.1, 0.5, duration}) {
    if (t > duration) continue;
    if (times.empty() ||
        (t > times.back() && render::still_file_name(t) != render::still_file_name(times.back())))
      times.push_back(t);
  }
  return times;
}

// The source of `section.key` in the job (the section's own place, or the file's, if absent).
toml::source_region where(const toml::table& root, std::string_view section, std::string_view key) {
  const toml::node* sec = root.get(section);
  if (!sec || !sec->as_table()) return root.source();
  const toml::node* node = sec->as_table()->get(key);
  return node ? node->source() : sec->source();
}

// What the new sections ask of each other and of the run, each problem naming both keys.
void check_combinations(Validator& v, const toml::table& root, const sim::Scenario& sc) {
  // A start the run would at once end as diverged.
  const double limit = sc.solver.divergence_deflection;
  for (int boom = 1; limit > 0 && boom <= 2; ++boom) {
    if (auto peak = sim::deflection_past(sc.vehicle, boom, limit, sc.initial.x1)) {
      const std::string key = boom == 1 ? "q11" : "q21";
      v.problem(where(root, "initial", key), "initial." + key,
                "boom " + std::to_string(boom) + " starts deflected " + format_number(peak->value) +
                    " m, more than simulation.divergence_deflection (" + format_number(limit) +
                    ") of its " + format_number(boom == 1 ? sc.vehicle.l1 : sc.vehicle.l2) +
                    " m length: the run would end at once "
                    "as diverged",
                "a smaller initial deflection, or a larger simulation.divergence_deflection (0: "
                "no check)");
    }
  }
  const double T = sc.controller.sample_period, duration = sc.solver.duration;
  const bool sampled = T > 0;
  if (sampled && T >= duration) {
    v.problem(where(root, "controller", "sample_period"), "controller.sample_period",
              "got " + format_number(T),
              "0 (continuous) or less than simulation.duration (" + format_number(duration) + ")");
  } else if (sampled && duration / T > static_cast<double>(sc.solver.max_steps)) {
    v.problem(where(root, "controller", "sample_period"), "controller.sample_period",
              "simulation.duration / sample_period asks for " +
                  format_number(std::floor(duration / T)) +
                  " ticks, more than simulation.max_steps (" + std::to_string(sc.solver.max_steps) +
                  "): every tick takes at least one step",
              "a longer period, or a larger simulation.max_steps");
  }
  if (sampled && sc.controller.delay / T > kMaxCommandsInFlight) {
    v.problem(where(root, "controller", "delay"), "controller.delay",
              "holds " + format_number(std::floor(sc.controller.delay / T)) +
                  " commands in flight (delay / sample_period); at most " +
                  format_number(kMaxCommandsInFlight) + " are accepted",
              "a shorter delay or a longer sample_period");
  }
  if (sampled && sc.sensors.any() && duration / T > static_cast<double>(kMaxSamples)) {
    v.problem(where(root, "controller", "sample_period"), "controller.sample_period",
              "with [sensors], measured.csv would hold a row for each of " +
                  format_number(std::floor(duration / T)) + " ticks; at most " +
                  std::to_string(kMaxSamples) + " are accepted",
              "a longer sample_period or a shorter run");
  }
  if (sc.controller.delay > 0 && !sampled) {
    v.problem(where(root, "controller", "delay"), "controller.delay",
              "a delay needs a sampled controller (controller.sample_period is 0)",
              "controller.sample_period > 0 with the delay, or delay = 0");
  } else if (sc.controller.delay >= duration) {
    v.problem(where(root, "controller", "delay"), "controller.delay",
              "got " + format_number(sc.controller.delay) + ", not shorter than the run",
              "a delay shorter than simulation.duration (" + format_number(duration) + ")");
  }
  if ((sc.controller.ki[0] > 0 || sc.controller.ki[1] > 0) && !sampled) {
    v.problem(where(root, "controller", "ki"), "controller.ki",
              "an integral needs a sampled controller (controller.sample_period is 0): it is "
              "the discrete integrator a controller runs",
              "controller.sample_period > 0 with ki, or ki = 0");
  }
  const sim::ActuatorSettings& a = sc.actuators;
  for (int j = 0; j < 2; ++j) {
    const std::string joint = "[" + std::to_string(j) + "]";
    if (a.rate_limit[j] > 0 && !(a.bandwidth[j] > 0)) {
      v.problem(where(root, "actuators", "rate_limit"), "actuators.rate_limit" + joint,
                "a rate limit needs the drive's lag (actuators.bandwidth" + joint +
                    " is 0): a held command jumps, at an infinite rate",
                "actuators.bandwidth" + joint + " > 0 with it, or rate_limit" + joint + " = 0");
    }
  }
  for (const char* key : {"bandwidth", "rate_limit"}) {
    const auto& values = std::string(key) == "bandwidth" ? a.bandwidth : a.rate_limit;
    if ((values[0] > 0 || values[1] > 0) && !sampled) {
      v.problem(where(root, "actuators", key), std::string("actuators.") + key,
                "the drive's lag and slew are modelled between a sampled controller's ticks, and "
                "controller.sample_period is 0",
                "controller.sample_period > 0 (a real drive's controller is sampled), or no " +
                    std::string(key));
    }
  }
  const sim::SensorSettings& se = sc.sensors;
  if (se.noisy() && !sampled) {
    v.problem(where(root, "sensors", "sigma"), "sensors.sigma",
              "noise needs a sampled controller (controller.sample_period is 0): a random "
              "right-hand side would defeat the integrator's error control",
              "controller.sample_period > 0 with sensors.sigma, or no sigma");
  }
  if (se.counts_per_rev > 0 && !sampled) {
    v.problem(where(root, "sensors", "counts_per_rev"), "sensors.counts_per_rev",
              "quantisation needs a sampled controller (controller.sample_period is 0): a "
              "staircase in the right-hand side would defeat the integrator's error control",
              "controller.sample_period > 0 with counts_per_rev, or counts_per_rev = 0");
  }
  const sim::DisturbanceSettings& d = sc.disturbance;
  if (d.gust_amplitude != 0 && !(d.gust_period > 0)) {
    v.problem(where(root, "disturbance", "gust_period"), "disturbance.gust_period",
              "a gust amplitude needs its period (gust_period is 0)",
              "a period > 0 s with disturbance.gust_amplitude");
  }
  if (d.windy() && d.wind_start >= duration) {
    v.problem(where(root, "disturbance", "wind_start"), "disturbance.wind_start",
              "got " + format_number(d.wind_start) + ", at or after the run's end",
              "a time before simulation.duration (" + format_number(duration) + ")");
  }
  const toml::node* dist = root.get("disturbance");
  const toml::node* steps =
      dist && dist->as_table() ? dist->as_table()->get("payload_steps") : nullptr;
  const toml::array* arr = steps ? steps->as_array() : nullptr;
  double previous = 0;
  for (std::size_t i = 0; i < d.payload_steps.size() && arr && i < arr->size(); ++i) {
    const double time = d.payload_steps[i].time;
    if (!(time > previous) || !(time < duration)) {
      const toml::table* item = arr->get(i)->as_table();
      const toml::node* node = item ? item->get("time") : nullptr;
      v.problem(
          node ? node->source() : arr->get(i)->source(),
          "disturbance.payload_steps[" + std::to_string(i) + "].time", "got " + format_number(time),
          "a time after " +
              (i == 0 ? std::string("0") : "the step before (" + format_number(previous) + ")") +
              " and before simulation.duration (" + format_number(duration) + ")");
    }
    previous = std::max(previous, time);
  }
}

// [initial] platform = [x, y]: θ1, θ2 from the IK, in the path's elbow (or "up").
void read_initial_platform(Validator& v, const toml::table& root, sim::Scenario& sc) {
  const toml::node* init = root.get("initial");
  const toml::table* t = init ? init->as_table() : nullptr;
  const toml::node* node = t ? t->get("platform") : nullptr;
  if (!node) return;
  if (t->get("theta1") || t->get("theta2")) {
    v.problem(node->source(), "initial.platform", "is given with initial.theta1 or theta2",
              "either the platform position or the angles");
    return;
  }
  Eigen::Vector2d p;
  const std::string accepted = "a point [x, y] in m within the booms' reach";
  if (!read_point(v, *node, "initial.platform", p, accepted)) return;
  const sim::Elbow elbow = sc.reference.kind == sim::ReferenceKind::platform_path
                               ? sc.reference.path.elbow
                               : sim::Elbow::up;
  const auto theta = sim::inverse_kinematics(sc.vehicle.l1, sc.vehicle.l2, elbow, p);
  if (!theta || sim::elbow_sine(sc.vehicle.l1, sc.vehicle.l2, p.norm()) < sim::kMinElbowSine) {
    v.problem(node->source(), "initial.platform",
              "is " + format_number(p.norm()) +
                  " m from the boom foot, out of reach or at a "
                  "singular pose",
              accepted);
    return;
  }
  sc.initial.x1.head<2>() = *theta;
}

// shaper_frequency = "auto": the lowest lightly damped mode of the loop (plant and controller)
// linearised at the initial state, at the start of the move; its damping ratio unless the job
// gives shaper_damping.
void resolve_shaper(Validator& v, const toml::table& root, sim::Scenario& sc) {
  sim::Scenario probe = sc;
  probe.reference.shaper = sim::Shaper::none;
  const sim::ClosedLoop loop(probe);
  const sim::LoopSpectrum spectrum = sim::loop_spectrum(probe, loop);
  double best = INFINITY, zeta = 0;
  for (const std::complex<double>& l : spectrum.eigenvalues) {
    const double size = std::abs(l), z = size > 0 ? -l.real() / size : 1;
    if (l.imag() > 0 && z < sim::kLightDamping && size < best) best = size, zeta = z;
  }
  const toml::table* ref = root.get("reference") ? root.get("reference")->as_table() : nullptr;
  if (!std::isfinite(best)) {
    v.problem(ref && ref->get("shaper_frequency") ? ref->get("shaper_frequency")->source()
                                                  : root.source(),
              "reference.shaper_frequency",
              "\"auto\" found no lightly damped mode in the loop linearised at the start",
              "a frequency in Hz");
    return;
  }
  const double hz = best / (2 * std::numbers::pi);
  if (hz > 1e4) {
    v.problem(ref && ref->get("shaper_frequency") ? ref->get("shaper_frequency")->source()
                                                  : root.source(),
              "reference.shaper_frequency",
              "\"auto\" found the lowest lightly damped mode at " + format_number(hz) + " Hz",
              "a frequency in Hz <= 1e4 (such a mode is too fast for a shaper to matter)");
    return;
  }
  sc.reference.shaper_frequency = hz;
  // An undamped mode's difference-quotient eigenvalue may sit a hair to the right of the axis
  // (ζ ≈ −1e-6): it is undamped.
  if (!(ref && ref->get("shaper_damping"))) sc.reference.shaper_damping = std::max(0.0, zeta);
}

}  // namespace

std::optional<std::string> video_too_long(const Job& job) {
  const long frames = render::video_frame_count(job.video, job.scenario.solver.duration);
  if (frames <= kMaxVideoFrames) return std::nullopt;
  return "video: " + too_many_frames(frames) +
         ": set [video] speed or fps, or leave the video out (--only)";
}

std::optional<std::string> over_limits(const Job& job, const JobLimits& limits) {
  const double duration = job.scenario.solver.duration;
  const render::VideoSpec& v = job.video;
  if (duration > limits.max_duration) {
    return "simulation.duration " + format_number(duration) + " s is over this server's limit of " +
           format_number(limits.max_duration) + " s";
  }
  if (job.scenario.solver.max_steps > limits.max_steps) {
    return "simulation.max_steps " + std::to_string(job.scenario.solver.max_steps) +
           " is over this server's limit of " + std::to_string(limits.max_steps) +
           " (each step is a row of steps.csv)";
  }
  if (!job.makes("video")) return std::nullopt;
  if (static_cast<long>(v.width) * v.height > limits.max_pixels) {
    return "video.width x video.height is over this server's limit of " +
           std::to_string(limits.max_pixels) + " pixels";
  }
  if (v.fps > limits.max_fps) {
    return "video.fps is over this server's limit of " + std::to_string(limits.max_fps);
  }
  if (const long frames = render::video_frame_count(v, duration); frames > limits.max_frames) {
    return "the video would have " + std::to_string(frames) + " frames; this server's limit is " +
           std::to_string(limits.max_frames);
  }
  return std::nullopt;
}

std::string JobError::message() const {
  std::string out;
  for (const std::string& p : problems) out += p + "\n";
  return out;
}

std::string_view default_job_text() {
  return "# The paper's Section IV job: every value is a default.\nname = \"paper\"\n";
}

tl::expected<Job, JobError> parse_job(std::string_view text, std::string_view source_name) {
  Validator v(source_name);
  const std::optional<toml::table> parsed = v.parse(text, kMaxJobFileBytes);
  if (!parsed) return tl::unexpected(JobError{std::move(v.problems())});
  const toml::table& root = *parsed;

  Job job;
  v.reject_unknown_keys(root, "",
                        {"name", "outputs", "vehicle", "initial", "reference", "controller",
                         "actuators", "sensors", "disturbance", "simulation", "figures", "video"});
  if (const toml::node* outputs = root.get("outputs")) {
    const std::vector<std::string>& all = output_names();
    const toml::array* arr = outputs->as_array();
    std::vector<std::string> chosen;
    bool ok = arr != nullptr;
    for (std::size_t i = 0; arr && i < arr->size(); ++i) {
      auto item = arr->get(i)->as_string();
      if (!item || std::find(all.begin(), all.end(), item->get()) == all.end() ||
          std::find(chosen.begin(), chosen.end(), item->get()) != chosen.end()) {
        ok = false;
        break;
      }
      chosen.push_back(item->get());
    }
    if (!ok) {
      std::string names;
      for (const std::string& n : all) names += (names.empty() ? "\"" : ", \"") + n + "\"";
      v.problem(outputs->source(), "outputs",
                std::string("got ") +
                    (arr ? "values outside the list, or one twice" : type_name(outputs->type())),
                "an array of distinct values from " + names +
                    " (metrics.json and manifest.json are always written)");
    } else {
      job.outputs = chosen;
    }
  }
  if (const toml::node* name = root.get("name")) {
    auto s = name->as_string();
    if (!s || !valid_name(s->get())) {
      v.problem(name->source(), "name",
                "got " + (s ? "\"" + s->get() + "\"" : std::string(type_name(name->type()))),
                "a string of 1 to 64 letters, digits, '-', '_' or '.', not starting "
                "with '.' or '-' (it names the output folder)");
    } else {
      job.name = s->get();
    }
  }
  sim::Scenario& sc = job.scenario;
  if (const toml::table* t = v.table(root, "", "vehicle"))
    read_vehicle(v, *t, "vehicle", sc.vehicle, &sc.joint_ranges);
  sc.controller.model = sc.vehicle;  // the controller's model defaults to the plant
  if (const toml::table* t = v.table(root, "", "initial")) read_initial(v, *t, sc.initial);
  // The IK of a platform path uses the plant's booms, and the initial pose's elbow unless the
  // path names one.
  sc.reference.path.l1 = sc.vehicle.l1;
  sc.reference.path.l2 = sc.vehicle.l2;
  sc.reference.path.elbow = sim::elbow_of(sc.initial.x1[0], sc.initial.x1[1]);
  sc.reference.shaper_damping = sc.vehicle.damping[1];
  bool shaper_auto = false;
  if (const toml::table* t = v.table(root, "", "reference"))
    read_reference(v, *t, sc.reference, shaper_auto);
  read_initial_platform(v, root, sc);
  if (const toml::table* t = v.table(root, "", "controller"))
    read_controller(v, *t, sc.initial, sc.controller);
  if (const toml::table* t = v.table(root, "", "actuators")) read_actuators(v, *t, sc.actuators);
  if (const toml::table* t = v.table(root, "", "sensors")) read_sensors(v, *t, sc.sensors);
  if (const toml::table* t = v.table(root, "", "disturbance"))
    read_disturbance(v, *t, sc.disturbance);
  if (const toml::table* t = v.table(root, "", "simulation")) read_simulation(v, *t, sc.solver);
  check_combinations(v, root, sc);
  check_joint_ranges(v, root, sc);
  if (sc.reference.shaper != sim::Shaper::none && !shaper_auto &&
      !(sc.reference.shaper_damping < 1)) {
    const toml::node* ref = root.get("reference");
    const toml::table* t = ref ? ref->as_table() : nullptr;
    const toml::node* node =
        t && t->get("shaper_damping") ? t->get("shaper_damping") : (t ? t->get("shaper") : nullptr);
    v.problem(node ? node->source() : root.source(), "reference.shaper_damping",
              "is " + format_number(sc.reference.shaper_damping) +
                  ": a mode damped that much does not ring, and a shaper has nothing to cancel",
              "a damping ratio below 1 (the default is boom 2's modal damping)");
  }
  if (shaper_auto && v.problems().empty()) resolve_shaper(v, root, sc);
  if (const toml::table* t = v.table(root, "", "figures")) read_figures(v, *t, job.figures);
  job.video.stills = default_stills(sc.solver.duration);
  job.video.deflection_floor = std::max(1e-6, 100 * sc.solver.atol);
  const toml::table* video = v.table(root, "", "video");
  if (video) read_video(v, *video, sc.solver.duration, job.video);
  check_video_length(v, root, video, job);

  if (!v.problems().empty()) return tl::unexpected(JobError{std::move(v.problems())});
  return job;
}

}  // namespace boomsim::server
