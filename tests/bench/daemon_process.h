// What the benchmarks that watch boomsimd share: starting it on a spool with a config, and a
// field of /proc/PID/status in KiB (VmRSS:, VmHWM:).
#pragma once

#include <sys/types.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace boomsim::bench {

inline long status_kib(pid_t pid, const char* field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field, 0) == 0) return std::atol(line.c_str() + std::strlen(field) + 1);
  }
  return 0;
}

// boomsimd on `spool` with `config`, its log discarded; the caller stops it by this pid.
inline pid_t start_daemon(const std::filesystem::path& spool, const std::filesystem::path& config) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stderr);
    execl(BOOMSIMD_BINARY, BOOMSIMD_BINARY, "--spool", spool.c_str(), "--config", config.c_str(),
          nullptr);
    _exit(127);
  }
  return pid;
}

}  // namespace boomsim::bench
