// The `boomsim` command line: run and validate (later submit, status, wait, cancel, fetch, ...).
#pragma once

namespace boomsim::server {

// Exit codes of every boomsim command.
enum ExitCode {
  kExitOk = 0,
  kExitOther = 1,
  kExitInvalidJob = 2,
  kExitSimulationFailed = 3,
  kExitChecksFailed = 4,
};

int run_cli(int argc, char** argv);

}  // namespace boomsim::server
