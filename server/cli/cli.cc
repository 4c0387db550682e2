// The `boomsim` commands: each parses its arguments and calls the room that does the work (the
// run pipeline, the outputs, the render module, the spool client); exit codes from exit_codes.h.
#include "server/cli/cli.h"

#include <algorithm>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/module.h"
#include "server/base/atomic_file.h"
#include "server/base/command_line.h"
#include "server/base/number_format.h"
#include "server/base/text.h"
#include "server/cli/linear_cli.h"
#include "server/cli/spool_commands.h"
#include "server/cli/stability_cli.h"
#include "server/cli/study_cli.h"
#include "server/job/job.h"
#include "server/job/job_file.h"
#include "server/job/job_keys.h"
#include "server/job/warnings.h"
#include "server/outputs/check.h"
#include "server/outputs/envelope.h"
#include "server/outputs/report.h"
#include "server/outputs/trajectory_csv.h"
#include "server/run/run.h"
#include "server/study/study_answers.h"
#include "server/study/study_check.h"
#include "server/study/study_child.h"
#include "server/study/study_run.h"
#include "sim/plugin_law.h"
#include "sim/version.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: boomsim run [JOB] [--out DIR] [--only LIST] [--force] [--strict]\n"
    "                   [--plugin-dirs DIRS]\n"
    "       boomsim submit JOB [--spool DIR] [--parsable] [--test-only]\n"
    "       boomsim status [ID] [--json] | list [--state S] [--json] | wait ID [--timeout S]\n"
    "       boomsim cancel ID | fetch ID [--out DIR] [--force] [video|figures|report|csv|all]\n"
    "       boomsim logs ID\n"
    "       boomsim validate JOB [--max-duration S] [--max-pixels N] [--max-fps N]\n"
    "                        [--max-frames N] [--max-steps N] [--print-name] [--strict]\n"
    "                        [--plugin-dirs DIRS]\n"
    "       boomsim figures RUN_DIR [RUN_DIR ...] --out DIR [--sets LIST] [--formats LIST] "
    "[--force]\n"
    "       boomsim check RUN_DIR|STUDY_DIR --expect EXPECT.toml [--json]\n"
    "       boomsim report RUN_DIR [RUN_DIR ...] --out DIR [--force]\n"
    "       boomsim linearize [JOB] [--at T] [--out DIR] [--force]\n"
    "       boomsim stability [JOB] [--out DIR] [--force]\n"
    "       boomsim study validate|list STUDY | study run STUDY [--out DIR] [--jobs N]\n"
    "                        [--expect E.toml] | study report DIR [--expect E.toml]\n"
    "       boomsim study resume DIR [--jobs N] | study status DIR | study collect DIR\n"
    "       boomsim --version\n"
    "\n"
    "run       simulate JOB (default: the paper's Section IV job, embedded) and write its\n"
    "          outputs into DIR (default ./boomsim-out/<name>/). --only takes a comma list of\n"
    "          outputs: csv (trajectory.csv, steps.csv), figures, video (video.mp4 and\n"
    "          still_<t>.png), report (report.html).\n"
    "          job.resolved.toml, metrics.json and manifest.json are always written.\n"
    "          DIR holds exactly this run: it appears whole when the run succeeds, replacing\n"
    "          an earlier run; a folder that is not a run is replaced only with --force.\n"
    "validate  check JOB and print its problems (file:line:column: key: what is wrong;\n"
    "          accepted: what is accepted). The --max options check a server's limits, as\n"
    "          boomsimd does; --print-name prints only the job's name.\n"
    "          run and validate print a job's warnings (file:line:column: key: warning: what\n"
    "          is probably a mistake); --strict makes them errors (exit 2, nothing written).\n"
    "          --plugin-dirs (boomsimd's): controller plug-ins only from these folders\n"
    "          (':'-separated; \"\" for none), owned by root or the user, not writable by others.\n"
    "figures   redraw figures from finished runs, overlaid with a legend naming each run.\n"
    "          --sets: paper, modes, forces, energy, solver, vehicle, sway, stability;\n"
    "          --formats: png, svg (defaults: the first run's [figures]).\n"
    "\n"
    "check     compare a run's metrics.json with thresholds, e.g.\n"
    "          \"settling_time.theta2\" = { below = 0.5 }\n"
    "report    a report of several runs side by side, with overlaid figures.\n"
    "linearize the plant and the closed loop of JOB linearised at T s of its run:\n"
    "          linear.json (A, B, C, D, poles, modes) and Bode figures into DIR.\n"
    "stability the chassis on its outriggers in static load cases along JOB's reference\n"
    "          (EN 280's style): stability.json, stability.csv and a figure into DIR.\n"
    "study     many variants of a job (grid axes times random samples of job keys):\n"
    "          validate prints their count, list their values; run runs them all on N\n"
    "          threads into DIR (default ./boomsim-out/<name>/) with summary.csv;\n"
    "          resume runs what a folder still lacks; status counts its variants.\n"
    "\n"
    "submit, status, list, wait, cancel, fetch, logs: jobs queued for boomsimd in the spool\n"
    "          --spool DIR, else $BOOMSIM_SPOOL, else $XDG_STATE_HOME/boomsim/spool, else\n"
    "          ~/.local/state/boomsim/spool.\n"
    "\n"
    "exit codes: 0 success, 1 other error, 2 invalid job (or expectations file),\n"
    "            3 simulation failed, 4 expectations not met, 5 left its envelope (run;\n"
    "            stability: the worst case below envelope.min_stability_margin); wait:\n"
    "            0 COMPLETED, 5 ENVELOPE, 6 REJECTED, 7 CANCELLED,\n"
    "            8 TIMEOUT, 9 the wait itself timed out, 10 FAILED\n";

