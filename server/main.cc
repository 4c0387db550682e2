// boomsim: the command-line entry point.
#include "render/offscreen_gl.h"
#include "server/cli.h"

int main(int argc, char** argv) {
  boomsim::render::default_llvmpipe_threads();
  return boomsim::server::run_cli(argc, argv);
}
