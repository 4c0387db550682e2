// The pipeline of one run: a validated job → its output folder, stage by stage (simulate, csv,
// figures beside the video, metrics, report, manifest). `boomsim run` calls it, the study runner
// will call it in-process; boomsimd runs it through `boomsim run` in a child process.
#pragma once

#include <cstdint>
#include <filesystem>
#include <set>
#include <span>
#include <string>

#include <tl/expected.hpp>

#include "render/figure_spec.h"
#include "server/job/job_file.h"
#include "server/run/progress.h"

namespace boomsim::server {

struct RunFailure {
  int exit_code;        // an ExitCode
  std::string message;  // what to print, without "boomsim: "
};

// Whether these outputs need the render module (figures or the video).
bool outputs_draw(const std::set<std::string>& outputs);

// Writes every file the sink is given into `folder`, atomically.
render::FigureSink folder_sink(const std::filesystem::path& folder);

// Runs `job` into the folder `target`, writing `outputs` (names from job_outputs());
// job.resolved.toml, metrics.json and manifest.json always. The run is built beside `target` and
// published whole, replacing an earlier run there (anything else only with `replace_any`); on
// failure `target` is left as it was. The render module is loaded first when the outputs draw,
// so a missing module fails before the simulation runs.
tl::expected<void, RunFailure> run_job(const LoadedJob& job, const std::filesystem::path& target,
                                       const std::set<std::string>& outputs, ProgressLine& progress,
                                       bool replace_any = false);

}  // namespace boomsim::server