// `boomsim COMMAND --help`: the command's usage and what it does.
const std::map<std::string, std::string>& command_help() {
  static const std::map<std::string, std::string> help = {
      {"run",
       "usage: boomsim run [JOB] [--out DIR] [--only LIST] [--force] [--strict]\n"
       "simulate JOB (default: the paper's Section IV job, embedded) and write its outputs into\n"
       "DIR (default ./boomsim-out/<name>/). --only takes a comma list of outputs: csv\n"
       "(trajectory.csv, steps.csv), figures, video (video.mp4 and still_<t>.png), report\n"
       "(report.html); job.resolved.toml, metrics.json and manifest.json are always written.\n"
       "DIR holds exactly this run: it appears whole when the run succeeds, replacing an earlier\n"
       "run; a folder that is not a run is replaced only with --force. The job's warnings\n"
       "(file:line:column: key: warning: ...) are printed and listed in manifest.json and the\n"
       "report; --strict makes them errors (exit 2, nothing written). --plugin-dirs DIRS\n"
       "(boomsimd's): controller plug-ins only from these ':'-separated folders (\"\": none).\n"},
      {"study", std::string(kStudyHelp)},
      {"linearize", std::string(kLinearizeHelp)},
      {"stability", std::string(kStabilityHelp)},
      {"validate",
       "usage: boomsim validate JOB [--max-duration S] [--max-pixels N] [--max-fps N]\n"
       "                        [--max-frames N] [--max-steps N] [--print-name] [--strict]\n"
       "check JOB and print its problems (file:line:column: key: what is wrong; accepted: what\n"
       "is accepted). The --max options check a server's limits, as boomsimd does;\n"
       "--print-name prints only the job's name. Warnings (file:line:column: key: warning:\n"
       "what is probably a mistake) are printed, but not with --print-name; --strict makes\n"
       "them errors (exit 2). --plugin-dirs DIRS (boomsimd's): controller plug-ins only from\n"
       "these ':'-separated folders (\"\": none), owned by root or the user, not writable by\n"
       "others.\n"},
      {"figures",
       "usage: boomsim figures RUN_DIR [RUN_DIR ...] --out DIR [--sets LIST] [--formats LIST]\n"
       "                       [--force]\n"
       "redraw figures from finished runs, overlaid with a legend naming each run. --sets:\n"
       "paper, modes, forces, energy, solver, vehicle, sway, stability; --formats: png, svg\n"
       "(defaults: the first run's [figures]). A link at DIR is not followed: refused, or with "
       "--force\n"
       "replaced by a folder.\n"},
      {"check",
       "usage: boomsim check RUN_DIR|STUDY_DIR --expect EXPECT.toml [--json]\n"
       "compare a run's metrics.json with thresholds, e.g.\n"
       "  \"settling_time.theta2\" = { below = 0.5 }\n"
       "or every variant of a study, e.g. { all_below = 0.005 }: it says who passes (the\n"
       "first 20 passing and failing variants with their values; --json lists all), the\n"
       "values of each grid axis for which it holds whatever the other axes are, and the\n"
       "cells of each pair of grid axes for which it holds for every value of the others.\n"
       "exit 0 when every expectation holds, 4 when one does not, 2 for a bad file.\n"},
      {"report",
       "usage: boomsim report RUN_DIR [RUN_DIR ...] --out DIR [--force]\n"
       "a report of one run, or of several side by side with overlaid figures. A link at DIR\n"
       "is not followed: refused, or with --force replaced by a folder.\n"},
      {"submit",
       "usage: boomsim submit JOB [--spool DIR] [--parsable] [--test-only]\n"
       "queue JOB for boomsimd (--test-only: validate only; --parsable: print only the id).\n"},
      {"status", "usage: boomsim status [ID] [--json] [--spool DIR]\nthe spool's jobs, or one.\n"},
      {"list",
       "usage: boomsim list [--state S] [--json] [--spool DIR]\n"
       "the spool's jobs; --state (in any case): only those in state S.\n"},
      {"wait",
       "usage: boomsim wait ID [--timeout S] [--spool DIR]\n"
       "wait for a job to end: a progress bar on a terminal, else a line at each change of state\n"
       "and at most one progress line a minute. Exit 0 COMPLETED, 5 ENVELOPE, 6 REJECTED,\n"
       "7 CANCELLED, 8 TIMEOUT, 10 FAILED, 9 when the wait itself timed out, 1 when the job's\n"
       "folder is not one boomsimd made (FOREIGN).\n"},
      {"cancel", "usage: boomsim cancel ID [--spool DIR]\nask boomsimd to cancel a job.\n"},
      {"fetch",
       "usage: boomsim fetch ID [--out DIR] [--force] [video|figures|report|csv|all] [--spool "
       "DIR]\n"
       "copy a finished job's results out of the spool into DIR (default ./ID); a link at DIR\n"
       "is not followed: refused, or with --force replaced by a folder.\n"},
      {"logs", "usage: boomsim logs ID [--spool DIR]\na job's events.log and worker.log.\n"},
  };
  return help;
}

