// The readers of a job's scenario sections: each value as written, checked against its own
// bounds and type, into a sim::Draft; what needs the physics is sim::compile's (server/job/job.cc).
#include "server/job/job_sections.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Dense>

#include "server/base/number_format.h"
#include "server/job/job.h"
#include "server/job/job_keys.h"
#include "sim/path.h"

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

void read_vehicle(Validator& v, const toml::table& t, std::string_view path,
                  sim::VehicleParameters& p, sim::JointRanges* ranges = nullptr) {
  // Only the top-level [vehicle] has the joint ranges ([controller.model] is a model).
  v.reject_unknown_keys(t, path, accepted_keys("vehicle", ranges ? "top-level" : "model"));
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
  v.reject_unknown_keys(t, "initial", accepted_keys("initial"));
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

// reference.waypoints: each a point [x, y], or NaN where it is not one (its problem reported);
// compile checks them against the booms' reach, their singular poses and each other.
void read_waypoints(Validator& v, const toml::array& arr, const std::string& reach,
                    sim::PlatformPath& path, ValueSlots& slots) {
  path.waypoints.clear();
  for (std::size_t i = 0; i < arr.size(); ++i) {
    const std::string key = "reference.waypoints[" + std::to_string(i) + "]";
    Eigen::Vector2d p;
    if (!read_point(v, *arr.get(i), key, p, reach)) p.setConstant(std::nan(""));
    path.waypoints.push_back(p);
    slots[key] = v.problems().size();
  }
}

// reference.segment_times: one duration a segment, NaN where it is not one; compile checks them
// against the time law's limits.
void read_segment_times(Validator& v, const toml::table& t, std::size_t segments,
                        sim::PlatformPath& path, ValueSlots& slots) {
  const toml::node* times = t.get("segment_times");
  if (!times) return;
  const toml::array* list = times->as_array();
  if (!list || list->size() != segments) {
    v.problem(times->source(), "reference.segment_times", "got " + describe_node(*times),
              "an array of " + std::to_string(segments) + " durations in s, one a segment");
    return;
  }
  path.segment_times.clear();
  for (std::size_t i = 0; i < list->size(); ++i) {
    const std::string key = "reference.segment_times[" + std::to_string(i) + "]";
    auto value = list->get(i)->value<double>();
    if (!list->get(i)->is_number() || !value || !std::isfinite(*value) || *value <= 0 ||
        *value > 1e6) {
      v.problem(list->get(i)->source(), key, "got " + describe_node(*list->get(i)),
                "a duration > 0 and <= 1e6 s");
      value = std::nan("");
    }
    path.segment_times.push_back(*value);
    slots[key] = v.problems().size();
  }
}

// reference.kind = "platform-path": the waypoints and the time law as written (the IK's booms are
// the vehicle's).
void read_platform_path(Validator& v, const toml::table& t, const sim::VehicleParameters& vehicle,
                        sim::PlatformPath& path, sim::Draft& draft, ValueSlots& slots) {
  v.choice(t, "reference", "profile", path.profile);
  v.number(t, "reference", "max_speed", path.max_speed, {0, 100, true});
  v.number(t, "reference", "max_accel", path.max_accel, {0, 1000, true});
  v.number(t, "reference", "dwell", path.dwell, kTime);
  v.number(t, "reference", "start_time", path.start_time, kTime);
  const std::size_t before = v.problems().size();
  v.choice(t, "reference", "elbow", path.elbow);
  draft.elbow_given = t.get("elbow") && v.problems().size() == before;
  const toml::node* node = t.get("waypoints");
  const toml::array* arr = node ? node->as_array() : nullptr;
  if (!arr || arr->size() < 2 || arr->size() > 1000) {
    v.problem(node ? node->source() : t.source(), "reference.waypoints",
              node ? "got " + describe_node(*node) : std::string("is missing"),
              "an array of 2 to 1000 points [x, y] (m, from the boom foot, in the boom plane)");
    return;
  }
  read_waypoints(v, *arr, sim::waypoint_accepted(vehicle.l1, vehicle.l2), path, slots);
  read_segment_times(v, t, arr->size() - 1, path, slots);
}

// shaper, shaper_frequency (Hz or "auto": compile resolves it) and shaper_damping (default:
// boom 2's modal damping, set by the caller).
void read_shaper(Validator& v, const toml::table& t, sim::Shaping& shaping, sim::Draft& draft) {
  v.choice(t, "reference", "shaper", shaping.shaper);
  // As wide as a modal damping ratio, which gives the default; a shaper needs one below 1.
  v.number(t, "reference", "shaper_damping", shaping.damping, kDampingRatio);
  draft.shaper_damping_given = t.get("shaper_damping") != nullptr;
  if (const toml::node* f = t.get("shaper_frequency")) {
    if (auto s = f->as_string(); s && s->get() == "auto") {
      draft.shaper_frequency_auto = true;
    } else if (!f->as_string()) {
      v.number(t, "reference", "shaper_frequency", shaping.frequency, {0, 1e4, true});
    } else {
      v.problem(f->source(), "reference.shaper_frequency", "got \"" + s->get() + "\"",
                "\"auto\" or a frequency in Hz > 0 and <= 1e4");
    }
  }
}

void read_reference(Validator& v, const toml::table& t, const sim::VehicleParameters& vehicle,
                    sim::Draft& draft, ValueSlots& slots) {
  using sim::ReferenceKind;
  sim::Reference& ref = draft.scenario.reference;
  ReferenceKind kind = ref.kind();
  v.choice(t, "reference", "kind", kind);
  ref.set_kind(kind);
  v.reject_unknown_keys(t, "reference", accepted_keys("reference", sim::to_string(kind)));
  // A shaper's damping ratio defaults to boom 2's modal damping.
  if (sim::Shaping* shaping = ref.shaping()) shaping->damping = vehicle.damping[1];
  switch (kind) {
    case ReferenceKind::platform_path: {
      auto& p = std::get<sim::PathReference>(ref.form);
      read_platform_path(v, t, vehicle, p.path, draft, slots);
      read_shaper(v, t, p.shaping, draft);
      break;
    }
    case ReferenceKind::paper_ramp:
      break;
    case ReferenceKind::ramp: {
      auto& r = std::get<sim::Ramp>(ref.form);
      v.number(t, "reference", "theta1", r.theta1, kAngle);
      v.number(t, "reference", "theta2", r.theta2, kAngle);
      v.number(t, "reference", "theta1_rate", r.theta1_rate, kRate);
      v.number(t, "reference", "theta2_rate", r.theta2_rate, kRate);
      break;
    }
    case ReferenceKind::quintic: {
      auto& q = std::get<sim::Quintic>(ref.form);
      read_shaper(v, t, q.shaping, draft);
      v.number(t, "reference", "theta1_start", q.theta1_start, kAngle);
      v.number(t, "reference", "theta1_end", q.theta1_end, kAngle);
      v.number(t, "reference", "theta2_start", q.theta2_start, kAngle);
      v.number(t, "reference", "theta2_end", q.theta2_end, kAngle);
      v.number(t, "reference", "start_time", q.start_time, kTime);
      v.number(t, "reference", "end_time", q.end_time, kTime);
      if (!(q.end_time > q.start_time)) {
        const toml::node* node = t.get("end_time");
        v.problem(node ? node->source() : t.source(), "reference.end_time",
                  "got " + format_number(q.end_time),
                  "a time later than reference.start_time (" + format_number(q.start_time) + ")");
      }
      break;
    }
  }
}

// The controller as written; a baseline's gains left out are compile's defaults.
void read_controller(Validator& v, const toml::table& t, sim::Draft& draft) {
  sim::ControllerSettings& c = draft.scenario.controller;
  using sim::ControllerKind;
  v.choice(t, "controller", "kind", c.kind);
  // Each kind takes its own gains (c1 also sets the V2 every run records, so `none` takes it).
  v.reject_unknown_keys(t, "controller", accepted_keys("controller", sim::to_string(c.kind)));
  const bool baseline = c.kind == ControllerKind::pd || c.kind == ControllerKind::computed_torque;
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
  v.number(t, "controller", "sample_period", draft.sample_period, kTime);
  v.number(t, "controller", "delay", draft.delay, kTime);
  if (const toml::table* model = v.table(t, "controller", "model")) {
    read_vehicle(v, *model, "controller.model", c.model);
  }
  if (!baseline) return;
  draft.kp_given = t.get("kp") != nullptr;
  draft.kd_given = t.get("kd") != nullptr;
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
  v.reject_unknown_keys(t, "actuators", accepted_keys("actuators"));
  number_pair(v, t, "actuators", "torque_limit", a.torque_limit, kTorque,
              "a joint torque limit in N m, 0 for none", "[Q1max, Q2max]");
  number_pair(v, t, "actuators", "rate_limit", a.rate_limit, kTorqueRate,
              "a slew-rate limit in N m/s, 0 for none", "[joint1, joint2]");
  number_pair(v, t, "actuators", "bandwidth", a.bandwidth, kBandwidth,
              "the drive's lag bandwidth in rad/s, 0 for none", "[joint1, joint2]");
}

void read_sensors(Validator& v, const toml::table& t, sim::SensorSettings& s) {
  v.reject_unknown_keys(t, "sensors", accepted_keys("sensors"));
  if (const toml::table* sigma = v.table(t, "sensors", "sigma")) {
    v.reject_unknown_keys(*sigma, "sensors.sigma", accepted_keys("sensors.sigma"));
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
  v.reject_unknown_keys(t, "disturbance", accepted_keys("disturbance"));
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
    v.reject_unknown_keys(*item, path, accepted_keys("disturbance.payload_steps"));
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
  v.reject_unknown_keys(t, "simulation", accepted_keys("simulation"));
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

// [initial] platform = [x, y], for compile's IK (not with the angles).
void read_initial_platform(Validator& v, const toml::table& root, sim::Draft& draft,
                           ValueSlots& slots) {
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
  if (!read_point(v, *node, "initial.platform", p, sim::kPlatformAccepted)) return;
  draft.initial_platform = p;
  slots["initial.platform"] = v.problems().size();
}

}  // namespace

sim::Draft read_scenario(Validator& v, const toml::table& root, ValueSlots& slots) {
  sim::Draft draft;
  sim::Scenario& sc = draft.scenario;
  if (const toml::table* t = v.table(root, "", "vehicle"))
    read_vehicle(v, *t, "vehicle", sc.vehicle, &sc.joint_ranges);
  sc.controller.model = sc.vehicle;  // the controller's model defaults to the plant
  if (const toml::table* t = v.table(root, "", "initial")) read_initial(v, *t, sc.initial);
  if (const toml::table* t = v.table(root, "", "reference"))
    read_reference(v, *t, sc.vehicle, draft, slots);
  read_initial_platform(v, root, draft, slots);
  if (const toml::table* t = v.table(root, "", "controller")) read_controller(v, *t, draft);
  if (const toml::table* t = v.table(root, "", "actuators")) read_actuators(v, *t, sc.actuators);
  if (const toml::table* t = v.table(root, "", "sensors")) read_sensors(v, *t, sc.sensors);
  if (const toml::table* t = v.table(root, "", "disturbance"))
    read_disturbance(v, *t, sc.disturbance);
  if (const toml::table* t = v.table(root, "", "simulation")) read_simulation(v, *t, sc.solver);
  return draft;
}

}  // namespace boomsim::server
