// boomsimd's main (run_daemon: its command line and config) and what its parts share: the log,
// the process and file helpers, and the job records (events.log ahead of status.json).
#include "server/daemon/daemon.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

#include "server/base/atomic_file.h"
#include "server/base/command_line.h"
#include "server/base/text.h"
#include "server/daemon/config.h"
#include "server/daemon/daemon_internal.h"
#include "server/daemon/intake.h"
#include "server/daemon/loop.h"
#include "server/daemon/queue.h"
#include "server/daemon/workers.h"

namespace boomsim::server {

namespace fs = std::filesystem;

namespace boomsimd {

void log(Level level, const char* format, ...) {
  static const bool journal = std::getenv("JOURNAL_STREAM") != nullptr;
  static const char* names[] = {"", "", "", "error", "warning", "", "info", "debug"};
  char text[2048];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  if (journal) {
    std::fprintf(stderr, "<%d>%s\n", level, text);
  } else {
    std::fprintf(stderr, "boomsimd %s %s: %s\n", now_iso().c_str(), names[level], text);
  }
}

unsigned long long process_start(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!pid || !std::getline(in, text)) return 0;
  const auto close = text.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream rest(text.substr(close + 2));
  std::string field;
  for (int i = 3; i <= 22 && rest >> field; ++i) {
    if (i == 22) return std::stoull(field);
  }
  return 0;
}

std::string signal_name(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : std::to_string(sig);
}

std::string last_line(const fs::path& file) {
  const int fd = open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return "";
  struct stat st {};
  std::string tail;
  if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    const off_t size = st.st_size, from = std::max<off_t>(0, size - 65536);
    tail.resize(static_cast<std::size_t>(size - from));
    const ssize_t n = pread(fd, tail.data(), tail.size(), from);
    tail.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  }
  close(fd);
  std::istringstream in(tail);
  std::string line, last;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (const auto cr = line.rfind('\r'); cr != std::string::npos) line = line.substr(cr + 1);
    if (!line.empty()) last = line;
  }
  return printable(last);
}

bool own_folder(const fs::path& path) {
  struct stat st {};
  return lstat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && st.st_uid == geteuid();
}

void remove_partials(const fs::path& folder) {
  std::error_code ec;
  std::vector<fs::path> left;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.starts_with(".partial-") || name.starts_with("..partial-")) left.push_back(it->path());
  }
  // Best effort, so the job's state is still written; what could not be removed is said once.
  if (ec && ec != std::errc::no_such_file_or_directory) {
    log(kWarning, "cannot list %s for partial results: %s", printable(folder.string()).c_str(),
        ec.message().c_str());
  }
  for (const fs::path& p : left) {
    std::error_code removed;
    fs::remove_all(p, removed);
    if (removed) {
      log(kWarning, "cannot remove the partial results %s: %s; left as they are",
          printable(p.string()).c_str(), removed.message().c_str());
    }
  }
}

void mark_requeued(JobStatus& s, const std::string& why) {
  s.state = JobState::pending;
  s.requeues += 1;
  s.message = why + "; requeued";
  s.worker_pid = 0;
  s.worker_start = 0;
  s.stage.clear();
  s.progress = 0;
}

void mark_stopped(JobStatus& s) {
  s.state = JobState::pending;
  s.attempts = std::max(0, s.attempts - 1);
  s.message = kStoppedMessage;
  s.worker_pid = 0;
  s.worker_start = 0;
  // Its next worker starts from the beginning: no stage of the stopped one stays shown.
  s.stage.clear();
  s.progress = 0;
}

Daemon::Daemon(Spool served, DaemonConfig initial, std::string config_path, int workers_option)
    : spool(std::move(served)),
      config(std::move(initial)),
      intake_(std::make_unique<Intake>(*this)),
      queue_(std::make_unique<Queue>(*this)),
      workers_(std::make_unique<Workers>(*this)),
      loop_(std::make_unique<Loop>(*this, std::move(config_path), workers_option)) {}

Daemon::~Daemon() = default;

int Daemon::run() {
  return loop_->run();
}

void Daemon::save(const fs::path& folder, const JobStatus& s, bool durable) {
  if (auto w = write_status(folder, s, durable, config.access.state_mode()); !w)
    log(kError, "job %s: %s", s.id.c_str(), w.error().c_str());
}