struct RunOptions {
  std::optional<std::string> job_path;
  std::optional<std::string> out_dir;
  std::optional<OutputSet> outputs;                  // --only; else the job's `outputs`
  bool force = false;                                // replace what --out holds, even if not a run
  bool strict = false;                               // the job's warnings are errors
  std::optional<std::vector<fs::path>> plugin_dirs;  // --plugin-dirs (boomsimd's)
};

// --plugin-dirs A:B (boomsimd's plugin_dirs; "": none), when given.
std::optional<std::vector<fs::path>> plugin_dirs_option(const CommandLine& cl) {
  const std::optional<std::string> given = cl.get("--plugin-dirs");
  if (!given) return std::nullopt;
  std::vector<fs::path> dirs;
  std::stringstream in(*given);
  for (std::string dir; std::getline(in, dir, ':');)
    if (!dir.empty()) dirs.emplace_back(dir);
  return dirs;
}

// A comma list whose every item is one of `accepted`, in the order given.
std::vector<std::string> parse_list(const std::string& option, const std::string& list,
                                    const std::vector<std::string>& accepted) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  std::string names;
  for (const auto& a : accepted) names += (names.empty() ? "" : ", ") + a;
  while (std::getline(in, item, ',')) {
    if (std::find(accepted.begin(), accepted.end(), item) == accepted.end()) {
      throw UsageError{option + ": unknown value '" + item + "'; accepted: " + names};
    }
    if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
  }
  if (out.empty()) throw UsageError{option + " needs a comma list, from: " + names};
  return out;
}

