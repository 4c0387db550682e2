// boomsim: the command-line entry point.
#include "server/cli/cli.h"
#include "server/cli/huge_pages.h"

int main(int argc, char** argv) {
  // Before anything else (and before any thread): a command that draws may start again here.
  boomsim::server::restart_with_huge_pages(argc, argv);
  return boomsim::server::run_cli(argc, argv);
}
