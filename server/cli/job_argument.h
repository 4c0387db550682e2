// The one optional JOB argument of `linearize` and `stability`: more than one is a usage error,
// none is the paper's job (embedded), a bad job is printed with its problems.
#pragma once

#include <optional>

#include "server/base/command_line.h"
#include "server/job/job_file.h"

namespace boomsim::server {

// The job loaded and validated; none where it was refused (its problems printed on stderr; exit
// kExitInvalidJob). Throws UsageError for a second positional argument.
std::optional<LoadedJob> load_job_argument(const CommandLine& cl);

}  // namespace boomsim::server