OutputSet parse_only(const std::string& list) {
  std::vector<std::string> names;
  for (Output o : kEveryOutput) names.emplace_back(to_string(o));
  OutputSet outputs;
  for (const std::string& item : parse_list("--only", list, names))
    outputs.insert(*enum_from_name<Output>(item));
  return outputs;
}

RunOptions parse_run_options(const std::vector<std::string>& args) {
  const CommandLine cl =
      parse_command_line(args, {"--out", "--only", "--plugin-dirs"}, {"--force", "--strict"});
  if (cl.positional.size() > 1) {
    throw UsageError{"only one job file may be given, got '" + cl.positional[0] + "' and '" +
                     cl.positional[1] + "'"};
  }
  RunOptions opts;
  if (!cl.positional.empty()) opts.job_path = cl.positional[0];
  opts.out_dir = cl.get("--out");
  if (auto only = cl.get("--only")) opts.outputs = parse_only(*only);
  opts.force = cl.has("--force");
  opts.strict = cl.has("--strict");
  opts.plugin_dirs = plugin_dirs_option(cl);
  return opts;
}

// Prints a job's problems; nullopt when it cannot be used.
std::optional<LoadedJob> load_job_or_print(
    const std::optional<std::string>& path,
    const std::optional<std::vector<fs::path>>& plugin_dirs = std::nullopt) {
  auto loaded = load_job(path, plugin_dirs);
  if (!loaded) {
    std::cerr << loaded.error();
    return std::nullopt;
  }
  return std::move(*loaded);
}

// Prints the job's warnings (unless `quiet`); with --strict they are errors, said after them:
// false when the job may not be used.
bool warnings_allow(const LoadedJob& loaded, bool strict, bool quiet = false) {
  if (!quiet || strict) std::cerr << warnings_text(loaded.warnings);
  if (!strict || loaded.warnings.empty()) return true;
  const std::size_t n = loaded.warnings.size();
  std::cerr << "boomsim: " << printable(loaded.source) << ": invalid job under --strict (" << n
            << (n == 1 ? " warning)\n" : " warnings)\n");
  return false;
}

// A JSON file of a finished run's folder (metrics.json, manifest.json: an object); such folders
// may be shared, so links are not followed.
std::optional<nlohmann::json> read_json(const fs::path& path) {
  auto text = read_whole_file(path, /*follow_links=*/false);
  if (!text) {
    std::cerr << "boomsim: " << text.error() << "\n";
    return std::nullopt;
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "boomsim: " << path.string() << ": not valid JSON: " << e.what() << "\n";
    return std::nullopt;
  }
  if (!j.is_object()) {
    std::cerr << "boomsim: " << path.string() << ": not a JSON object, as boomsim run writes it\n";
    return std::nullopt;
  }
  return j;
}

// A finished run's folder read back: its resolved job and trajectory, and the name its curves and
// columns carry (the job's name; the folder's where names repeat).
struct FinishedRun {
  fs::path folder;
  LoadedJob job;
  sim::Trajectory trajectory;
  std::string label;
};

