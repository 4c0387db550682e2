// boomsimd's validation: the daemon never parses a job file; a child (`boomsim validate` with this
// server's limits, in a worker slot) checks it, and its output names the job or says why not.
#pragma once

#include <filesystem>
#include <string>

#include <tl/expected.hpp>

#include "server/daemon/workers.h"
#include "server/spool/spool.h"

namespace boomsim::server::boomsimd {

struct Daemon;

// What a validator printed, at most kMaxMessageLines lines, each with control characters escaped.
inline constexpr std::size_t kMaxValidationOutput = 64 * 1024;
inline constexpr int kMaxMessageLines = 20;
std::string printable_lines(const std::string& text);

// `boomsim validate job.toml --print-name` with the limits of `config`, run in `folder` with the
// worker's rlimits (CPU: validate_time) and its output into `output_fd`.
ChildSpec validator_spec(const DaemonConfig& config, const std::filesystem::path& folder,
                         int output_fd);

// The job's name, or why it is rejected, from how its validator ended: what it printed
// (`output`), its wait status, and whether it was killed at validate_time (`timed_out`).
tl::expected<std::string, std::string> validation_result(const std::string& output, int wait_status,
                                                         bool timed_out, double validate_time);

// The job file validated in a child process (`boomsim validate` with this server's limits), so
// that a parser bug costs one job, never the daemon. Its output is read by the loop; it must
// end within validate_time, or it is killed (check_deadlines) and the job rejected.
tl::expected<void, std::string> start_validation(Daemon& d, const std::filesystem::path& folder,
                                                 const JobStatus& s);

// Reads what a validator has written so far (at most kMaxValidationOutput is kept).
void read_validation(Worker& v);

// The validator's outcome: the job is REJECTED, or it runs (unless it was cancelled, or the
// daemon began to stop, meanwhile: then it stays PENDING for the next start).
void validated(Daemon& d, Worker& v, int wait_status);

}  // namespace boomsim::server::boomsimd
