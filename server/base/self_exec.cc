#include "server/base/self_exec.h"

#include <unistd.h>

#include <climits>

namespace boomsim::server {

void exec_self(char** argv) {
  char path[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
  if (n > 0) {
    path[n] = '\0';
    execv(path, argv);  // fails where the file was replaced or removed (" (deleted)")
  }
  execv("/proc/self/exe", argv);
}

}  // namespace boomsim::server