// Prints what is wrong and sets `exit_code` when a folder cannot be read.
std::vector<FinishedRun> load_finished_runs(const std::vector<std::string>& dirs, int& exit_code) {
  std::vector<FinishedRun> runs;
  for (const std::string& dir : dirs) {
    std::optional<LoadedJob> job =
        load_job_or_print((fs::path(dir) / "job.resolved.toml").string());
    if (!job) {
      exit_code = kExitInvalidJob;
      return {};
    }
    auto traj =
        read_trajectory_csv(fs::path(dir) / "trajectory.csv", csv_bounds(job->job.scenario.solver));
    if (!traj) {
      std::cerr << "boomsim: " << traj.error() << "\n";
      exit_code = kExitOther;
      return {};
    }
    traj->vehicle = job->job.scenario.vehicle;  // the plant its samples belong to (its modes)
    if (const sim::PlatformPath* path = job->job.scenario.reference.path())
      traj->waypoints = path->waypoints;
    runs.push_back({dir, std::move(*job), std::move(*traj), {}});
  }
  for (FinishedRun& run : runs) {
    run.label = run.job.job.name;
    for (const FinishedRun& other : runs) {
      if (&other != &run && other.job.job.name == run.job.job.name) {
        run.label = run.folder.filename().string();
      }
    }
  }
  exit_code = kExitOk;
  return runs;
}

std::vector<render::FigureRun> figure_runs(const std::vector<FinishedRun>& runs) {
  std::vector<render::FigureRun> out;
  for (const FinishedRun& r : runs) {
    const sim::ControllerSettings& c = r.job.job.scenario.controller;
    out.push_back({r.label, &r.trajectory, c.c1, c.c2, &r.job.job.scenario.actuators,
                   &r.job.job.scenario.disturbance, r.job.job.video.deflection_floor,
                   &r.job.job.scenario.chassis});
  }
  return out;
}

// figures' and report's --out: a link there is refused unless --force (make_output_folder).
bool make_folder(const fs::path& folder, bool force) {
  auto made = make_output_folder(folder, force);
  if (!made) std::cerr << "boomsim: " << made.error() << "\n";
  return made.has_value();
}

// The limits the run crossed, on stderr: what stopped it, or each as a warning.
void print_envelope(const std::string& source, const sim::EnvelopeOutcome& envelope) {
  for (const sim::EnvelopeViolation& v : envelope.violations) {
    std::cerr << "boomsim: " << source << ": " << v.key << ": "
              << (envelope.stopped ? "" : "warning: ") << violation_line(v) << "\n";
  }
  if (envelope.stopped) {
    std::cerr << "boomsim: " << source << ": the run left its envelope and was stopped at t = "
              << format_number(envelope.stopped_at)
              << " s (envelope.on_violation = \"stop\"); every output is written up to then\n";
  }
}

int command_run(const std::vector<std::string>& args) {
  const RunOptions opts = parse_run_options(args);
  const std::optional<LoadedJob> loaded = load_job_or_print(opts.job_path, opts.plugin_dirs);
  if (!loaded || !warnings_allow(*loaded, opts.strict)) return kExitInvalidJob;
  const Job& job = loaded->job;
  // A plug-in that crashes takes the run with it: it says which, and with what signal.
  if (job.scenario.controller.kind == sim::ControllerKind::plugin) sim::report_plugin_crashes();
  const OutputSet outputs = opts.outputs ? *opts.outputs : OutputSet::of(job.outputs);
  auto progress = ProgressLine::open();
  if (!progress) {
    std::cerr << "boomsim: " << progress.error() << "\n";
    return kExitOther;
  }
  const fs::path out_dir =
      opts.out_dir ? fs::path(*opts.out_dir) : fs::path("boomsim-out") / job.name;
  auto run = run_job(*loaded, out_dir, outputs, **progress,
                     opts.force ? Replace::anything : Replace::earlier_run);
  if (!run) {
    std::cerr << (run.error().kind == FailureKind::invalid_job ? "" : "boomsim: ")
              << run.error().message << "\n";
    return exit_code_of(run.error().kind);
  }
  print_envelope(loaded->source, run->envelope);
  std::cout << out_dir.string() << "\n";
  return run->left_envelope() ? kExitLeftEnvelope : kExitOk;
}

