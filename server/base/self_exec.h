// Starting this very program again in this process (execv): boomsimd does it to block its
// signals before any library's thread exists, the drawing commands to start with glibc's malloc
// tuned (drawing_memory.h).
#pragma once

namespace boomsim::server {

// Executes this program's binary with `argv`, by its own path (so that ps, top and the journal
// show its name, not "exe"), or by /proc/self/exe where that path is gone (the binary replaced
// while it ran). Returns only where both fail, errno set.
void exec_self(char** argv);

}  // namespace boomsim::server