void Daemon::event(const fs::path& folder, const std::string& id, const std::string& text,
                   bool durable) {
  if (auto e = append_event(folder, text, durable, config.access.state_mode()); !e)
    log(kError, "job %s: %s", id.c_str(), e.error().c_str());
}

void Daemon::finish(const fs::path& folder, JobStatus& s, JobState state,
                    const std::string& message) {
  s.state = state;
  s.message = message;
  s.finished = now_iso();
  s.stage.clear();  // a finished job is in no stage (the client shows its final state)
  s.worker_pid = 0;
  s.worker_start = 0;
  // The event log is written ahead of the status: whoever sees a state sees its event.
  event(folder, s.id,
        std::string("finish ") + to_string(state) + (message.empty() ? "" : ": " + message), true);
  save(folder, s, true);
  finished.insert(s.id);
  log(state == JobState::completed ? kInfo : kWarning, "job %s: %s%s%s", s.id.c_str(),
      to_string(state), message.empty() ? "" : ": ", message.c_str());
}

void Daemon::requeue(const fs::path& folder, JobStatus& s, const std::string& why) {
  mark_requeued(s, why);
  event(folder, s.id, "requeue: " + why, true);
  save(folder, s, true);
  queue().add(s.id, false);
  log(kWarning, "job %s: requeued: %s", s.id.c_str(), why.c_str());
}

void Daemon::requeue_or_fail(const fs::path& folder, JobStatus& s, const std::string& why) {
  if (s.attempts >= config.max_attempts) {
    finish(folder, s, JobState::failed,
           why + "; " + std::to_string(s.attempts) + " attempts, no more allowed");
    return;
  }
  requeue(folder, s, why);
}

bool Daemon::adoptable(const fs::path& folder) {
  if (own_folder(folder)) return true;
  const std::string id = folder.filename().string();
  if (foreign_.insert(id).second) {
    log(kError,
        "jobs/%s is not a job folder of this daemon's (a link, not a folder, or another "
        "user's): left alone",
        id.c_str());
  }
  return false;
}

}  // namespace boomsimd

namespace {

// The config of --config FILE (exit 2 when it cannot be read or parsed), then --workers, then the
// worker binary: the config's, or `boomsim` beside boomsimd.
std::optional<DaemonConfig> startup_config(const std::string& config_path, long workers) {
  DaemonConfig config;
  if (!config_path.empty()) {
    auto text = read_whole_file(config_path, /*follow_links=*/true, boomsimd::kMaxConfigBytes);
    if (!text) {
      std::fprintf(stderr, "boomsimd: the config: %s\n", text.error().c_str());
      return std::nullopt;
    }
    auto parsed = parse_daemon_config(*text, config_path);
    if (!parsed) {
      std::fprintf(stderr, "%s\n", parsed.error().c_str());
      return std::nullopt;
    }
    config = *parsed;
  }
  if (workers >= 0) config.workers = static_cast<int>(workers);
  if (config.worker.empty()) {
    char self[4096] = {};
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    config.worker = fs::path(n > 0 ? std::string(self, static_cast<std::size_t>(n)) : "boomsimd")
                        .parent_path() /
                    "boomsim";
  }
  if (access(config.worker.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "boomsimd: the worker %s is not an executable\n", config.worker.c_str());
    return std::nullopt;
  }
  return config;
}

}  // namespace

int run_daemon(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::printf(
        "usage: boomsimd --spool DIR [--workers N] [--config FILE]\n"
        "Runs the jobs queued in DIR (see `boomsim submit`), each as `boomsim run` in its own\n"
        "process. SIGTERM: stop after the running jobs (grace period); SIGHUP: reload FILE.\n");
    return 0;
  }
  CommandLine cl;
  long workers = -1;
  try {
    cl = parse_command_line(args, {"--spool", "--workers", "--config"});
    if (!cl.positional.empty()) throw UsageError{"unexpected argument " + cl.positional[0]};
    workers = integer_option(cl, "--workers", 0, 256).value_or(-1);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "boomsimd: %s (see --help)\n", e.message.c_str());
    return 1;
  }
  std::string spool = cl.get("--spool").value_or("");
  const std::string config_path = cl.get("--config").value_or("");
  if (spool.empty()) spool = default_spool().string();
  auto config = startup_config(config_path, workers);
  if (!config) return 2;
  boomsimd::Daemon daemon(Spool(spool), *config, config_path, static_cast<int>(workers));
  return daemon.run();
}

}  // namespace boomsim::server