// The render module for a command that draws, or nullptr with the reason printed.
const render::RenderModule* render_module_or_print(const char* needed_by) {
  auto module = render::load_render_module(needed_by);
  if (!module) {
    std::cerr << "boomsim: " << module.error() << "\n";
    return nullptr;
  }
  return *module;
}

// `check RUN_DIR --expect E.toml [--json]`: a run's metrics against thresholds.
int check_run(const std::string& dir, const std::string& text, const std::string& source,
              bool as_json) {
  const std::optional<nlohmann::json> metrics = read_json(fs::path(dir) / "metrics.json");
  if (!metrics) return kExitOther;
  const auto outcome = check_metrics(*metrics, text, source);
  if (!outcome) {
    std::cerr << outcome.error().message();
    return kExitInvalidJob;
  }
  if (as_json) {
    std::cout << nlohmann::json{{"dir", dir},
                                {"met", outcome->passed.size()},
                                {"not_met", outcome->failed.size()},
                                {"passed", outcome->passed},
                                {"failed", outcome->failed}}
                     .dump()
              << "\n";
  } else {
    for (const std::string& line : outcome->passed) std::cout << "pass  " << line << "\n";
    for (const std::string& line : outcome->failed) std::cout << "FAIL  " << line << "\n";
    std::cout << dir << ": " << outcome->passed.size() << " expectations met, "
              << outcome->failed.size() << " not met\n";
  }
  return outcome->failed.empty() ? kExitOk : kExitChecksFailed;
}

// The same over a study's variants, saying who passes.
int check_study_dir(const std::string& dir, const std::string& text, const std::string& source,
                    bool as_json) {
  auto folder = load_study_folder(dir);
  if (!folder) {
    std::cerr << "boomsim: " << folder.error() << "\n";
    return kExitOther;
  }
  auto checked = check_study_verdicts(*folder, text, source);
  if (!checked && checked.error().of_the_folder) {
    std::cerr << "boomsim: " << checked.error().problems.front() << "\n";
    return kExitOther;
  }
  if (!checked) {
    std::cerr << checked.error().message();
    return kExitInvalidJob;
  }
  if (as_json)
    std::cout << study_check_json(*folder, *checked).dump() << "\n";
  else
    std::cout << study_check_text(*folder, *checked);
  return checked->outcome.failed.empty() ? kExitOk : kExitChecksFailed;
}

int command_check(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--expect"}, {"--json"});
  const std::optional<std::string> expect = cl.get("--expect");
  if (cl.positional.size() != 1 || !expect) {
    throw UsageError{"usage: boomsim check RUN_DIR|STUDY_DIR --expect EXPECT.toml [--json]"};
  }
  const std::string dir = cl.positional[0];
  auto text = read_whole_file(*expect, /*follow_links=*/true, kMaxJobFileBytes);
  if (!text) {
    std::cerr << "boomsim: expectations: " << text.error() << "\n";
    return kExitInvalidJob;
  }
  // A study's folder: expectations over its variants.
  if (fs::exists(fs::path(dir) / "study.json"))
    return check_study_dir(dir, *text, *expect, cl.has("--json"));
  return check_run(dir, *text, *expect, cl.has("--json"));
}

