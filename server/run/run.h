// The pipeline of one run: a validated job → its output folder, stage by stage (simulate, csv,
// figures beside the video, metrics, report, manifest). `boomsim run` calls it, the study runner
// calls it in-process for every variant; boomsimd runs it through `boomsim run` in a child process.
#pragma once

#include <cstdint>
#include <filesystem>
#include <set>
#include <span>
#include <string>

#include <tl/expected.hpp>

#include <nlohmann/json.hpp>

#include "render/figure_spec.h"
#include "render/module.h"
#include "server/base/atomic_file.h"
#include "server/base/exit_codes.h"
#include "server/job/job_file.h"
#include "server/run/progress.h"
#include "server/run/run_folder.h"
#include "sim/trajectory.h"

namespace boomsim::server {

struct RunFailure {
  FailureKind kind;
  std::string message;  // what to print, without "boomsim: "
};

// How a run that wrote its outputs ended: at its duration, or stopped by its envelope (every
// output written up to then); the limits crossed either way.
struct RunEnd {
  sim::EnvelopeOutcome envelope;
  bool left_envelope() const { return envelope.stopped; }
};

// Writes every file the sink is given into `folder`, atomically.
render::FigureSink folder_sink(const std::filesystem::path& folder,
                               Durability durability = Durability::data);

// A run as the caller keeps it in memory (the Python package's boomsim.run): the trajectory,
// metrics.json's object and manifest.json's (without "files" for a run that wrote none).
struct RunResult {
  sim::Trajectory trajectory;
  nlohmann::json metrics;
  nlohmann::json manifest;
  bool left_envelope() const { return trajectory.envelope.stopped; }
};

// How one run's files are written.
struct RunSettings {
  // Durability::data (what `boomsim run` does): each file's bytes are synced, the folder once with
  // manifest.json. Durability::none: nothing is synced (a study syncs many variants at once).
  Durability durability = Durability::data;
  nlohmann::json manifest_extra = nlohmann::json::object();  // merged into manifest.json
  RunResult* keep = nullptr;  // where given, the run is also moved here once it is written
};

// Writes the run of `job` into `out_dir`, a private folder nobody else writes (a RunFolder's
// building folder), stage by stage, manifest.json last; `module` must be loaded when the
// outputs draw. On failure the files written so far stay in `out_dir`.
tl::expected<RunEnd, RunFailure> write_run(const LoadedJob& job,
                                           const std::filesystem::path& out_dir, OutputSet outputs,
                                           const render::RenderModule* module,
                                           ProgressLine& progress,
                                           const RunSettings& settings = {});

// Runs `job` into the folder `target`, writing `outputs`;
// job.resolved.toml, metrics.json and manifest.json always. The run is built beside `target` and
// published whole, replacing an earlier run there (anything else only with Replace::anything); on
// failure `target` is left as it was. The render module is loaded first when the outputs draw,
// so a missing module fails before the simulation runs.
tl::expected<RunEnd, RunFailure> run_job(const LoadedJob& job, const std::filesystem::path& target,
                                         OutputSet outputs, ProgressLine& progress,
                                         Replace replace = Replace::earlier_run,
                                         const RunSettings& settings = {});

// The run of `job` in memory only, through the same stages as write_run but writing nothing:
// simulate, metrics, the manifest's header (its stages, solver, method, envelope, warnings).
tl::expected<RunResult, RunFailure> run_in_memory(const LoadedJob& job, ProgressLine& progress);

}  // namespace boomsim::server
