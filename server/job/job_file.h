// A job file read from disk (or the embedded paper job) and validated: what every command that
// takes a job starts from.
#pragma once

#include <optional>
#include <string>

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

// Reads and validates `path` (none: the embedded paper job). The error is the whole text to
// print: every problem on its own line, then a summary line.
tl::expected<LoadedJob, std::string> load_job(const std::optional<std::string>& path);

// Validates a job's text as load_job does a file's; `source` names it in the problems (its path,
// or what the text came from: the Python package's "<job string>").
tl::expected<LoadedJob, JobError> load_job_text(std::string text, std::string source);

}  // namespace boomsim::server