int command_report(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--out"}, {"--force"});
  const std::optional<std::string> out_dir = cl.get("--out");
  if (cl.positional.empty() || !out_dir) {
    throw UsageError{"usage: boomsim report RUN_DIR... --out DIR [--force]"};
  }
  int exit_code = kExitOk;
  const std::vector<FinishedRun> finished = load_finished_runs(cl.positional, exit_code);
  if (exit_code != kExitOk) return exit_code;
  std::vector<ReportRun> runs;
  for (const FinishedRun& r : finished) {
    auto metrics = read_json(r.folder / "metrics.json");
    auto manifest = read_json(r.folder / "manifest.json");
    if (!metrics || !manifest) return kExitOther;
    manifest->erase("outputs");
    runs.push_back({r.label, r.job.job, *metrics, *manifest});
  }
  const render::RenderModule* module = render_module_or_print("the report's figures");
  if (!module || !make_folder(*out_dir, cl.has("--force"))) return kExitOther;
  render::FigureSpec spec = runs.front().job.figures;
  spec.formats = {render::FigureFormat::png};
  if (auto drawn = module->draw_figures(figure_runs(finished), spec, folder_sink(*out_dir), {});
      !drawn) {
    std::cerr << "boomsim: figures: " << drawn.error() << "\n";
    return kExitOther;
  }
  const auto html = render_report(runs, *out_dir, render::figure_names(spec));
  if (!html) {
    std::cerr << "boomsim: " << html.error() << "\n";
    return kExitOther;
  }
  // Synced with its folder, which makes the figures' names durable too.
  if (auto w = write_file_atomically(fs::path(*out_dir) / "report.html", *html); !w) {
    std::cerr << "boomsim: " << w.error() << "\n";
    return kExitOther;
  }
  std::cout << (fs::path(*out_dir) / "report.html").string() << "\n";
  return kExitOk;
}

int command_figures(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--out", "--sets", "--formats"}, {"--force"});
  const std::optional<std::string> out_dir = cl.get("--out"), sets = cl.get("--sets"),
                                   formats = cl.get("--formats");
  if (cl.positional.empty()) throw UsageError{"figures needs at least one finished run folder"};
  if (!out_dir) throw UsageError{"figures needs --out DIR"};
  render::FigureSpec spec;
  if (sets) spec.sets = parse_list("--sets", *sets, render::figure_set_names());
  std::vector<render::FigureFormat> chosen;
  if (formats) {
    std::vector<std::string> names;
    for (const auto& [value, name] : EnumNames<render::FigureFormat>::names) names.push_back(name);
    for (const auto& f : parse_list("--formats", *formats, names)) {
      chosen.push_back(*enum_from_name<render::FigureFormat>(f));
    }
  }
  int exit_code = kExitOk;
  const std::vector<FinishedRun> finished = load_finished_runs(cl.positional, exit_code);
  if (exit_code != kExitOk) return exit_code;
  // Defaults: the first run's [figures].
  const render::FigureSpec& first = finished.front().job.job.figures;
  spec.canvas = first.canvas;
  if (!sets) spec.sets = first.sets;
  spec.formats = formats ? chosen : first.formats;
  const std::vector<render::FigureRun> runs = figure_runs(finished);
  const render::RenderModule* module = render_module_or_print("figures");
  if (!module || !make_folder(*out_dir, cl.has("--force"))) return kExitOther;
  ProgressLine progress;
  auto drawn = module->draw_figures(runs, spec, folder_sink(*out_dir),
                                    [&](double f) { progress.update("figures", f); });
  if (!drawn) {
    std::cerr << "boomsim: figures: " << drawn.error() << "\n";
    return kExitOther;
  }
  if (auto synced = fsync_folder(*out_dir); !synced) {  // the figures' names, all at once
    std::cerr << "boomsim: " << synced.error() << "\n";
    return kExitOther;
  }
  progress.done("figures", std::to_string(drawn->size()) + " figures of " +
                               std::to_string(runs.size()) + " runs");
  std::cout << *out_dir << "\n";
  return kExitOk;
}

