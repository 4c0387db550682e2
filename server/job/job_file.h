// A job file read from disk (or the embedded paper job) and validated: what every command that
// takes a job starts from.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "server/job/job.h"
#include "server/job/warnings.h"

namespace boomsim::server {

struct LoadedJob {
  Job job;
  std::string text;                  // the file's bytes, for the manifest's hash
  std::string source;                // its path, or "(embedded paper job)"
  std::vector<JobWarning> warnings;  // what is probably a mistake (server/job/warnings.h)
};

// Reads and validates `path` (none: the embedded paper job); its relative paths are relative to
// its folder. `plugin_dirs` (boomsimd's): the only folders a controller plug-in may come from.
// The error is the whole text to print: every problem on its own line, then a summary line.
tl::expected<LoadedJob, std::string> load_job(
    const std::optional<std::string>& path,
    const std::optional<std::vector<std::filesystem::path>>& plugin_dirs = std::nullopt);

// Validates a job's text as load_job does a file's; `source` names it in the problems (its path,
// or what the text came from: the Python package's "<job string>").
tl::expected<LoadedJob, JobError> load_job_text(std::string text, std::string source,
                                                const JobContext& context = {});

}  // namespace boomsim::server
