// The readers of a job's scenario sections: each value as written, checked against its own
// bounds and type, into a sim::Draft; what needs the physics is sim::compile's (server/job/job.cc).
// A plain key is read by its row (key_rows.h); what is here is what rows do not say.
#include "server/job/job_sections.h"

#include <cmath>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Dense>

#include "server/base/number_format.h"
#include "server/job/job.h"
#include "server/job/job_keys.h"
#include "server/job/job_plugin.h"
#include "server/job/key_rows.h"
#include "sim/path.h"

namespace boomsim::server {
namespace {

constexpr std::size_t kMaxPayloadSteps = 1000;
constexpr long kAdamsMaxOrder = 12;  // adams' orders are 1-12, bdf's (the row's bound) 1-5

void read_vehicle(Validator& v, const toml::table& t, std::string_view path,
                  sim::VehicleParameters& p, sim::JointRanges* ranges = nullptr,
                  sim::ChassisParameters* chassis = nullptr) {
  // Only the top-level [vehicle] has the joint ranges and the chassis ([controller.model] is a
  // model of the booms).
  if (ranges) {
    read_table(v, t, path, "vehicle", "top-level", KeyTargets(p, *ranges, *chassis));
  } else {
    read_table(v, t, path, "vehicle", "model", KeyTargets(p));
  }
}

void read_initial(Validator& v, const toml::table& t, sim::InitialState& init) {
  // initial.platform is read after [reference] (read_initial_platform): the IK takes its elbow.
  read_table(v, t, "initial", "initial", "", KeyTargets(init));
}

// controller.actuation: the baselines apply the joint torques only.
void read_actuation(Validator& v, const toml::table& t, sim::ControllerSettings& c, bool baseline) {
  v.choice(t, "controller", "actuation", c.actuation);
  if (baseline && c.actuation != sim::Actuation::joints) {
    v.problem(t.get("actuation")->source(), "controller.actuation",
              "got \"full\" with kind = \"" + std::string(sim::to_string(c.kind)) +
                  "\", which applies the joint torques only",
              "\"joints\" (the default for pd and computed-torque)");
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
  if (ok) return true;
  // Two numbers are shown as written, a NaN or an infinity said to be one.
  v.problem(node.source(), key, "got " + number_pair_text(node).value_or(describe_node(node)),
            accepted);
  return false;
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

// reference.waypoints, and segment_times (its row's place), which needs their count.
void read_path_points(Validator& v, const toml::table& t, const sim::VehicleParameters& vehicle,
                      sim::PlatformPath& path, ValueSlots& slots) {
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

// The kind, then its rows (reference_targets); what the rows leave: the path's points and elbow
// (its flag), the shaper's damping default and flag, a quintic's times against each other.
void read_reference(Validator& v, const toml::table& t, const sim::VehicleParameters& vehicle,
                    sim::Draft& draft, ValueSlots& slots) {
  sim::Reference& ref = draft.scenario.reference;
  read_kind(v, t, "reference", KeyTargets(ref));
  // A shaper's damping ratio defaults to boom 2's modal damping.
  if (sim::Shaping* shaping = ref.shaping()) shaping->damping = vehicle.damping[1];
  read_table(v, t, "reference", "reference", sim::to_string(ref.kind()),
             reference_targets(ref, draft), [&](const JobKey& key) {
               if (key.name == "waypoints") {
                 read_path_points(v, t, vehicle, *ref.path(), slots);
               } else if (key.name == "elbow") {
                 const std::size_t before = v.problems().size();
                 v.choice(t, "reference", "elbow", ref.path()->elbow);
                 draft.elbow_given = t.get("elbow") && v.problems().size() == before;
               }  // segment_times: read with the waypoints
             });
  if (ref.shaping()) draft.shaper_damping_given = t.get("shaper_damping") != nullptr;
  const auto* q = std::get_if<sim::Quintic>(&ref.form);
  if (q && !(q->end_time > q->start_time)) {
    const toml::node* node = t.get("end_time");
    v.problem(node ? node->source() : t.source(), "reference.end_time",
              "got " + format_number(q->end_time),
              "a time later than reference.start_time (" + format_number(q->start_time) + ")");
  }
}

// The controller as written; a baseline's gains left out are compile's defaults.
void read_controller(Validator& v, const toml::table& t, const JobContext& context,
                     sim::Draft& draft) {
  sim::ControllerSettings& c = draft.scenario.controller;
  using sim::ControllerKind;
  const KeyTargets targets(c, draft);
  read_kind(v, t, "controller", targets);
  const bool baseline = c.kind == ControllerKind::pd || c.kind == ControllerKind::computed_torque;
  if (baseline) c.actuation = sim::Actuation::joints;  // they apply Q1, Q2 only
  // Each kind takes its own gains (c1 also sets the V2 every run records, so `none` takes it).
  read_table(v, t, "controller", "controller", sim::to_string(c.kind), targets,
             [&](const JobKey& key) {
               if (key.name == "actuation") read_actuation(v, t, c, baseline);
               if (key.name == "library") read_plugin_library(v, t, context, c.plugin);
               if (key.name == "parameters") read_plugin_parameters(v, t, c.plugin);
               if (key.name != "model") return;
               if (const toml::table* model = v.table(t, "controller", "model"))
                 read_vehicle(v, *model, "controller.model", c.model);
             });
  if (c.kind == ControllerKind::plugin) try_plugin_create(v, t, c.plugin);
  draft.torque_map_given = t.get("torque_map") != nullptr;
  draft.kp_given = baseline && t.get("kp") != nullptr;
  draft.kd_given = baseline && t.get("kd") != nullptr;
}

// Hydraulic drives: both cylinders with every key (no geometry has a sensible default).
void require_cylinders(Validator& v, const toml::table& t) {
  for (const char* name : {"cylinder1", "cylinder2"}) {
    const std::string section = std::string("actuators.") + name;
    const toml::node* node = t.get(name);
    if (!node) {
      v.problem(t.source(), section, "missing: actuators.kind = \"hydraulic\" needs both cylinders",
                "a table [" + section + "] with base, rod_end, bore, rod and stroke");
      continue;
    }
    const toml::table* cylinder = node->as_table();
    if (!cylinder) continue;  // the rows' reader said what it is
    for (std::string_view key : accepted_keys(section, "")) {
      if (cylinder->get(key)) continue;
      v.problem(cylinder->source(), Validator::join(section, key), "missing",
                "every key of the cylinder: base, rod_end, bore, rod and stroke");
    }
  }
}

void read_actuators(Validator& v, const toml::table& t, sim::ActuatorSettings& a) {
  const KeyTargets targets(a);
  read_kind(v, t, "actuators", targets);
  read_table(v, t, "actuators", "actuators", sim::to_string(a.kind), targets);
  if (a.hydraulic_drive()) require_cylinders(v, t);
}

void read_sensors(Validator& v, const toml::table& t, sim::SensorSettings& s) {
  read_table(v, t, "sensors", "sensors", "", KeyTargets(s));
}

// disturbance.payload_steps: at most kMaxPayloadSteps tables, each with both its keys.
void read_payload_steps(Validator& v, const toml::table& t, sim::DisturbanceSettings& d) {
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
    sim::PayloadStep step{-1, -1};
    read_table(v, *item, path, "disturbance.payload_steps", "", KeyTargets(step));
    if (!item->get("time") || !item->get("load")) {
      v.problem(item->source(), path, "needs both time and load", accepted);
      continue;
    }
    d.payload_steps.push_back(step);
  }
}

void read_disturbance(Validator& v, const toml::table& t, sim::DisturbanceSettings& d) {
  read_table(v, t, "disturbance", "disturbance", "", KeyTargets(d), [&](const JobKey& key) {
    if (key.name == "payload_steps") read_payload_steps(v, t, d);
  });
}

// simulation.max_order: its bound is the method's (the method is read before it).
void read_max_order(Validator& v, const toml::table& t, const JobKey& key, sim::SolverSettings& s) {
  const toml::node* order = t.get("max_order");
  if (!order) return;
  const long top = s.method == sim::IntegrationMethod::adams ? kAdamsMaxOrder : key.integers->hi;
  long value = 0;
  v.integer(t, "simulation", "max_order", value, key.integers->lo, top);
  if (s.method == sim::IntegrationMethod::erk && value != 0) {
    v.problem(order->source(), "simulation.max_order",
              "got " + std::to_string(value) + " with method = \"erk\", whose order is its table's",
              "max_order with method = \"bdf\", \"adams\" or \"auto\" (0: the method's highest)");
  } else {
    s.max_order = static_cast<int>(value);
  }
}

// simulation.max_steps: an integer out of bound is told what a step costs.
void read_max_steps(Validator& v, const toml::table& t, const JobKey& key, sim::SolverSettings& s) {
  if (const toml::node* steps = t.get("max_steps");
      steps && steps->as_integer() && !key.integers->contains(steps->as_integer()->get())) {
    v.problem(steps->source(), "simulation.max_steps",
              "got " + std::to_string(steps->as_integer()->get()),
              key.integers->describe() +
                  " (each step is a row of steps.csv, about 35 bytes, and 24 bytes of memory)");
  } else {
    v.integer(t, "simulation", "max_steps", s.max_steps, *key.integers);
  }
}

void read_simulation(Validator& v, const toml::table& t, sim::SolverSettings& s) {
  read_table(v, t, "simulation", "simulation", "", KeyTargets(s), [&](const JobKey& key) {
    if (key.name == "max_order") read_max_order(v, t, key, s);
    if (key.name == "max_steps") read_max_steps(v, t, key, s);
  });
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

// [initial] deflection = "zero" or "static" (the booms' static sag, computed by compile).
void read_initial_deflection(Validator& v, const toml::table& root, sim::Draft& draft) {
  const toml::node* init = root.get("initial");
  const toml::table* t = init ? init->as_table() : nullptr;
  const toml::node* node = t ? t->get("deflection") : nullptr;
  if (!node) return;
  const auto* text = node->as_string();
  if (!text || (text->get() != "zero" && text->get() != "static")) {
    v.problem(node->source(), "initial.deflection",
              text ? "got \"" + text->get() + "\"" : std::string("is not a string"),
              "one of \"zero\", \"static\"");
    return;
  }
  if (text->get() != "static") return;
  for (const char* q : {"q11", "q12", "q21", "q22"}) {
    if (t->get(q)) {
      v.problem(node->source(), "initial.deflection",
                std::string("\"static\" is given with initial.") + q,
                "either the static sag or the modal coordinates");
      return;
    }
  }
  draft.static_deflection = true;
}

}  // namespace

sim::Draft read_scenario(Validator& v, const toml::table& root, const JobContext& context,
                         ValueSlots& slots) {
  sim::Draft draft;
  sim::Scenario& sc = draft.scenario;
  if (const toml::table* t = v.table(root, "", "vehicle"))
    read_vehicle(v, *t, "vehicle", sc.vehicle, &sc.joint_ranges, &sc.chassis);
  sc.controller.model = sc.vehicle;  // the controller's model defaults to the plant
  if (const toml::table* t = v.table(root, "", "initial")) read_initial(v, *t, sc.initial);
  if (const toml::table* t = v.table(root, "", "reference"))
    read_reference(v, *t, sc.vehicle, draft, slots);
  read_initial_platform(v, root, draft, slots);
  read_initial_deflection(v, root, draft);
  if (const toml::table* t = v.table(root, "", "controller"))
    read_controller(v, *t, context, draft);
  if (const toml::table* t = v.table(root, "", "actuators")) read_actuators(v, *t, sc.actuators);
  if (const toml::table* t = v.table(root, "", "sensors")) {
    read_sensors(v, *t, sc.sensors);
    draft.joint_angle_given = t->get("joint_angle") != nullptr;
  }
  if (const toml::table* t = v.table(root, "", "disturbance"))
    read_disturbance(v, *t, sc.disturbance);
  if (const toml::table* t = v.table(root, "", "envelope"))
    read_table(v, *t, "envelope", "envelope", "", KeyTargets(sc.envelope));
  if (const toml::table* t = v.table(root, "", "simulation")) read_simulation(v, *t, sc.solver);
  return draft;
}

}  // namespace boomsim::server
