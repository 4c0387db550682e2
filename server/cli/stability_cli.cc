// `boomsim stability [JOB] [--out DIR] [--force]`: sim::evaluate_stability_cases, its files and
// the margin figure (through the render module) into DIR, the summary on stdout.
#include "server/cli/stability_cli.h"

#include <filesystem>
#include <iostream>
#include <optional>

#include "render/module.h"
#include "server/base/atomic_file.h"
#include "server/base/command_line.h"
#include "server/base/exit_codes.h"
#include "server/cli/job_argument.h"
#include "server/job/job_file.h"
#include "server/outputs/stability_cases.h"
#include "server/run/run.h"

namespace boomsim::server {

namespace fs = std::filesystem;

const char* const kStabilityHelp =
    "usage: boomsim stability [JOB] [--out DIR] [--force]\n"
    "the chassis of JOB ([vehicle.chassis]; default: the paper's job, which has none) on its\n"
    "outriggers in static load cases in the style of EN 280, at every envelope.stability_step\n"
    "seconds of the job's reference: the rated load (vehicle.load); times\n"
    "envelope.overload_factor; and with that, envelope.manual_force at the platform and wind at\n"
    "envelope.wind_speed on basket and booms, both toward the front pad, then both toward the\n"
    "rear, with each of the two loads. Prints each case's smallest margin (the smaller support "
    "reaction over the total\n"
    "weight), when, where and over which line, and the worst case; writes stability.json,\n"
    "stability.csv and the figure stability_margin (the job's [figures] formats and size) into\n"
    "DIR (default ./stability-<name>/). A link at DIR is not followed: refused, or with --force\n"
    "replaced by a folder. Exit 5 where the worst margin is below\n"
    "envelope.min_stability_margin (below 0: the vehicle tips), 3 where a pose's static sag does\n"
    "not settle. docs/VEHICLE.md.\n";

namespace {

int fail(const std::string& message, int code = kExitOther) {
  std::cerr << "boomsim: " << message << "\n";
  return code;
}

}  // namespace

int command_stability(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--out"}, {"--force"});
  const std::optional<LoadedJob> loaded = load_job_argument(cl);
  if (!loaded) return kExitInvalidJob;
  const Job& job = loaded->job;
  if (const auto refused = sim::stability_refusal(job.scenario)) {
    std::cerr << loaded->source << ": " << refused->key << ": " << refused->what
              << "; accepted: " << refused->accepted << "\n";
    return kExitInvalidJob;
  }
  const fs::path out_dir =
      cl.get("--out") ? fs::path(*cl.get("--out")) : fs::path("stability-" + job.name);
  auto module = render::load_render_module("the stability figure");
  if (!module) return fail(module.error());
  const auto evaluated = sim::evaluate_stability_cases(job.scenario);
  if (!evaluated) return fail("stability: " + evaluated.error(), kExitSimulationFailed);
  const sim::StabilityStudy& study = *evaluated;
  if (auto made = make_output_folder(out_dir, cl.has("--force")); !made) return fail(made.error());
  const std::string json = stability_cases_json(job.scenario, study, job.name).dump(1) + "\n";
  for (const auto& [name, text] : {std::pair{"stability.json", json},
                                   std::pair{"stability.csv", stability_cases_csv(study)}}) {
    if (auto written = write_file_atomically(out_dir / name, text, Durability::data); !written)
      return fail(written.error());
  }
  if (auto written = write_csv_metadata(
          out_dir / "stability.csv", "boomsim stability: the static load cases along the reference",
          stability_csv_columns(study), Durability::data);
      !written)
    return fail(written.error());
  const render::StabilityFigureData data{&study, job.scenario.envelope.min_stability_margin,
                                         job.figures};
  auto drawn = (*module)->draw_stability_figures(data, folder_sink(out_dir));
  if (!drawn) return fail("stability figure: " + drawn.error());
  if (auto synced = fsync_folder(out_dir); !synced) return fail(synced.error());
  std::cout << stability_summary(job.scenario, study, job.name) << "wrote "
            << (out_dir / "stability.json").string() << ", stability.csv and the figure "
            << "stability_margin\n";
  return stability_holds(job.scenario, study) ? kExitOk : kExitLeftEnvelope;
}

}  // namespace boomsim::server
