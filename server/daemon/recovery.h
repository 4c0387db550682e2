// boomsimd's recovery at start: every job folder a previous daemon left is put back in order, from
// its status.json and the last line of its events.log (written ahead of the status).
#pragma once

#include <optional>
#include <string>

#include "server/spool/spool.h"

namespace boomsim::server::boomsimd {

struct Daemon;

// The transition the last line of a job's events.log names, if it names one: a final state
// ("TIME finish STATE[: why]") or a requeue ("TIME requeue: why", state pending).
struct LoggedTransition {
  JobState state;
  std::string message, time;
};
std::optional<LoggedTransition> parse_logged_transition(const std::string& line);

// A worker lost with the daemon: the daemon's death is not the job's failure, so the attempt
// does not count, but the losses are counted (`lost`, capped by max_lost).
void count_lost_worker(JobStatus& s);
// Why a job whose worker was lost goes back to the queue: "the daemon stopped while it ran
// (worker lost N times)".
std::string lost_worker_why(const JobStatus& s);

// After a crash: every job folder is put back in order; workers of a previous daemon that
// still run are killed first, so nothing runs twice.
void recover(Daemon& d);

}  // namespace boomsim::server::boomsimd
