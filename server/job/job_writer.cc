// The resolved job: every field written out, so that a run says exactly what it simulated. Each
// key's line comes from its row (job_keys.h): its member's value, its unit and its comment.
#include <concepts>
#include <optional>
#include <sstream>
#include <type_traits>
#include <variant>

#include "server/base/number_format.h"
#include "server/job/job.h"
#include "server/job/job_keys.h"

namespace boomsim::server {
namespace {

void write_keys(std::ostream& out, std::string_view section, std::string_view kind,
                const KeyTargets& targets, bool units = true);

void write_vehicle(std::ostream& out, sim::VehicleParameters& p, sim::JointRanges* ranges = nullptr,
                   sim::ChassisParameters* chassis = nullptr) {
  // Only the plant's [vehicle] has the joint ranges and the chassis ([controller.model] is a
  // model of the booms).
  if (ranges) {
    write_keys(out, "vehicle", "top-level", KeyTargets(p, *ranges, *chassis));
  } else {
    write_keys(out, "vehicle", "model", KeyTargets(p));
  }
}

std::string pair_text(const std::array<double, 2>& x) {
  std::string text = "[";
  text += format_number(x[0]);
  text += ", ";
  text += format_number(x[1]);
  return text + "]";
}

// "\"text\"" (appended piece by piece: "\"" + std::string trips g++ 12's -Wrestrict false
// positive).
std::string toml_string(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';  // a path may hold either
    out += c;
  }
  out += '"';
  return out;
}

std::string inline_table(std::string_view section, const KeyTargets& targets);

// A key's value as TOML, through its row's member.
struct ValueText {
  std::string_view section;  // the row's, for the rows of its items

  std::string operator()(double* x) const { return format_number(*x); }
  std::string operator()(std::array<double, 2>* x) const { return pair_text(*x); }
  std::string operator()(std::optional<std::array<double, 2>>* x) const { return pair_text(**x); }
  std::string operator()(bool* x) const { return *x ? "true" : "false"; }
  template <std::integral I>
  std::string operator()(I* x) const {
    return std::to_string(*x);
  }
  std::string operator()(std::string* x) const { return toml_string(*x); }
  template <NamedEnum E>
  std::string operator()(E* x) const {
    return toml_string(to_string(*x));
  }
  std::string operator()(sim::Reference* x) const { return toml_string(to_string(x->kind())); }
  std::string operator()(std::optional<double>* x) const {
    return *x ? format_number(**x) : toml_string("auto");
  }
  std::string operator()(FlaggedNumber x) const {
    return *x.automatic ? toml_string("auto") : format_number(*x.value);
  }
  template <class T>
  std::string operator()(std::vector<T>* items) const {
    std::string text;
    for (T& item : *items) {
      if (!text.empty()) text += ", ";
      if constexpr (std::is_same_v<T, double>) {
        text += format_number(item);
      } else if constexpr (std::is_same_v<T, std::string>) {
        text += toml_string(item);
      } else if constexpr (NamedEnum<T>) {
        text += toml_string(to_string(item));
      } else if constexpr (std::is_same_v<T, Eigen::Vector2d>) {  // a point [x, y]
        text += "[";
        text += format_number(item.x());
        text += ", ";
        text += format_number(item.y());
        text += "]";
      } else {  // a table a item: disturbance.payload_steps
        text += inline_table(section, KeyTargets(item));
      }
    }
    return "[" + text + "]";
  }
};

std::string value_text(const JobKey& key, const KeyTargets& targets) {
  return std::visit(ValueText{Validator::join(key.section, key.name)}, key.member(targets));
}

// "{ theta = 0, q = 0 }": the rows of an inline table (or of an array's item).
std::string inline_table(std::string_view section, const KeyTargets& targets) {
  std::string text;
  for (const JobKey* key : keys_of(section, "", &JobKey::write_rank)) {
    text += text.empty() ? "{ " : ", ";
    text += key->name;
    text += " = ";
    text += key->type == KeyType::table ? inline_table(Validator::join(section, key->name), targets)
                                        : value_text(*key, targets);
  }
  return text + " }";
}

// A key's comment: its unit (an inline table's, its keys' units) and its own comment.
std::string comment(const JobKey& key, bool units) {
  std::string text;
  auto add = [&](std::string_view part) {
    if (part.empty()) return;
    if (!text.empty()) text += ", ";
    text += part;
  };
  if (units && key.type == KeyType::table) {
    for (const JobKey* inner :
         keys_of(Validator::join(key.section, key.name), "", &JobKey::write_rank))
      add(inner->unit);
  }
  if (units) add(key.unit);
  add(key.comment);
  return text;
}

// The keys of `section` that `kind` takes and that have a member (or are an inline table of
// them), by (write_rank, row); a range not given is left out. `units`: each key's unit comments it.
void write_keys(std::ostream& out, std::string_view section, std::string_view kind,
                const KeyTargets& targets, bool units) {
  for (const JobKey* key : keys_of(section, kind, &JobKey::write_rank)) {
    // [controller.model] is a table of its own; initial.platform is written as the angles.
    if (key->type != KeyType::table && !key->member) continue;
    if (key->member) {
      const Slot slot = key->member(targets);
      auto range = std::get_if<std::optional<std::array<double, 2>>*>(&slot);
      if (range && !**range) continue;  // a range the job does not give
      auto list = std::get_if<std::vector<double>*>(&slot);
      if (list && key->absent_when_empty && (*list)->empty()) continue;
    }
    const std::string value = key->type == KeyType::table
                                  ? inline_table(Validator::join(section, key->name), targets)
                                  : value_text(*key, targets);
    const std::string note = comment(*key, units);
    out << key->name << " = " << value << (note.empty() ? "" : "  # ") << note << "\n";
  }
}

// "\n[SECTION]  # ITS COMMENT\n" and its keys.
void write_table(std::ostream& out, std::string_view section, std::string_view kind,
                 const KeyTargets& targets) {
  const JobSection* table = nullptr;
  for (const JobSection& s : job_sections())
    if (s.name == section) table = &s;
  out << "\n[" << section << "]";
  if (table && !table->comment.empty()) out << "  # " << table->comment;
  out << "\n";
  write_keys(out, section, kind, targets, !table || table->units_by_key);
}

}  // namespace

