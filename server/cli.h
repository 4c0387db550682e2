// The `boomsim` command line: run, validate, figures, check, report, and the spool client.
#pragma once

namespace boomsim::server {

// Exit codes of every boomsim command.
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

int run_cli(int argc, char** argv);

}  // namespace boomsim::server
