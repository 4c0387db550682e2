// `boomsim linearize [JOB] [--at T] [--out DIR] [--force]`: sim::linearize at T, linear.json and
// the Bode figures (through the render module) into DIR, the summary on stdout.
#include "server/cli/linear_cli.h"

#include <filesystem>
#include <iostream>
#include <optional>

#include "render/module.h"
#include "server/base/atomic_file.h"
#include "server/base/command_line.h"
#include "server/base/exit_codes.h"
#include "server/cli/job_argument.h"
#include "server/job/job_file.h"
#include "server/outputs/linear_model.h"
#include "server/run/run.h"
#include "sim/linearize.h"

namespace boomsim::server {

namespace fs = std::filesystem;

const char* const kLinearizeHelp =
    "usage: boomsim linearize [JOB] [--at T] [--out DIR] [--force]\n"
    "the plant (from the joint commands) and the closed loop (from the reference) of JOB\n"
    "(default: the paper's job) linearised at T seconds of its run (default 0; from 0 to the\n"
    "job's duration: the run is simulated to T), by central differences of the loop's own\n"
    "equations. Writes DIR/linear.json (A, B, C, D with the signals' names and units, the\n"
    "operating point, poles, modal frequencies and damping ratios) and the Bode figures\n"
    "bode_<system>_<input>_magnitude and _phase (the job's [figures] formats and size) into DIR\n"
    "(default ./linear-<name>/), and prints the poles. A link at DIR is not followed: refused,\n"
    "or with --force replaced by a folder. A sampled controller is linearised as its\n"
    "continuous-time equivalent (said so). docs/LINEAR.md.\n";

namespace {

// --at: seconds of the job's run, from 0 to its duration.
double time_option(const CommandLine& cl, double duration) {
  try {
    return number_option(cl, "--at", 0, duration).value_or(0.0);
  } catch (UsageError& e) {
    e.message += " (seconds into the job's run: from 0 to its duration)";
    throw;
  }
}

}  // namespace

int command_linearize(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--at", "--out"}, {"--force"});
  const std::optional<LoadedJob> loaded = load_job_argument(cl);
  if (!loaded) return kExitInvalidJob;
  const Job& job = loaded->job;
  const double at = time_option(cl, job.scenario.solver.duration);
  const fs::path out_dir =
      cl.get("--out") ? fs::path(*cl.get("--out")) : fs::path("linear-" + job.name);
  // The module first: a missing one costs nothing but its message.
  auto module = render::load_render_module("the Bode figures");
  if (!module) {
    std::cerr << "boomsim: " << module.error() << "\n";
    return kExitOther;
  }
  auto model = sim::linearize(job.scenario, at);
  if (!model) {
    std::cerr << "boomsim: linearize: the run to t = " << at
              << " s failed at t = " << model.error().time_reached
              << " s: " << model.error().message << "\n";
    return kExitSimulationFailed;
  }
  if (auto made = make_output_folder(out_dir, cl.has("--force")); !made) {
    std::cerr << "boomsim: " << made.error() << "\n";
    return kExitOther;
  }
  const std::string text = linear_json(*model, job.name).dump(1) + "\n";
  if (auto written = write_file_atomically(out_dir / "linear.json", text, Durability::data);
      !written) {
    std::cerr << "boomsim: " << written.error() << "\n";
    return kExitOther;
  }
  auto drawn = (*module)->draw_bode_figures(bode_data(*model, job.figures), folder_sink(out_dir));
  if (!drawn) {
    std::cerr << "boomsim: Bode figures: " << drawn.error() << "\n";
    return kExitOther;
  }
  if (auto synced = fsync_folder(out_dir); !synced) {  // the files' names, all at once
    std::cerr << "boomsim: " << synced.error() << "\n";
    return kExitOther;
  }
  std::cout << linear_summary(*model, job.name) << "wrote " << (out_dir / "linear.json").string()
            << " and " << drawn->size() << " Bode figures\n";
  return kExitOk;
}

}  // namespace boomsim::server
