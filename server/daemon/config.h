// boomsimd's config: besides parse_daemon_config (daemon.h), the defaults that depend on the
// machine's cores, and what a SIGHUP reload keeps of the running config.
#pragma once

#include <cstddef>

#include "server/daemon/daemon.h"

namespace boomsim::server::boomsimd {

inline constexpr std::size_t kMaxConfigBytes = 1 << 20;  // a daemon config is a few lines

// The machine's cores, at least 1.
int machine_cores();

// `config` with its machine-dependent settings filled in for `cores`: workers (0: one per two
// cores, at least one) and llvmpipe_threads (0: cores / workers - 1, at least 1).
DaemonConfig with_defaults(DaemonConfig config, int cores);

// The config a reload runs with: `parsed` (the file read again), but what the command line
// settled stays: the worker binary found beside boomsimd (when the file names none), --workers
// (`workers_option` > 0); then the defaults for `cores`.
DaemonConfig reloaded_config(DaemonConfig parsed, const DaemonConfig& running, int workers_option,
                             int cores);

}  // namespace boomsim::server::boomsimd