std::string resolved_job_toml(const Job& resolved) {
  // The rows' members are places (the reader writes through them): the writer reads a copy.
  Job job = resolved;
  const sim::Scenario& s = job.scenario;
  sim::Scenario& scenario = job.scenario;
  // [controller] sample_period and delay as a job writes them: the compiled timing's.
  sim::Draft timing;
  if (const sim::SampledTiming* sampled = s.sampled()) {
    timing.sample_period = sampled->period;
    timing.delay = sampled->delay;
  }
  std::ostringstream out;
  out << "# boomsim resolved job: every field, defaults filled in.\n";
  if (s.controller.plugin.host) {
    out << "# The run's law was " << s.controller.plugin.host->name
        << ", handed to it in-process; [controller] names no library, so this file alone cannot "
           "run that law again.\n";
  }
  write_keys(out, "", "", KeyTargets(job));
  out << "\n[vehicle]\n";
  write_vehicle(out, scenario.vehicle, &scenario.joint_ranges, &scenario.chassis);
  write_table(out, "initial", "", KeyTargets(scenario.initial));
  write_table(out, "reference", sim::to_string(s.reference.kind()),
              reference_targets(scenario.reference, timing));
  write_table(out, "controller", sim::to_string(s.controller.kind),
              KeyTargets(scenario.controller, timing));
  out << "\n[controller.model]\n";
  write_vehicle(out, scenario.controller.model);
  if (s.controller.kind == sim::ControllerKind::plugin) {
    out << "\n[controller.parameters]  # handed to the plug-in's create, in this order\n";
    for (const auto& [name, value] : s.controller.plugin.parameters)
      out << name << " = " << format_number(value) << "\n";
  }
  write_table(out, "actuators", sim::to_string(s.actuators.kind), KeyTargets(scenario.actuators));
  write_table(out, "sensors", "", KeyTargets(scenario.sensors));
  write_table(out, "disturbance", "", KeyTargets(scenario.disturbance));
  write_table(out, "envelope", "", KeyTargets(scenario.envelope));
  write_table(out, "simulation", "", KeyTargets(scenario.solver));
  write_table(out, "csv", "", KeyTargets(job));
  write_table(out, "figures", "", KeyTargets(job.figures));
  write_table(out, "video", "", KeyTargets(job.video));
  return out.str();
}

}  // namespace boomsim::server
