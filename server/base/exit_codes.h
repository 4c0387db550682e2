// Exit codes of every boomsim command, in one place, and the one map from what failed to its code
// (the CLI exits with it; a study variant's failure.json records it).
#pragma once

namespace boomsim::server {

enum ExitCode {
  kExitOk = 0,
  kExitOther = 1,
  kExitInvalidJob = 2,
  kExitSimulationFailed = 3,
  kExitChecksFailed = 4,
  // boomsim run: the run left its envelope (envelope.on_violation = "stop"), every output written
  // up to then; boomsim wait: the job's final state ENVELOPE
  kExitLeftEnvelope = 5,
  // boomsim wait: the job's final state
  kExitJobRejected = 6,
  kExitJobCancelled = 7,
  kExitJobTimeout = 8,
  kExitWaitTimedOut = 9,
  kExitJobFailed = 10,
};

// What made a run fail; the run pipeline and the study runner say this, never a number.
enum class FailureKind {
  other,              // a missing render module, an exception, an encoder's refusal
  output,             // the run's own files could not be written (a full disk): the machine's
  invalid_job,        // the job (or what a command asked of it) is refused
  simulation_failed,  // the solver failed or the loop diverged
};

constexpr int exit_code_of(FailureKind kind) {
  switch (kind) {
    case FailureKind::invalid_job:
      return kExitInvalidJob;
    case FailureKind::simulation_failed:
      return kExitSimulationFailed;
    case FailureKind::other:
    case FailureKind::output:
      break;
  }
  return kExitOther;
}

}  // namespace boomsim::server
