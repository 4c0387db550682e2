// Starting a boomsim binary from a test or a benchmark: in a folder, with its standard output and
// error in files (or /dev/null) and an entry added to its environment; and its end, as a shell
// reports it. The daemon's and Slurm's harnesses start their processes their own way (a session
// of their own, a prepared environment).
#pragma once

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace boomsim::testing {

struct ChildOptions {
  std::filesystem::path dir;                // where it runs ("": where we are)
  std::filesystem::path out = "/dev/null";  // its standard output (relative to dir)
  std::filesystem::path err = "/dev/null";  // its standard error (relative to dir)
  std::string env;                          // "NAME=value" to add ("": nothing)
};

// Starts `binary ARGS`; -1 when it cannot fork. The child exits 126 when it cannot enter `dir` or
// open its output files, 127 when the binary cannot be run.
inline pid_t start_child(const char* binary, std::vector<std::string> args,
                         const ChildOptions& options = {}) {
  std::vector<char*> argv{const_cast<char*>(binary)};
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);  // or the child's copy of the buffer is written twice
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!options.dir.empty() && chdir(options.dir.c_str()) != 0) _exit(126);
    if (!std::freopen(options.out.c_str(), "w", stdout) ||
        !std::freopen(options.err.c_str(), "w", stderr))
      _exit(126);
    if (!options.env.empty()) putenv(const_cast<char*>(options.env.c_str()));
    execv(binary, argv.data());
    _exit(127);
  }
  return pid;
}

// Waits for it: its exit code, 128 + the signal that ended it, or -1 when it cannot be waited
// for; its resource use in `usage` if asked.
inline int wait_child(pid_t pid, rusage* usage = nullptr) {
  int status = 0;
  rusage ignored{};
  if (pid < 0 || wait4(pid, &status, 0, usage ? usage : &ignored) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// What a finished command said: its exit (as wait_child gives it), standard output and error.
struct CommandResult {
  int exit_code;
  std::string out;
  std::string err;
};

// Runs `binary ARGS` in `dir` to its end, its output caught in two files there (removed after).
inline CommandResult run_command(const char* binary, const std::filesystem::path& dir,
                                 std::vector<std::string> args) {
  const std::filesystem::path out = dir / ".stdout", err = dir / ".stderr";
  const int code = wait_child(start_child(binary, std::move(args), {dir, out, err, {}}));
  auto text = [](const std::filesystem::path& p) {
    std::FILE* f = std::fopen(p.c_str(), "rb");
    std::string s;
    if (!f) return s;
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) s.append(buffer, n);
    std::fclose(f);
    return s;
  };
  CommandResult r{code, text(out), text(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace boomsim::testing
