// A variant in a child process (server/study/study_child.h).
#include "server/study/study_child.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "sim/enum_names.h"
#include "sim/guarded.h"

extern char** environ;

namespace boomsim::server {
namespace {

// All of `text` into `fd`; false when the pipe broke.
bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

std::string read_all(int fd) {
  std::string out;
  char buffer[4096];
  while (true) {
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return out;
    out.append(buffer, static_cast<std::size_t>(n));
  }
}

std::string answer_text(const std::optional<RunFailure>& failure) {
  return failure ? std::to_string(static_cast<int>(failure->kind)) + failure->message : "";
}

std::filesystem::path& variant_program() {
  static std::filesystem::path program;
  return program;
}

}  // namespace

bool write_variant_answer(const std::optional<RunFailure>& failure) {
  return write_all(kVariantAnswerFd, answer_text(failure));
}

void set_variant_program(std::filesystem::path program) {
  variant_program() = std::move(program);
}

std::optional<RunFailure> run_in_child(const std::function<std::optional<RunFailure>()>& work,
                                       const std::string& what, const VariantChild& child) {
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0)
    return RunFailure{FailureKind::other, std::string("pipe: ") + std::strerror(errno)};
  pid_t pid = -1;
  if (!variant_program().empty()) {
    std::string outputs;
    for (Output o : kEveryOutput) {
      if (child.extra.has(o)) outputs += std::string(outputs.empty() ? "" : ",") + to_string(o);
    }
    std::vector<std::string> words = {variant_program().string(), "__study-variant",
                                      child.dir.string(),         std::to_string(child.index),
                                      child.out.string(),         outputs};
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], kVariantAnswerFd);
    const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (error != 0) {
      close(pipe_fds[0]);
      close(pipe_fds[1]);
      return RunFailure{FailureKind::other,
                        "posix_spawn " + words[0] + ": " + std::strerror(error)};
    }
  } else {
    pid = fork();
    if (pid < 0) {
      const int error = errno;
      close(pipe_fds[0]);
      close(pipe_fds[1]);
      return RunFailure{FailureKind::other, std::string("fork: ") + std::strerror(error)};
    }
    if (pid == 0) {
      close(pipe_fds[0]);
      std::optional<RunFailure> failure;
      if (auto e = exception_from([&] { failure = work(); }))
        failure = RunFailure{FailureKind::other, "an exception: " + *e};
      _exit(write_all(pipe_fds[1], answer_text(failure)) ? 0 : 1);
    }
  }
  close(pipe_fds[1]);
  const std::string answer = read_all(pipe_fds[0]);
  close(pipe_fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = sigabbrev_np(sig);
    return RunFailure{FailureKind::simulation_failed,
                      "its process died of signal " + std::to_string(sig) + " (SIG" +
                          (name ? name : "?") + ") while " + what +
                          " ran; each variant with a plug-in runs in a process of its own, so "
                          "only this one is lost"};
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return RunFailure{FailureKind::other, "its process could not report its result"};
  if (answer.empty()) return std::nullopt;
  return RunFailure{static_cast<FailureKind>(answer[0] - '0'), answer.substr(1)};
}

}  // namespace boomsim::server
