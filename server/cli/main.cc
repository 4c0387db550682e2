// boomsim: the command-line entry point.
#include "server/base/drawing_memory.h"
#include "server/cli/cli.h"

int main(int argc, char** argv) {
  // Before anything else (and before any thread): a command that draws may start again here.
  boomsim::server::restart_for_drawing(argc, argv);
  return boomsim::server::run_cli(argc, argv);
}