// `validate JOB`, and the server's limits when given (boomsimd validates each job file this way,
// in a child process of its own, with --print-name).
int command_validate(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args,
                                            {"--max-duration", "--max-pixels", "--max-fps",
                                             "--max-frames", "--max-steps", "--plugin-dirs"},
                                            {"--print-name", "--strict"});
  if (cl.positional.size() != 1) throw UsageError{"validate takes exactly one job file"};
  JobLimits limits;
  const bool limited = !cl.options.empty();
  // Each limit not given is its widest.
  const JobLimitBounds b = job_limit_bounds();
  auto integer = [&](const char* name, IntegerBound bound) {
    return integer_option(cl, name, bound.lo, bound.hi).value_or(bound.hi);
  };
  limits.max_duration = number_option(cl, "--max-duration", b.max_duration.lo, b.max_duration.hi)
                            .value_or(b.max_duration.hi);
  limits.max_pixels = integer("--max-pixels", b.max_pixels);
  limits.max_fps = static_cast<int>(integer("--max-fps", b.max_fps));
  limits.max_frames = integer("--max-frames", b.max_frames);
  limits.max_steps = integer("--max-steps", b.max_steps);
  const std::string& path = cl.positional[0];
  const std::optional<LoadedJob> loaded = load_job_or_print(path, plugin_dirs_option(cl));
  // boomsimd's child (--print-name) prints one line, the name, unless the warnings are errors.
  if (!loaded || !warnings_allow(*loaded, cl.has("--strict"), cl.has("--print-name")))
    return kExitInvalidJob;
  if (auto over = limited ? over_limits(loaded->job, limits) : std::nullopt) {
    std::cerr << path << ": " << *over << "\n";
    return kExitInvalidJob;
  }
  if (cl.has("--print-name")) {
    std::cout << loaded->job.name << "\n";
    return kExitOk;
  }
  std::cout << path << ": valid job '" << loaded->job.name << "' ("
            << sim::sample_count(loaded->job.scenario.solver) << " samples over "
            << loaded->job.scenario.solver.duration << " s)\n";
  return kExitOk;
}

}  // namespace

int run_cli(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string current_command;
  try {
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
      std::cout << kUsage;
      return args.empty() ? kExitOther : kExitOk;
    }
    if (args[0] == "--version") {
      std::cout << "boomsim " << build_text() << "\n";
      return kExitOk;
    }
    const std::string command = args[0];
    args.erase(args.begin());
    if (const auto help = command_help().find(command);
        help != command_help().end() &&
        std::any_of(args.begin(), args.end(),
                    [](const std::string& a) { return a == "--help" || a == "-h"; })) {
      std::cout << help->second;
      return kExitOk;
    }
    current_command = command;
    // A study's plug-in variants run in fresh processes of this program (study_child.h).
    std::error_code ec;
    if (const auto self = std::filesystem::read_symlink("/proc/self/exe", ec); !ec)
      set_variant_program(self);
    if (command == "__study-variant") return variant_child_main(args);  // not for users
    if (command == "run") return command_run(args);
    if (command == "validate") return command_validate(args);
    if (command == "study") return command_study(args);
    if (command == "figures") return command_figures(args);
    if (command == "check") return command_check(args);
    if (command == "report") return command_report(args);
    if (command == "linearize") return command_linearize(args);
    if (command == "stability") return command_stability(args);
    if (command == "submit") return command_submit(args);
    if (command == "status") return command_status(args);
    if (command == "list") return command_list(args);
    if (command == "wait") return command_wait(args);
    if (command == "cancel") return command_cancel(args);
    if (command == "fetch") return command_fetch(args);
    if (command == "logs") return command_logs(args);
    throw UsageError{"unknown command '" + command + "'"};
  } catch (const UsageError& e) {
    // One line and where to read more, not the whole usage.
    const bool known = command_help().contains(current_command);
    std::cerr << "boomsim: " << e.message << "\n"
              << "Try 'boomsim " << (known ? current_command + " --help" : "--help") << "'.\n";
    return kExitOther;
  } catch (const std::exception& e) {
    std::cerr << "boomsim: " << e.what() << "\n";
    return kExitOther;
  }
}

}  // namespace boomsim::server
