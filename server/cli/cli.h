// The `boomsim` command line: run, validate, figures, check, report, and the spool client.
#pragma once

#include "server/base/exit_codes.h"

namespace boomsim::server {

int run_cli(int argc, char** argv);

}  // namespace boomsim::server
