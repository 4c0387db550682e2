// Exit codes of every boomsim command, in one place (the CLI, the run pipeline, the client).
#pragma once

namespace boomsim::server {

enum ExitCode {
  kExitOk = 0,
  kExitOther = 1,
  kExitInvalidJob = 2,
  kExitSimulationFailed = 3,
  kExitChecksFailed = 4,
  // boomsim wait: the job's final state
  kExitJobFailed = 5,
  kExitJobRejected = 6,
  kExitJobCancelled = 7,
  kExitJobTimeout = 8,
  kExitWaitTimedOut = 9,
};

}  // namespace boomsim::server
