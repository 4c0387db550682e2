// Job-file parsing and validation: every problem names the file, line, column and key, and says
// what is accepted. Unknown keys are errors (they are typos), checked before anything runs. The
// scenario's sections are read by job_sections.cc and compiled by sim::compile.
#include "server/job/job.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "server/base/number_format.h"
#include "server/job/job_keys.h"
#include "server/job/job_sections.h"
#include "server/job/key_rows.h"
#include "server/job/validator.h"
#include "sim/compile.h"

namespace boomsim::server {
namespace {

// An array of distinct choices, e.g. sets = ["paper", "modes"]; an empty array is refused unless
// `may_be_empty` ([csv] columns = []: none).
template <class E>
void choice_list(Validator& v, const toml::table& t, std::string_view section, std::string_view key,
                 std::vector<E>& out, const std::vector<std::pair<std::string, E>>& options,
                 bool may_be_empty = false) {
  const toml::node* node = t.get(key);
  if (!node) return;
  const std::string path = Validator::join(section, key);
  std::string list;
  for (const auto& [name, value] : options) list += (list.empty() ? "\"" : ", \"") + name + "\"";
  const std::string accepted = std::string(may_be_empty ? "an array" : "a non-empty array") +
                               " of distinct values from " + list;
  const toml::array* arr = node->as_array();
  if (!arr || (arr->empty() && !may_be_empty)) {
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
  read_table(v, t, "figures", "figures", "", KeyTargets(f), [&](const JobKey& key) {
    if (key.name == "sets") {
      std::vector<std::pair<std::string, std::string>> sets;
      for (const std::string& name : render::figure_set_names()) sets.emplace_back(name, name);
      choice_list(v, t, "figures", "sets", f.sets, sets);
    } else if (key.name == "formats") {
      std::vector<std::pair<std::string, render::FigureFormat>> formats;
      for (const auto& [value, name] : EnumNames<render::FigureFormat>::names) {
        formats.emplace_back(name, value);
      }
      choice_list(v, t, "figures", "formats", f.formats, formats);
    }
  });
}

// [csv] columns; the path's columns need a path to measure from.
void read_csv(Validator& v, const toml::table& t, const sim::Scenario& scenario, Job& job) {
  read_table(v, t, "csv", "csv", "", KeyTargets(job), [&](const JobKey& key) {
    if (key.name != "columns") return;
    std::vector<std::pair<std::string, DerivedColumn>> columns;
    for (const auto& [value, name] : EnumNames<DerivedColumn>::names)
      columns.emplace_back(name, value);
    choice_list(v, t, "csv", "columns", job.csv_columns, columns, /*may_be_empty=*/true);
    const toml::node* node = t.get("columns");
    if (scenario.reference.path() || !node) return;
    const toml::array* arr = node->as_array();
    for (std::size_t i = 0; arr && i < arr->size(); ++i) {
      const auto name = arr->get(i)->value<std::string>();
      if (name != "cross_track" && name != "along_track") continue;
      v.problem(arr->get(i)->source(), "csv.columns[" + std::to_string(i) + "]",
                "\"" + *name + "\" is measured along a platform path; reference.kind is \"" +
                    sim::to_string(scenario.reference.kind()) + "\"",
                "reference.kind = \"platform-path\" for it, or the other columns");
    }
  });
}

// video.stills: distinct times within the run, each its own file.
void read_stills(Validator& v, const toml::table& t, double duration, render::VideoSpec& video) {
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

// video.width, video.height: H.264 yuv420p halves the colour planes, so the sizes are even.
void read_frame_size(Validator& v, const toml::table& t, const JobKey& key, int& out) {
  long value = out;
  v.integer(t, "video", key.name, value, *key.integers);
  if (value % 2 != 0) {
    v.problem(t.get(key.name)->source(), Validator::join("video", key.name),
              "got " + std::to_string(value),
              "an even number of pixels (H.264 yuv420p halves the colour planes)");
  }
  out = static_cast<int>(value);
}

void read_video(Validator& v, const toml::table& t, double duration, render::VideoSpec& video) {
  read_table(v, t, "video", "video", "", KeyTargets(video), [&](const JobKey& key) {
    if (key.name == "width") read_frame_size(v, t, key, video.width);
    if (key.name == "height") read_frame_size(v, t, key, video.height);
    if (key.name == "stills") read_stills(v, t, duration, video);
  });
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
  if (!job.makes(Output::video)) return;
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

// The place of `section.key` in the job: the key's own (an index or a sub-key walks into arrays
// and tables as far as the file goes), else the section's, else the file's.
toml::source_region where(const toml::table& root, std::string_view section, std::string_view key) {
  const toml::node* sec = root.get(section);
  if (!sec || !sec->as_table()) return root.source();
  const toml::node* node = sec;
  while (!key.empty() && node) {
    const toml::node* next = nullptr;
    if (key.front() == '[') {
      const std::size_t close = key.find(']');
      if (close == std::string_view::npos) break;
      const std::size_t index =
          std::strtoul(std::string(key.substr(1, close - 1)).c_str(), nullptr, 10);
      if (const toml::array* arr = node->as_array(); arr && index < arr->size())
        next = arr->get(index);
      key.remove_prefix(close + 1);
    } else {
      if (key.front() == '.') key.remove_prefix(1);
      const std::size_t end = std::min(key.find('.'), key.find('['));
      if (const toml::table* t = node->as_table()) next = t->get(key.substr(0, end));
      key.remove_prefix(std::min(end, key.size()));
    }
    if (!next) break;
    node = next;
  }
  return node->source();
}

// sim::compile of the scenario as read, each problem reported at its key: a value's among the
// reader's own problems where the reader read that value (the order of the file), the problems of
// values together after them.
sim::Scenario compile_scenario(Validator& v, std::string_view source_name, const toml::table& root,
                               const sim::Draft& draft, const ValueSlots& slots) {
  const sim::Compiled compiled = sim::compile(draft, {kMaxSamples, v.ok()});
  Validator compiled_problems(source_name);
  auto report = [&](const sim::Problem& p) {
    compiled_problems.problem(where(root, p.section, p.at.empty() ? p.key : p.at),
                              p.section + "." + p.key, p.message, p.accepted);
    return std::move(compiled_problems.problems().back());
  };
  std::vector<std::string> read = std::move(v.problems());
  std::vector<std::string>& out = v.problems();
  out.clear();
  std::size_t next = 0;
  for (const sim::Problem& p : compiled.value_problems) {
    const auto slot = slots.find(p.section + "." + p.key);
    const std::size_t at = slot == slots.end() ? read.size() : slot->second;
    for (; next < at && next < read.size(); ++next) out.push_back(std::move(read[next]));
    out.push_back(report(p));
  }
  for (; next < read.size(); ++next) out.push_back(std::move(read[next]));
  for (const sim::Problem& p : compiled.scenario_problems) out.push_back(report(p));
  return compiled.scenario;
}

// outputs = [...] and name = "...".
void read_outputs_and_name(Validator& v, const toml::table& root, Job& job) {
  if (const toml::node* outputs = root.get("outputs")) {
    std::vector<std::string> names;
    for (Output o : kEveryOutput) names.emplace_back(to_string(o));
    if (const auto chosen = distinct_names(*outputs, names)) {
      job.outputs.clear();
      for (const std::string& name : *chosen) job.outputs.push_back(*enum_from_name<Output>(name));
    } else {
      v.problem(outputs->source(), "outputs",
                std::string("got ") + (outputs->is_array() ? "values outside the list, or one twice"
                                                           : type_name(outputs->type())),
                "an array of distinct values from " + enum_name_list<Output>() +
                    " (metrics.json and manifest.json are always written)");
    }
  }
  read_name(v, root, job.name, "the output folder");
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
  if (!job.makes(Output::video)) return std::nullopt;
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

tl::expected<Job, JobError> parse_job(std::string_view text, std::string_view source_name,
                                      const JobContext& context) {
  Validator v(source_name);
  const std::optional<toml::table> parsed = v.parse(text, kMaxJobFileBytes);
  if (!parsed) return tl::unexpected(JobError{std::move(v.problems())});
  const toml::table& root = *parsed;

  Job job;
  v.reject_unknown_keys(root, "", accepted_keys(""));
  read_outputs_and_name(v, root, job);
  ValueSlots slots;
  const sim::Draft draft = read_scenario(v, root, context, slots);
  job.scenario = compile_scenario(v, source_name, root, draft, slots);
  const sim::Scenario& sc = job.scenario;
  if (const toml::table* t = v.table(root, "", "csv")) read_csv(v, *t, sc, job);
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
