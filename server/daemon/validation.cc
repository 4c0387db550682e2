// boomsimd's validation: `boomsim validate` in a child for each job before it runs; its output,
// read by the loop, gives the job's name (it runs) or its problems (REJECTED).
#include "server/daemon/validation.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <sstream>
#include <system_error>

#include "server/base/atomic_file.h"
#include "server/base/number_format.h"
#include "server/base/text.h"
#include "server/daemon/daemon_internal.h"

namespace boomsim::server::boomsimd {

namespace fs = std::filesystem;

std::string printable_lines(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  std::string line;
  for (int n = 0; std::getline(in, line); ++n) {
    if (n == kMaxMessageLines) {
      out += "\n...";
      break;
    }
    if (!out.empty()) out += '\n';
    out += printable(line);
  }
  return out;
}

ChildSpec validator_spec(const DaemonConfig& config, const fs::path& folder, int output_fd) {
  const JobLimits& l = config.limits;
  ChildSpec spec;
  spec.argv = {config.worker.string(),
               "validate",
               "job.toml",
               "--print-name",
               "--max-duration",
               format_number(l.max_duration),
               "--max-pixels",
               std::to_string(l.max_pixels),
               "--max-fps",
               std::to_string(l.max_fps),
               "--max-frames",
               std::to_string(l.max_frames),
               "--max-steps",
               std::to_string(l.max_steps),
               "--plugin-dirs",
               plugin_dirs_argument(config)};
  if (config.strict) spec.argv.push_back("--strict");
  for (char** e = environ; *e; ++e) spec.env.emplace_back(*e);
  spec.folder = folder.string();
  spec.limits = worker_limits(config, config.validate_time);
  spec.output_fd = output_fd;
  return spec;
}

tl::expected<std::string, std::string> validation_result(const std::string& output, int wait_status,
                                                         bool timed_out, double validate_time) {
  std::string text = output;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  if (timed_out) {
    return tl::unexpected("validating job.toml took more than " + format_number(validate_time) +
                          " s (validate_time)");
  }
  if (WIFSIGNALED(wait_status)) {
    return tl::unexpected("job.toml could not be validated: the validator was killed by " +
                          signal_name(WTERMSIG(wait_status)));
  }
  const int code = WEXITSTATUS(wait_status);
  if (code == 0 && !text.empty() && text.find('\n') == std::string::npos) return text;
  // The problems, without the summary line that follows them.
  if (const auto last = text.rfind('\n');
      last != std::string::npos && text.compare(last + 1, 9, "boomsim: ") == 0) {
    text.erase(last);
  }
  if (text.empty()) text = "the validator exited with code " + std::to_string(code);
  return tl::unexpected(printable_lines(text));
}

tl::expected<void, std::string> start_validation(Daemon& d, const fs::path& folder,
                                                 const JobStatus& s) {
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) return tl::unexpected(errno_text("pipe"));
  const auto pid = start_child(validator_spec(d.config, folder, out[1]));
  close(out[1]);
  if (!pid) {
    close(out[0]);
    return tl::unexpected(pid.error());
  }
  fcntl(out[0], F_SETFL, O_NONBLOCK);
  Worker v;
  v.state = WorkerState::validating;
  v.pid = *pid;
  v.fd = out[0];
  v.status = s;
  v.folder = folder;
  v.kill_at = Clock::now() + seconds(d.config.validate_time);
  d.workers().add(std::move(v));
  return {};
}

void read_validation(Worker& v) {
  char buffer[4096];
  while (v.fd >= 0) {
    const ssize_t n = read(v.fd, buffer, sizeof buffer);
    if (n > 0) {
      if (v.buffer.size() < kMaxValidationOutput) {
        v.buffer.append(buffer, static_cast<std::size_t>(n));
      }
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      if (n == 0 || errno != EAGAIN) {  // the end, or an error: nothing more comes
        close(v.fd);
        v.fd = -1;
      }
      break;
    }
  }
}

void validated(Daemon& d, Worker& v, int wait_status) {
  JobStatus& s = v.status;
  const bool timed_out = v.state == WorkerState::validation_timed_out;
  if (!timed_out && WIFSIGNALED(wait_status)) {
    log(kWarning, "job %s: the validator was killed by %s", s.id.c_str(),
        signal_name(WTERMSIG(wait_status)).c_str());
  }
  auto name = validation_result(v.buffer, wait_status, timed_out, d.config.validate_time);
  if (!name) {
    d.finish(v.folder, s, JobState::rejected, name.error());
    return;
  }
  s.name = *name;
  if (d.finished.count(s.id) || d.stopping) return;  // cancelled meanwhile, or stopping
  std::error_code ec;
  if (fs::exists(d.spool.cancel_requests() / s.id)) {
    fs::remove(d.spool.cancel_requests() / s.id, ec);
    d.finish(v.folder, s, JobState::cancelled, "cancelled before it ran");
    return;
  }
  d.workers().spawn(v.folder, s);
}

}  // namespace boomsim::server::boomsimd
