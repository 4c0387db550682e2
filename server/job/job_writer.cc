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

void write_vehicle(std::ostream& out, sim::VehicleParameters& p,
                   sim::JointRanges* ranges = nullptr) {
  // Only the plant's [vehicle] has the joint ranges ([controller.model] is a model).
  if (ranges) {
    write_keys(out, "vehicle", "top-level", KeyTargets(p, *ranges));
  } else {
    write_keys(out, "vehicle", "model", KeyTargets(p));
  }
}

void write_line(std::ostream& out, const char* key, double v) {
  out << key << " = " << format_number(v) << "\n";
}

void write_shaping(std::ostream& out, const sim::Shaping& s) {
  out << "shaper = \"" << sim::to_string(s.shaper) << "\"  # none, zv, zvd or ei\n"
      << "shaper_frequency = " << format_number(s.frequency) << "  # Hz\n"
      << "shaper_damping = " << format_number(s.damping) << "\n";
}

// Each kind's keys, after the kind.
void write_kind(std::ostream&, const sim::PaperRamp&) {}

void write_kind(std::ostream& out, const sim::Ramp& r) {
  write_line(out, "theta1", r.theta1);
  write_line(out, "theta2", r.theta2);
  write_line(out, "theta1_rate", r.theta1_rate);
  write_line(out, "theta2_rate", r.theta2_rate);
}

void write_kind(std::ostream& out, const sim::Quintic& q) {
  write_line(out, "theta1_start", q.theta1_start);
  write_line(out, "theta1_end", q.theta1_end);
  write_line(out, "theta2_start", q.theta2_start);
  write_line(out, "theta2_end", q.theta2_end);
  write_line(out, "start_time", q.start_time);
  write_line(out, "end_time", q.end_time);
  write_shaping(out, q.shaping);
}

void write_kind(std::ostream& out, const sim::PathReference& r) {
  const sim::PlatformPath& p = r.path;
  out << "waypoints = [";
  for (std::size_t i = 0; i < p.waypoints.size(); ++i) {
    out << (i ? ", [" : "[") << format_number(p.waypoints[i].x()) << ", "
        << format_number(p.waypoints[i].y()) << "]";
  }
  out << "]  # m, from the boom foot\n"
      << "profile = \"" << sim::to_string(p.profile) << "\"\n";
  write_line(out, "max_speed", p.max_speed);
  write_line(out, "max_accel", p.max_accel);
  if (!p.segment_times.empty()) {  // absent: each segment as fast as the limits allow
    out << "segment_times = [";
    for (std::size_t i = 0; i < p.segment_times.size(); ++i)
      out << (i ? ", " : "") << format_number(p.segment_times[i]);
    out << "]  # s\n";
  }
  write_line(out, "dwell", p.dwell);
  write_line(out, "start_time", p.start_time);
  out << "elbow = \"" << sim::to_string(p.elbow) << "\"\n";
  write_shaping(out, r.shaping);
}

void write_reference(std::ostream& out, const sim::Reference& r) {
  out << "kind = \"" << sim::to_string(r.kind()) << "\"\n";
  std::visit([&](const auto& kind) { write_kind(out, kind); }, r.form);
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
  out += text;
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
    text += value_text(*key, targets);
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
  write_keys(out, section, kind, targets, !(table && table->header_has_units));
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
  write_keys(out, "", "", KeyTargets(job));
  out << "\n[vehicle]\n";
  write_vehicle(out, scenario.vehicle, &scenario.joint_ranges);
  write_table(out, "initial", "", KeyTargets(scenario.initial));
  out << "\n[reference]\n";
  write_reference(out, s.reference);
  write_table(out, "controller", sim::to_string(s.controller.kind),
              KeyTargets(scenario.controller, timing));
  out << "\n[controller.model]\n";
  write_vehicle(out, scenario.controller.model);
  write_table(out, "actuators", "", KeyTargets(scenario.actuators));
  write_table(out, "sensors", "", KeyTargets(scenario.sensors));
  write_table(out, "disturbance", "", KeyTargets(scenario.disturbance));
  write_table(out, "simulation", "", KeyTargets(scenario.solver));
  write_table(out, "figures", "", KeyTargets(job.figures));
  write_table(out, "video", "", KeyTargets(job.video));
  return out.str();
}

}  // namespace boomsim::server
