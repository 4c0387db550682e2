// boomsimd: runs the jobs of one spool, each in its own `boomsim run` child process, with limits,
// crash recovery, cancellation, graceful stop and systemd notification.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "server/job/job.h"
#include "server/spool/spool.h"

namespace boomsim::server {

struct DaemonConfig {
  int workers = 0;       // 0: one per two cores, at least one
  int max_attempts = 3;  // starts of a job before a failed or killed worker fails it
  int max_lost = 10;     // workers of a job lost to the daemon's own stop or crash: these do not
                         // count as attempts, but a job that keeps taking the daemon down stops
  bool requeue_on_signal = true;  // a worker killed by a signal: requeue (true) or FAILED
  double wall_time = 3600;        // s per attempt, then TIMEOUT
  double cpu_time = 7200;         // s of CPU per attempt (RLIMIT_CPU)
  double memory_mib = 4096;       // RLIMIT_DATA of a worker
  double output_mib = 4096;       // RLIMIT_FSIZE: the largest file a worker may write
  int llvmpipe_threads = 0;       // LP_NUM_THREADS of a worker; 0: cores / workers - 1, at least 1
  double rescan_interval = 2;     // s between full scans of new/ (inotify can overflow)
  double settle_time = 1;        // s a file written in place in new/ must be left before it is read
  double grace_period = 30;      // s that SIGTERM lets running jobs finish
  double cancel_grace = 5;       // s between TERM and KILL of a cancelled or timed-out worker
  double validate_time = 10;     // s a job file's validation (in a child process) may take
  JobLimits limits;              // checked by that validation: REJECTED beyond them
  bool strict = false;           // a job's warnings REJECT it too (validate --strict)
  SpoolAccess access;            // `group`, `share_results`: a spool several users share
  std::filesystem::path worker;  // the boomsim binary; default: beside boomsimd
  // The only folders controller plug-ins may come from (each owned by root or the daemon's user
  // and not writable by others, checked at each job); none: a job with a plug-in is REJECTED.
  std::vector<std::filesystem::path> plugin_dirs;

  bool operator==(const DaemonConfig&) const = default;
};

// Reads a daemon config (TOML); every problem names the file, line and key.
tl::expected<DaemonConfig, std::string> parse_daemon_config(const std::string& text,
                                                            const std::string& source);

// What boomsimd hands `boomsim validate` and `boomsim run` as --plugin-dirs: the folders joined
// by ':' ("" for none: no plug-in loads).
std::string plugin_dirs_argument(const DaemonConfig& config);

int run_daemon(int argc, char** argv);

}  // namespace boomsim::server
