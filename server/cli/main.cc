// boomsim: the command-line entry point.
#include "server/cli/cli.h"

int main(int argc, char** argv) {
  return boomsim::server::run_cli(argc, argv);
}
