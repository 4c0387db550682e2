// boomsimd's event loop: signalfd (TERM, INT, HUP, CHLD), inotify on new/ and cancel/, the
// workers' progress pipes, and a periodic tick for rescans, deadlines and the watchdog.
#include "server/daemon/daemon.h"

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/inotify.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/signalfd.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <toml++/toml.h>

#include "server/base/command_line.h"
#include "server/job/job.h"
#include "server/job/validator.h"
#include "server/base/atomic_file.h"
#include "server/run/progress.h"
#include "server/daemon/owner_access.h"
#include "server/spool/spool.h"

namespace boomsim::server {

constexpr std::size_t kMaxConfigBytes = 1 << 20;  // a daemon config is a few lines
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// Log lines on stderr; under systemd (JOURNAL_STREAM set) with the <N> level prefix journald reads.
enum Level { kError = 3, kWarning = 4, kInfo = 6, kDebug = 7 };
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

// The start time of a process (field 22 of /proc/PID/stat), 0 if it does not exist: with the pid
// it names one process, even after the pid is reused.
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

// What a validator printed, at most kMaxMessageLines lines, each with control characters escaped.
constexpr std::size_t kMaxValidationOutput = 64 * 1024;
constexpr int kMaxMessageLines = 20;
std::string printable_lines(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  std::string line;
  for (int n = 0; std::getline(in, line); ++n) {
    if (n == kMaxMessageLines) {
      out += "\n...";
      break;
    }
    out += (out.empty() ? "" : "\n") + printable(line);
  }
  return out;
}

std::string signal_name(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : std::to_string(sig);
}

// The last non-empty line of a worker's log, read from its last 64 KiB without following a link
// (a worker.log linked to a secret must not put the secret into the status).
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

// Why recovery requeues a job whose worker was lost with the daemon.
constexpr const char* kDaemonStopped = "the daemon stopped while it ran";
// Why a stopping daemon (SIGTERM, no drain) puts a running job back, and what its status says.
constexpr const char* kDaemonStopping = "daemon stopping";
constexpr const char* kStoppedMessage = "the daemon stopped; it runs again at the next start";

// The transition the last line of a job's events.log names, if it names one: a final state
// ("TIME finish STATE[: why]") or a requeue ("TIME requeue: why", state pending).
struct LoggedTransition {
  JobState state;
  std::string message, time;
};
std::optional<LoggedTransition> logged_transition(const fs::path& folder) {
  const std::string line = last_line(folder / "events.log");
  const std::size_t space = line.find(' ');
  if (space == std::string::npos) return {};
  const std::string time = line.substr(0, space), event = line.substr(space + 1);
  if (event.starts_with("requeue: "))
    return LoggedTransition{JobState::pending, event.substr(9), time};
  if (!event.starts_with("finish ")) return {};
  const std::string rest = event.substr(7);
  const std::size_t colon = rest.find(": ");
  const auto state = enum_from_name<JobState>(rest.substr(0, colon));
  if (!state || !is_final(*state)) return {};
  return LoggedTransition{*state, colon == std::string::npos ? "" : rest.substr(colon + 2), time};
}

// Whether `path` is a folder of this daemon's (not a link, not another user's): the only kind
// of entry it works in.
bool own_folder(const fs::path& path) {
  struct stat st {};
  return lstat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && st.st_uid == geteuid();
}

// A child process as boomsimd starts them: the job folder as its working directory, resource
// limits, stdin from /dev/null, stdout (unless discarded) and stderr into `output_fd`, `fd3` as its
// descriptor 3 when set; its own process group, killed with the daemon. Everything is prepared
// before vfork: the child may only make system calls until exec (it shares our memory).
struct ChildSpec {
  std::vector<std::string> argv;
  std::vector<std::string> env;
  std::string folder;
  struct Limit {
    int resource;
    rlim_t soft, hard;
  };
  std::vector<Limit> limits;
  int output_fd = -1;
  bool discard_stdout = false;  // stdout to /dev/null, only stderr into output_fd
  int fd3 = -1;
  int umask = -1;  // the child's umask, when set
};

tl::expected<pid_t, std::string> start_child(ChildSpec spec) {
  std::vector<char*> argv, envp;
  for (std::string& a : spec.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (std::string& e : spec.env) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<rlimit> limits;
  for (const ChildSpec::Limit& l : spec.limits) limits.push_back({l.soft, l.hard});
  const pid_t parent = getpid();
  sigset_t none;
  sigemptyset(&none);
  const pid_t pid = vfork();
  if (pid < 0) return tl::unexpected(std::string("vfork: ") + std::strerror(errno));
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    for (std::size_t i = 0; i < limits.size(); ++i) {
      setrlimit(spec.limits[i].resource, &limits[i]);
    }
    if (spec.umask >= 0) umask(static_cast<mode_t>(spec.umask));
    if (chdir(spec.folder.c_str()) != 0) _exit(126);
    const int null_fd = open("/dev/null", O_RDWR | O_CLOEXEC);
    if (null_fd < 0) _exit(126);
    dup2(null_fd, STDIN_FILENO);
    dup2(spec.discard_stdout ? null_fd : spec.output_fd, STDOUT_FILENO);
    dup2(spec.output_fd, STDERR_FILENO);
    if (spec.fd3 >= 0) dup2(spec.fd3, 3);
    execve(argv[0], argv.data(), envp.data());
    static const char message[] = "boomsimd: cannot execute the worker\n";
    if (write(STDERR_FILENO, message, sizeof message - 1) < 0) _exit(127);
    _exit(127);
  }
  return pid;
}

struct Worker {
  pid_t pid = 0;
  int progress_fd = -1;
  std::string buffer;
  JobStatus status;
  fs::path folder, partial;
  Clock::time_point started;
  Clock::time_point kill_at = Clock::time_point::max();  // KILL after TERM, when set
  Clock::time_point last_status_write;
  bool cancel = false, timed_out = false, stopping = false;
};

// A job file being validated by a child (see Daemon::start_validation).
struct Validation {
  pid_t pid = 0;
  int fd = -1;  // the child's stdout and stderr
  std::string output;
  JobStatus status;
  fs::path folder;
  Clock::time_point deadline;
  bool timed_out = false;
};

class Daemon {
 public:
  Daemon(Spool spool, DaemonConfig config, std::string config_path, int workers_option)
      : spool_(std::move(spool)),
        config_(std::move(config)),
        config_path_(std::move(config_path)),
        workers_option_(workers_option) {}

  int run() {
    if (auto c = spool_.create(config_.access); !c) {
      log(kError, "%s", c.error().c_str());
      return 1;
    }
    for (const fs::path& p : {spool_.root(), spool_.tmp(), spool_.incoming(), spool_.jobs(),
                              spool_.cancel_requests(), spool_.bad()}) {
      if (!own_folder(p)) {
        struct stat st {};
        const bool exists = lstat(p.c_str(), &st) == 0;
        log(kError, "%s is %s: refusing to serve the spool", p.c_str(),
            !exists                ? "missing"
            : S_ISLNK(st.st_mode)  ? "a symbolic link"
            : !S_ISDIR(st.st_mode) ? "not a folder"
                                   : ("owned by uid " + std::to_string(st.st_uid) +
                                      ", not this daemon's (uid " + std::to_string(geteuid()) + ")")
                                         .c_str());
        return 1;
      }
    }
    if (config_.access.shared() && !config_.access.share_results && !supports_acls(spool_.jobs())) {
      log(kError,
          "%s: its file system has no ACLs, so results could not be shown to their owners "
          "alone: set share_results = true, or put the spool where ACLs work",
          spool_.jobs().c_str());
      return 1;
    }
    if (!lock()) return 1;
    if (lstat(spool_.root().c_str(), &root_) != 0) {
      log(kError, "cannot stat %s: %s", spool_.root().c_str(), std::strerror(errno));
      return 1;
    }
    apply_defaults();
    if (!setup_fds()) return 1;
    recover();
    log(kInfo, "serving spool %s with %d workers (pid %d)", spool_.root().c_str(), config_.workers,
        getpid());
    sd_notifyf(0, "READY=1\nSTATUS=idle, %d workers\nMAINPID=%d", config_.workers, getpid());
    uint64_t watchdog_usec = 0;
    const bool watchdog = sd_watchdog_enabled(0, &watchdog_usec) > 0;
    auto next_rescan = Clock::now();
    auto next_watchdog = Clock::now();
    Clock::time_point stop_deadline = Clock::time_point::max();

    while (true) {
      const auto now = Clock::now();
      if (now >= next_rescan) {
        if (auto gone = spool_gone()) {
          // Its jobs' folders and the lock are gone: a second daemon could start on a new spool
          // of the same name, so this one stops, with its workers.
          log(kError, "%s: stopping, and stopping %zu running workers", gone->c_str(),
              workers_.size());
          for (auto& [pid, w] : workers_) kill(-w.pid, SIGKILL);
          for (auto& [pid, v] : validations_) kill(-v.pid, SIGKILL);
          sd_notify(0, "STOPPING=1\nSTATUS=the spool is gone");
          return 1;
        }
      }
      if (!stopping_ && now >= next_rescan) {
        scan_cancel_requests();
        scan();
        claim_jobs();
        next_rescan = now + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(config_.rescan_interval));
      }
      if (watchdog && now >= next_watchdog) {
        sd_notify(0, "WATCHDOG=1");
        next_watchdog = now + std::chrono::microseconds(watchdog_usec / 2);
      }
      check_deadlines(now);
      if (stopping_) {
        if (workers_.empty() && validations_.empty()) break;
        if (now >= stop_deadline) {
          for (auto& [pid, w] : workers_) {
            if (!w.stopping) {
              w.stopping = true;
              kill(-w.pid, SIGTERM);
              w.kill_at = now + seconds(config_.cancel_grace);
              log(kInfo, "job %s: grace period over, stopping its worker", w.status.id.c_str());
            }
          }
        }
      }

      std::vector<pollfd> fds = {{signal_fd_, POLLIN, 0}, {inotify_fd_, POLLIN, 0}};
      std::vector<pid_t> order;
      for (auto& [pid, w] : workers_) {
        if (w.progress_fd >= 0) {
          fds.push_back({w.progress_fd, POLLIN, 0});
          order.push_back(pid);
        }
      }
      const std::size_t first_validation = fds.size();
      std::vector<pid_t> validating;
      for (auto& [pid, v] : validations_) {
        if (v.fd >= 0) {
          fds.push_back({v.fd, POLLIN, 0});
          validating.push_back(pid);
        }
      }
      const int ready = poll(fds.data(), fds.size(), 200);
      if (ready < 0 && errno != EINTR) {
        log(kError, "poll: %s", std::strerror(errno));
        break;
      }
      for (std::size_t i = 2; i < first_validation; ++i) {
        if (fds[i].revents) read_progress(workers_.at(order[i - 2]));
      }
      for (std::size_t i = first_validation; i < fds.size(); ++i) {
        if (fds[i].revents) read_validation(validations_.at(validating[i - first_validation]));
      }
      if (fds[1].revents & POLLIN) read_inotify();
      if (fds[0].revents & POLLIN) {
        signalfd_siginfo info{};
        while (read(signal_fd_, &info, sizeof info) == sizeof info) {
          switch (info.ssi_signo) {
            case SIGCHLD:
              reap();
              break;
            case SIGHUP:
              reload();
              break;
            case SIGTERM:
            case SIGINT:
              if (!stopping_) {
                stopping_ = true;
                stop_deadline = Clock::now() + seconds(config_.grace_period);
                log(kInfo, "stopping: no new jobs; %zu running get %.0f s to finish",
                    workers_.size(), config_.grace_period);
                sd_notify(0, "STOPPING=1\nSTATUS=stopping");
              }
              break;
          }
        }
      }
    }
    log(kInfo, "stopped");
    return 0;
  }

 private:
  static Clock::duration seconds(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }

  // Why the spool this daemon serves is no longer there (removed, replaced, its lock file
  // deleted or replaced), or nullopt while it is.
  std::optional<std::string> spool_gone() const {
    struct stat held {
    }, at_path{}, root{};
    if (fstat(lock_fd_, &held) != 0 || held.st_nlink == 0 ||
        lstat(spool_.lock_file().c_str(), &at_path) != 0 || at_path.st_ino != held.st_ino ||
        at_path.st_dev != held.st_dev) {
      return "the lock file " + spool_.lock_file().string() + " was removed or replaced";
    }
    if (lstat(spool_.root().c_str(), &root) != 0 || root.st_ino != root_.st_ino ||
        root.st_dev != root_.st_dev) {
      return "the spool " + spool_.root().string() + " was removed or replaced";
    }
    return std::nullopt;
  }

  bool lock() {
    lock_fd_ = open(spool_.lock_file().c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0600);
    if (lock_fd_ < 0) {
      log(kError, "cannot open %s: %s", spool_.lock_file().c_str(), std::strerror(errno));
      return false;
    }
    if (flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      char pid[32] = {};
      const ssize_t n = pread(lock_fd_, pid, sizeof pid - 1, 0);
      std::string holder = n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : "unknown";
      while (!holder.empty() && holder.back() == '\n') holder.pop_back();
      log(kError, "another boomsimd (pid %s) already serves the spool %s", holder.c_str(),
          spool_.root().c_str());
      return false;
    }
    const std::string pid = std::to_string(getpid()) + "\n";
    if (ftruncate(lock_fd_, 0) != 0 || pwrite(lock_fd_, pid.data(), pid.size(), 0) < 0) {
      log(kWarning, "cannot record the pid in %s", spool_.lock_file().c_str());
    }
    return true;
  }

  void apply_defaults() {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (config_.workers <= 0) config_.workers = std::max(1, cores / 2);
    if (config_.llvmpipe_threads <= 0) {
      // Each worker's video encoder needs a core of its share too.
      config_.llvmpipe_threads = std::max(1, cores / config_.workers - 1);
    }
  }

  bool setup_fds() {
    sigset_t set;
    sigemptyset(&set);
    for (int s : {SIGCHLD, SIGHUP, SIGTERM, SIGINT}) sigaddset(&set, s);
    sigprocmask(SIG_BLOCK, &set, nullptr);
    signal_fd_ = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
    inotify_fd_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (signal_fd_ < 0 || inotify_fd_ < 0) {
      log(kError, "cannot set up signalfd/inotify: %s", std::strerror(errno));
      return false;
    }
    new_watch_ =
        inotify_add_watch(inotify_fd_, spool_.incoming().c_str(), IN_MOVED_TO | IN_CLOSE_WRITE);
    cancel_watch_ = inotify_add_watch(inotify_fd_, spool_.cancel_requests().c_str(),
                                      IN_MOVED_TO | IN_CLOSE_WRITE | IN_CREATE);
    if (new_watch_ < 0 || cancel_watch_ < 0) {
      log(kWarning, "inotify watches failed (%s): relying on rescans", std::strerror(errno));
    }
    return true;
  }

  void reload() {
    if (config_path_.empty()) {
      log(kInfo, "SIGHUP: no --config file to reload");
      return;
    }
    // A missing or unreadable file keeps the running config: it must not read as an empty one
    // (which would reset every setting).
    auto text = read_whole_file(config_path_, /*follow_links=*/true, kMaxConfigBytes);
    if (!text) {
      log(kError, "SIGHUP: keeping the running config: %s", text.error().c_str());
      return;
    }
    auto parsed = parse_daemon_config(*text, config_path_);
    if (!parsed) {
      log(kError, "SIGHUP: keeping the running config: %s", parsed.error().c_str());
      return;
    }
    // What the command line settled stays: the worker binary found beside boomsimd, --workers.
    if (parsed->worker.empty()) parsed->worker = config_.worker;
    if (workers_option_ > 0) parsed->workers = workers_option_;
    config_ = *parsed;
    apply_defaults();
    log(kInfo, "SIGHUP: config reloaded from %s (%d workers)", config_path_.c_str(),
        config_.workers);
  }

  // Final states and requeues are written durably (fsync); the rest (claims, starts, progress)
  // is atomic but not synced: after a crash, recovery rebuilds what such a write said.
  void save(const fs::path& folder, const JobStatus& s, bool durable = false) {
    if (auto w = write_status(folder, s, durable, config_.access.state_mode()); !w)
      log(kError, "job %s: %s", s.id.c_str(), w.error().c_str());
  }
  void event(const fs::path& folder, const std::string& id, const std::string& text,
             bool durable = false) {
    if (auto e = append_event(folder, text, durable, config_.access.state_mode()); !e)
      log(kError, "job %s: %s", id.c_str(), e.error().c_str());
  }

  void finish(const fs::path& folder, JobStatus& s, JobState state, const std::string& message) {
    s.state = state;
    s.message = message;
    s.finished = now_iso();
    s.worker_pid = 0;
    s.worker_start = 0;
    // The event log is written ahead of the status: whoever sees a state sees its event.
    event(folder, s.id,
          std::string("finish ") + to_string(state) + (message.empty() ? "" : ": " + message),
          true);
    save(folder, s, true);
    finished_.insert(s.id);
    log(state == JobState::completed ? kInfo : kWarning, "job %s: %s%s%s", s.id.c_str(),
        to_string(state), message.empty() ? "" : ": ", message.c_str());
  }

  // A job folder this daemon may work in: its own, a real folder. Anything else in jobs/ (a link,
  // a file, a folder of another user's) is logged once and left alone, never adopted.
  bool adoptable(const fs::path& folder) {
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

  // What a worker leaves in its job folder when it does not finish: .partial-N (its --out), and
  // the run's building folder and lock beside it (..partial-N.boomsim-*).
  static void remove_partials(const fs::path& folder) {
    std::error_code ec;
    std::vector<fs::path> left;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
      const std::string name = e.path().filename().string();
      if (name.starts_with(".partial-") || name.starts_with("..partial-")) left.push_back(e.path());
    }
    for (const fs::path& p : left) fs::remove_all(p, ec);
  }

  // After a crash: every job folder is put back in order; workers of a previous daemon that
  // still run are killed first, so nothing runs twice.
  void recover() {
    std::error_code ec;
    std::vector<fs::path> folders;
    for (const auto& e : fs::directory_iterator(spool_.jobs(), ec)) folders.push_back(e.path());
    std::sort(folders.begin(), folders.end());
    for (const fs::path& folder : folders) {
      const std::string id = folder.filename().string();
      if (!valid_job_id(id) || !adoptable(folder)) continue;
      auto s = spool_.status(id);
      if (!fs::exists(folder / "job.toml")) {
        if (!fs::exists(spool_.incoming() / (id + ".toml"))) fs::remove_all(folder, ec);
        continue;  // claimed half-way: the rescan finishes the claim
      }
      if (!s || !fs::exists(folder / "status.json")) continue;  // never started: the scan queues it
      if (s->state == JobState::unreadable) continue;           // the rescan logs it and leaves it
      if (s->state != JobState::running && s->state != JobState::completing) continue;
      if (s->worker_pid && process_start(s->worker_pid) == s->worker_start && s->worker_start) {
        log(kWarning, "job %s: worker %ld of a previous daemon still runs: killing it", id.c_str(),
            s->worker_pid);
        kill(-static_cast<pid_t>(s->worker_pid), SIGKILL);
        kill(static_cast<pid_t>(s->worker_pid), SIGKILL);
        for (int i = 0; i < 500 && process_start(s->worker_pid) == s->worker_start; ++i) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
      }
      // Killed between logging a final state or a requeue and recording it (the log is written
      // ahead): what the log says stands, and is not logged twice.
      if (const auto logged = logged_transition(folder)) {
        remove_partials(folder);
        if (logged->state == JobState::pending && logged->message == kDaemonStopping) {
          mark_stopped(*s);
          queue_.emplace(id, false);
        } else if (logged->state == JobState::pending) {
          mark_requeued(*s, logged->message);
          if (logged->message.starts_with(kDaemonStopped)) {  // as recovery's own requeue counts
            s->attempts = std::max(0, s->attempts - 1);
            s->lost += 1;
          }
          queue_.emplace(id, false);
        } else {
          s->state = logged->state;
          s->message = logged->message;
          s->finished = logged->time;
          s->worker_pid = 0;
          s->worker_start = 0;
          finished_.insert(id);
        }
        save(folder, *s, true);
        continue;
      }
      if (is_plain_file(folder / "results" / "manifest.json")) {
        remove_partials(folder);
        finish(folder, *s, JobState::completed, "");
        continue;
      }
      remove_partials(folder);
      // The daemon's death is not the job's failure: the attempt does not count, but the losses
      // are capped, so that a job that kills the daemon cannot loop for ever.
      s->attempts = std::max(0, s->attempts - 1);
      s->lost += 1;
      const std::string why = std::string(kDaemonStopped) + " (worker lost " +
                              std::to_string(s->lost) + (s->lost == 1 ? " time)" : " times)");
      if (s->lost > config_.max_lost) {
        finish(folder, *s, JobState::failed,
               why + "; more than max_lost = " + std::to_string(config_.max_lost));
      } else {
        requeue(folder, *s, why);
      }
    }
  }

  void requeue_or_fail(const fs::path& folder, JobStatus& s, const std::string& why) {
    if (s.attempts >= config_.max_attempts) {
      finish(folder, s, JobState::failed,
             why + "; " + std::to_string(s.attempts) + " attempts, no more allowed");
      return;
    }
    requeue(folder, s, why);
  }

  // What a requeue records in a status (requeue() writes it; recovery restores it from the log).
  static void mark_requeued(JobStatus& s, const std::string& why) {
    s.state = JobState::pending;
    s.requeues += 1;
    s.message = why + "; requeued";
    s.worker_pid = 0;
    s.worker_start = 0;
    s.stage.clear();
    s.progress = 0;
  }

  // What a stopping daemon records for a job it stopped: pending, that attempt not counted.
  static void mark_stopped(JobStatus& s) {
    s.state = JobState::pending;
    s.attempts = std::max(0, s.attempts - 1);
    s.message = kStoppedMessage;
    s.worker_pid = 0;
    s.worker_start = 0;
  }

  void requeue(const fs::path& folder, JobStatus& s, const std::string& why) {
    mark_requeued(s, why);
    event(folder, s.id, "requeue: " + why, true);
    save(folder, s, true);
    queue_.emplace(s.id, false);
    log(kWarning, "job %s: requeued: %s", s.id.c_str(), why.c_str());
  }

  void read_inotify() {
    alignas(inotify_event) char buffer[8192];
    bool overflow = false;
    while (true) {
      const ssize_t n = read(inotify_fd_, buffer, sizeof buffer);
      if (n <= 0) break;
      for (char* p = buffer; p < buffer + n;) {
        const auto* e = reinterpret_cast<const inotify_event*>(p);
        if (e->mask & IN_Q_OVERFLOW) overflow = true;
        // Only a rename into new/ says a file is complete; one closed after writing in place
        // may be written again, so it waits to settle like anything a rescan finds.
        if (e->len && e->wd == new_watch_) examine(e->name, (e->mask & IN_MOVED_TO) != 0);
        p += sizeof(inotify_event) + e->len;
      }
    }
    if (overflow) log(kWarning, "inotify queue overflowed: rescanning");
    if (overflow) scan();
    if (!stopping_) {
      scan_cancel_requests();
      claim_jobs();
    }
  }

  // Worker slots in use: workers, and validators (each job's validation takes its slot).
  int running() const { return static_cast<int>(workers_.size() + validations_.size()); }

  // Moves a non-job entry of new/ aside, so that it is neither run nor seen again.
  void quarantine(const std::string& name, const std::string& why) {
    const fs::path to = spool_.bad() / (name + "." + std::to_string(++quarantined_));
    if (std::rename((spool_.incoming() / name).c_str(), to.c_str()) != 0) {
      std::error_code ec;
      fs::remove(spool_.incoming() / name, ec);
    }
    log(kWarning, "new/%s is not a job (%s): moved to %s", name.c_str(), why.c_str(), to.c_str());
  }

  // An entry of new/: queued if it is a job file that is complete, moved aside if it is not a
  // job. `announced`: inotify saw it renamed in (the maildir hand-over).
  void examine(const std::string& name, bool announced) {
    const fs::path path = spool_.incoming() / name;
    const std::string id = name.ends_with(".toml") ? name.substr(0, name.size() - 5) : "";
    struct stat st {};
    if (lstat(path.c_str(), &st) != 0) return;
    if (!valid_job_id(id)) {
      quarantine(name, "its name is not ID.toml");
      return;
    }
    if (!S_ISREG(st.st_mode)) {
      quarantine(name, S_ISLNK(st.st_mode) ? "a symbolic link" : "not a regular file");
      return;
    }
    if (static_cast<std::size_t>(st.st_size) > kMaxJobFileBytes) {
      quarantine(name, std::to_string(st.st_size) + " bytes, more than " +
                           std::to_string(kMaxJobFileBytes));
      return;
    }
    // A file written in place (not renamed in) must have settled: it may still be written.
    const double age = static_cast<double>(time(nullptr) - st.st_mtime);
    if (!announced && age < config_.settle_time) return;
    queue_.emplace(id, true);
  }

  // The full scan (at start, periodically, after an inotify overflow): new/, and jobs/ for jobs
  // put back to PENDING. Jobs known to be finished are not read again.
  void scan() {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(spool_.incoming(), ec)) {
      examine(e.path().filename().string(), false);
    }
    for (const auto& e : fs::directory_iterator(spool_.jobs(), ec)) {
      const std::string id = e.path().filename().string();
      if (!valid_job_id(id) || finished_.count(id) || active_.count(id) || queue_.count(id) ||
          !adoptable(e.path())) {
        continue;
      }
      // Claimed but never started (a crash between the claim and the first status write): it
      // is queued again, or it would stay PENDING for ever.
      if (!fs::exists(e.path() / "status.json")) {
        if (fs::exists(e.path() / "job.toml") && !fs::exists(spool_.incoming() / (id + ".toml"))) {
          log(kInfo, "job %s: claimed but never started: queued", id.c_str());
          queue_.emplace(id, false);
        }
        continue;
      }
      auto s = spool_.status(id);
      if (!s) continue;
      if (s->state == JobState::unreadable) {
        // Left as it is, for a person to look at; logged once, not rescanned.
        log(kError, "job %s: %s; the job is left as it is", id.c_str(), s->message.c_str());
        finished_.insert(id);
      } else if (is_final(s->state)) {
        finished_.insert(id);
      } else if (s->state == JobState::pending && fs::exists(e.path() / "job.toml")) {
        queue_.emplace(id, false);
      }
    }
  }

  // Starts queued jobs, oldest id first, while workers are free.
  void claim_jobs() {
    while (!stopping_ && running() < config_.workers && !queue_.empty()) {
      const auto [id, from_new] = *queue_.begin();
      queue_.erase(queue_.begin());
      start(id, from_new);
    }
  }

  // job.toml, checked without following links: a regular file of bounded size.
  static bool is_bounded_regular_file(const fs::path& file) {
    struct stat st {};
    return lstat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
           static_cast<std::size_t>(st.st_size) <= kMaxJobFileBytes;
  }

  // Claims new/ID.toml: renamed into jobs/ID/job.toml (atomic: one winner, never half a file).
  // Its owner is the uid of the file renamed. In a shared spool the file is the submitter's, who
  // could change it after it was validated: its bytes are copied into a file of the daemon's,
  // after a durable first status that records the owner. nullopt when there is nothing (left) to
  // claim.
  std::optional<JobStatus> claim(const std::string& id) {
    const fs::path folder = spool_.job_folder(id), source = spool_.incoming() / (id + ".toml");
    const fs::path job_file = folder / "job.toml";
    if (mkdir(folder.c_str(), 0700) != 0 && errno != EEXIST) {
      log(kError, "job %s: cannot create %s: %s", id.c_str(), folder.c_str(), std::strerror(errno));
      return std::nullopt;
    }
    if (!adoptable(folder)) return std::nullopt;
    // A shared spool's job folder: the group may read its status and events (2750; set-group-id,
    // so that what is made in it belongs to the spool's group).
    if (config_.access.shared() && chmod(folder.c_str(), 02750) != 0) {
      log(kError, "job %s: cannot set the mode of %s: %s", id.c_str(), folder.c_str(),
          std::strerror(errno));
    }
    if (renameat2(AT_FDCWD, source.c_str(), AT_FDCWD, job_file.c_str(), RENAME_NOREPLACE) != 0) {
      if (errno != ENOENT) {  // gone: claimed as cancelled, or taken out of new/ by hand
        log(kError, "job %s: cannot claim: %s", id.c_str(), std::strerror(errno));
      }
      return std::nullopt;
    }
    struct stat st {};
    lstat(job_file.c_str(), &st);
    JobStatus s;
    s.id = id;
    s.submitted = submitted_time(id);
    s.owner = st.st_uid;
    if (S_ISREG(st.st_mode) && st.st_uid != geteuid()) {
      if (auto w = write_status(folder, s, true, config_.access.state_mode()); !w) {
        log(kError, "job %s: %s", id.c_str(), w.error().c_str());
      }
      auto text = read_whole_file(job_file, /*follow_links=*/false, kMaxJobFileBytes);
      if (text) {
        if (auto w = write_file_atomically(job_file, *text, Durability::data,
                                           config_.access.state_mode());
            !w) {
          log(kError, "job %s: %s", id.c_str(), w.error().c_str());
        }
      }  // else left for start() to reject as not a readable regular file
    }
    event(folder, id,
          "submit (submitted " + s.submitted + " by uid " + std::to_string(s.owner) + ")");
    return s;
  }

  // A cancel request is honoured from the job's owner, root or the daemon's own user; the owner
  // is the uid that wrote the request's file in cancel/.
  static bool may_cancel(const fs::path& request, long owner, uid_t& asked_by) {
    struct stat st {};
    if (lstat(request.c_str(), &st) != 0) return false;
    asked_by = st.st_uid;
    return st.st_uid == 0 || st.st_uid == geteuid() ||
           (owner >= 0 && static_cast<long>(st.st_uid) == owner);
  }

  void start(const std::string& id, bool from_new) {
    const fs::path folder = spool_.job_folder(id);
    std::error_code ec;
    JobStatus s;
    if (from_new) {
      auto claimed = claim(id);
      if (!claimed) return;
      s = *claimed;
    } else {
      if (!adoptable(folder)) return;
      auto known = spool_.status(id);
      if (!known || known->state != JobState::pending) return;  // cancelled meanwhile
      s = *known;
      // Claimed before a crash that lost the first status: the owner is job.toml's.
      struct stat st {};
      if (s.owner < 0 && lstat((folder / "job.toml").c_str(), &st) == 0) s.owner = st.st_uid;
    }
    if (!is_bounded_regular_file(folder / "job.toml")) {
      finish(folder, s, JobState::rejected, "job.toml is not a readable regular file");
      return;
    }
    // Never parsed here: a child validates it, and the job goes on when that child ends
    // (validated()). Meanwhile the loop serves everything else; the child holds a worker slot.
    if (auto started = start_validation(folder, s); !started) {
      finish(folder, s, JobState::rejected, "job.toml could not be validated: " + started.error());
    }
  }

  // The validator's outcome: the job is REJECTED, or it runs (unless it was cancelled, or the
  // daemon began to stop, meanwhile: then it stays PENDING for the next start).
  void validated(Validation& v, int status) {
    JobStatus& s = v.status;
    auto name = validation_result(v, status);
    if (!name) {
      finish(v.folder, s, JobState::rejected, name.error());
      return;
    }
    s.name = *name;
    if (finished_.count(s.id) || stopping_) return;  // cancelled meanwhile, or stopping
    std::error_code ec;
    if (fs::exists(spool_.cancel_requests() / s.id)) {
      fs::remove(spool_.cancel_requests() / s.id, ec);
      finish(v.folder, s, JobState::cancelled, "cancelled before it ran");
      return;
    }
    spawn(v.folder, s);
  }

  // A worker's limits: CPU seconds (the hard limit a little above, so that the worker is stopped
  // by SIGXCPU, which names the limit, not by SIGKILL), memory (RLIMIT_DATA; 0: none), the
  // largest file (SIGXFSZ beyond it), no core.
  std::vector<ChildSpec::Limit> worker_limits(double cpu_seconds) const {
    const auto mib = [](double v) { return static_cast<rlim_t>(v * 1048576); };
    const auto cpu = static_cast<rlim_t>(std::ceil(cpu_seconds));
    std::vector<ChildSpec::Limit> limits = {
        {RLIMIT_CPU, cpu, cpu + 5},
        {RLIMIT_FSIZE, mib(config_.output_mib), mib(config_.output_mib)},
        {RLIMIT_CORE, 0, 0}};
    if (config_.memory_mib > 0) {
      limits.push_back({RLIMIT_DATA, mib(config_.memory_mib), mib(config_.memory_mib)});
    }
    return limits;
  }

  // The job file validated in a child process (`boomsim validate` with this server's limits), so
  // that a parser bug costs one job, never the daemon. Its output is read by the loop; it must
  // end within validate_time, or it is killed (check_deadlines) and the job rejected.
  tl::expected<void, std::string> start_validation(const fs::path& folder, const JobStatus& s) {
    int out[2];
    if (pipe2(out, O_CLOEXEC) != 0) return tl::unexpected(errno_text("pipe"));
    const JobLimits& l = config_.limits;
    ChildSpec spec;
    spec.argv = {config_.worker.string(),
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
                 std::to_string(l.max_steps)};
    for (char** e = environ; *e; ++e) spec.env.emplace_back(*e);
    spec.folder = folder.string();
    spec.limits = worker_limits(config_.validate_time);
    spec.output_fd = out[1];
    const auto pid = start_child(std::move(spec));
    close(out[1]);
    if (!pid) {
      close(out[0]);
      return tl::unexpected(pid.error());
    }
    fcntl(out[0], F_SETFL, O_NONBLOCK);
    Validation v;
    v.pid = *pid;
    v.fd = out[0];
    v.status = s;
    v.folder = folder;
    v.deadline = Clock::now() + seconds(config_.validate_time);
    active_.insert(s.id);
    validations_[*pid] = std::move(v);
    return {};
  }

  // Reads what a validator has written so far (at most kMaxValidationOutput is kept).
  static void read_validation(Validation& v) {
    char buffer[4096];
    while (v.fd >= 0) {
      const ssize_t n = read(v.fd, buffer, sizeof buffer);
      if (n > 0) {
        if (v.output.size() < kMaxValidationOutput) {
          v.output.append(buffer, static_cast<std::size_t>(n));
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

  // The job's name, or why it is rejected, from how its validator ended.
  tl::expected<std::string, std::string> validation_result(Validation& v, int status) const {
    std::string text = v.output;
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    if (v.timed_out) {
      return tl::unexpected("validating job.toml took more than " +
                            format_number(config_.validate_time) + " s (validate_time)");
    }
    if (WIFSIGNALED(status)) {
      log(kWarning, "job %s: the validator was killed by %s", v.status.id.c_str(),
          signal_name(WTERMSIG(status)).c_str());
      return tl::unexpected("job.toml could not be validated: the validator was killed by " +
                            signal_name(WTERMSIG(status)));
    }
    const int code = WEXITSTATUS(status);
    if (code == 0 && !text.empty() && text.find('\n') == std::string::npos) return text;
    // The problems, without the summary line that follows them.
    if (const auto last = text.rfind('\n');
        last != std::string::npos && text.compare(last + 1, 9, "boomsim: ") == 0) {
      text.erase(last);
    }
    if (text.empty()) text = "the validator exited with code " + std::to_string(code);
    return tl::unexpected(printable_lines(text));
  }

  void spawn(const fs::path& folder, JobStatus s) {
    int pipe_fds[2];
    if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
      log(kError, "job %s: pipe: %s", s.id.c_str(), std::strerror(errno));
      return;
    }
    s.attempts += 1;
    const std::string partial = ".partial-" + std::to_string(s.attempts);
    fs::remove_all(folder / partial);
    ChildSpec spec;
    spec.argv = {config_.worker.string(), "run", "job.toml", "--out", partial};
    spec.env = {std::string(kProgressFdVariable) + "=3",
                "LP_NUM_THREADS=" + std::to_string(config_.llvmpipe_threads)};
    for (char** e = environ; *e; ++e) {
      const std::string_view word(*e);
      if (!word.starts_with(std::string(kProgressFdVariable) + "=") &&
          !word.starts_with("LP_NUM_THREADS=")) {
        spec.env.emplace_back(*e);
      }
    }
    spec.folder = folder.string();
    spec.limits = worker_limits(config_.cpu_time);
    spec.fd3 = pipe_fds[1];
    // The worker's stdout is the results folder's path, which the daemon knows: not for the log.
    spec.discard_stdout = true;
    // worker.log is opened here, without following a link; in a shared spool it is readable by
    // the job's owner, and what the worker writes is nobody else's until it is published.
    const fs::path log_path = folder / "worker.log";
    spec.output_fd =
        open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (spec.output_fd < 0) {
      const std::string why = errno_text("cannot open worker.log");
      close(pipe_fds[0]);
      close(pipe_fds[1]);
      finish(folder, s, JobState::failed, why);
      return;
    }
    const SpoolAccess& access = config_.access;
    if (access.shared()) {
      spec.umask = access.share_results ? 027 : 077;
      if (auto given = grant_owner_read(log_path, s.owner, access.share_results); !given) {
        log(kError, "job %s: %s", s.id.c_str(), given.error().c_str());
      }
    }
    const int log_fd = spec.output_fd;
    const auto started = start_child(std::move(spec));
    close(log_fd);
    if (!started) {
      log(kError, "job %s: %s", s.id.c_str(), started.error().c_str());
      close(pipe_fds[0]);
      close(pipe_fds[1]);
      return;
    }
    const pid_t pid = *started;
    close(pipe_fds[1]);
    fcntl(pipe_fds[0], F_SETFL, O_NONBLOCK);
    s.state = JobState::running;
    s.started = now_iso();
    s.finished.clear();
    s.worker_pid = pid;
    s.worker_start = process_start(pid);
    s.stage = "start";
    s.progress = 0;
    s.exit_code.reset();
    s.signal.reset();
    s.message.clear();
    event(folder, s.id,
          "start attempt " + std::to_string(s.attempts) + ", worker pid " + std::to_string(pid));
    save(folder, s);
    log(kInfo, "job %s (%s): started, attempt %d, worker pid %d", s.id.c_str(), s.name.c_str(),
        s.attempts, pid);
    Worker w;
    w.pid = pid;
    w.progress_fd = pipe_fds[0];
    w.status = s;
    w.folder = folder;
    w.partial = folder / partial;
    w.started = Clock::now();
    w.last_status_write = w.started;
    active_.insert(s.id);
    workers_[pid] = std::move(w);
    sd_notifyf(0, "STATUS=%d running", running());
  }

  void read_progress(Worker& w) {
    char buffer[4096];
    while (true) {
      const ssize_t n = read(w.progress_fd, buffer, sizeof buffer);
      if (n > 0) {
        w.buffer.append(buffer, static_cast<std::size_t>(n));
        continue;
      }
      if (n == 0) {
        close(w.progress_fd);
        w.progress_fd = -1;
      }
      break;
    }
    bool changed = false;
    for (std::size_t nl; (nl = w.buffer.find('\n')) != std::string::npos;) {
      const std::optional<ProgressUpdate> update =
          parse_progress_line(std::string_view(w.buffer).substr(0, nl));
      w.buffer.erase(0, nl + 1);
      if (update) {
        changed |= update->stage != w.status.stage ||
                   update->fraction - w.status.progress >= 0.01 || update->fraction >= 1;
        w.status.stage = update->stage;
        w.status.progress = update->fraction;
      }
    }
    if (w.buffer.size() > 4096) w.buffer.clear();  // no line is that long: not the protocol
    const auto now = Clock::now();
    if (changed && now - w.last_status_write > std::chrono::milliseconds(100)) {
      save(w.folder, w.status);
      w.last_status_write = now;
    }
  }

  void scan_cancel_requests() {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(spool_.cancel_requests(), ec)) {
      const std::string id = e.path().filename().string();
      if (!valid_job_id(id)) {
        fs::remove(e.path(), ec);
        continue;
      }
      auto running_worker = std::find_if(workers_.begin(), workers_.end(),
                                         [&](const auto& p) { return p.second.status.id == id; });
      const fs::path folder = spool_.job_folder(id);
      auto s = spool_.status(id);
      long owner = -1;
      struct stat queued {};
      if (running_worker != workers_.end()) {
        owner = running_worker->second.status.owner;
      } else if (lstat((spool_.incoming() / (id + ".toml")).c_str(), &queued) == 0) {
        owner = queued.st_uid;
      } else if (s) {
        owner = s->owner;
      }
      if (uid_t asked_by = 0; !may_cancel(e.path(), owner, asked_by)) {
        log(kWarning, "job %s: cancel refused: asked by uid %u, not the job's owner (uid %ld)",
            id.c_str(), static_cast<unsigned>(asked_by), owner);
        if (s && own_folder(folder)) {
          event(folder, id,
                "cancel refused: asked by uid " + std::to_string(asked_by) + ", not the owner");
        }
        fs::remove(e.path(), ec);
        continue;
      }
      if (running_worker != workers_.end()) {
        Worker& w = running_worker->second;
        if (!w.cancel) {
          w.cancel = true;
          kill(-w.pid, SIGTERM);
          w.kill_at = Clock::now() + seconds(config_.cancel_grace);
          log(kInfo, "job %s: cancel: TERM sent to worker %d", id.c_str(), w.pid);
        }
        fs::remove(e.path(), ec);
        continue;
      }
      if (!s) {
        fs::remove(e.path(), ec);  // no such job
        continue;
      }
      if (is_final(s->state)) {
        fs::remove(e.path(), ec);
        continue;
      }
      if (fs::exists(spool_.incoming() / (id + ".toml"))) {
        // Claimed only to record the cancellation.
        if (auto claimed = claim(id)) s = claimed;
      }
      if (is_plain_file(folder / "job.toml") && own_folder(folder)) {
        finish(folder, *s, JobState::cancelled, "cancelled before it ran");
        fs::remove(e.path(), ec);
      }
    }
  }

  void check_deadlines(Clock::time_point now) {
    for (auto& [pid, v] : validations_) {
      if (!v.timed_out && now >= v.deadline) {
        v.timed_out = true;
        kill(-v.pid, SIGKILL);
      }
    }
    for (auto& [pid, w] : workers_) {
      if (!w.timed_out && !w.cancel && !w.stopping &&
          now - w.started > seconds(config_.wall_time)) {
        w.timed_out = true;
        kill(-w.pid, SIGTERM);
        w.kill_at = now + seconds(config_.cancel_grace);
        log(kWarning, "job %s: wall time of %.0f s reached: stopping it", w.status.id.c_str(),
            config_.wall_time);
      }
      if (now >= w.kill_at) {
        kill(-w.pid, SIGKILL);
        w.kill_at = Clock::time_point::max();
      }
    }
  }

  void reap() {
    int status = 0;
    pid_t pid;
    while ((pid = waitpid(-1, &status, WNOHANG)) > 0) {
      if (auto v = validations_.find(pid); v != validations_.end()) {
        Validation done = std::move(v->second);
        validations_.erase(v);
        read_validation(done);
        if (done.fd >= 0) close(done.fd);
        active_.erase(done.status.id);
        kill(-pid, SIGKILL);  // anything it left in its group
        validated(done, status);
        continue;
      }
      auto it = workers_.find(pid);
      if (it == workers_.end()) continue;
      Worker w = std::move(it->second);
      workers_.erase(it);
      active_.erase(w.status.id);
      if (w.progress_fd >= 0) {
        read_progress(w);
        if (w.progress_fd >= 0) close(w.progress_fd);
      }
      kill(-pid, SIGKILL);  // anything the worker left in its group
      settle(w, status);
      sd_notifyf(0, "STATUS=%d running", running());
    }
    if (!stopping_) claim_jobs();
  }

  // The outcome of a worker that exited.
  void settle(Worker& w, int status) {
    JobStatus& s = w.status;
    std::error_code ec;
    const bool exited = WIFEXITED(status);
    const int code = exited ? WEXITSTATUS(status) : -1;
    const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    if (exited) s.exit_code = code;
    if (sig) s.signal = sig;
    if (w.cancel) {
      remove_partials(w.folder);
      finish(w.folder, s, JobState::cancelled, "cancelled while running");
      return;
    }
    if (w.timed_out) {
      remove_partials(w.folder);
      finish(w.folder, s, JobState::timeout,
             "wall time limit of " + std::to_string(static_cast<long>(config_.wall_time)) + " s");
      return;
    }
    if (w.stopping) {
      remove_partials(w.folder);
      mark_stopped(s);  // the daemon stopped it: that attempt does not count
      event(w.folder, s.id, std::string("requeue: ") + kDaemonStopping, true);
      save(w.folder, s, true);
      return;
    }
    if (exited && code == 0) {
      s.state = JobState::completing;
      s.stage = "publish";
      save(w.folder, s);
      if (std::rename(w.partial.c_str(), (w.folder / "results").c_str()) != 0) {
        const std::string why = std::string("cannot publish the results: ") + std::strerror(errno);
        remove_partials(w.folder);
        finish(w.folder, s, JobState::failed, why);
        return;
      }
      // In a shared spool: readable by the job's owner (and the group, with share_results).
      if (config_.access.shared()) {
        if (auto given =
                grant_owner_read(w.folder / "results", s.owner, config_.access.share_results);
            !given) {
          fs::remove_all(w.folder / "results", ec);
          finish(w.folder, s, JobState::failed, given.error());
          return;
        }
      }
      // Results that could not be made durable are not COMPLETED.
      if (auto synced = fsync_folder(w.folder); !synced) {
        fs::remove_all(w.folder / "results", ec);  // or recovery would take them for complete
        finish(w.folder, s, JobState::failed, "cannot make the results durable: " + synced.error());
        return;
      }
      s.progress = 1;
      finish(w.folder, s, JobState::completed, "");
      return;
    }
    remove_partials(w.folder);  // frees space first: a full disk must still take the status
    // A resource limit is the job's own doing: running it again would only waste the limit again.
    if (sig == SIGXCPU || sig == SIGXFSZ) {
      finish(w.folder, s, JobState::failed,
             "worker stopped by " + signal_name(sig) +
                 (sig == SIGXCPU ? ": over this server's CPU time limit of " +
                                       format_number(config_.cpu_time) + " s (cpu_time)"
                                 : ": it wrote a file over this server's limit of " +
                                       format_number(config_.output_mib) + " MiB (output_mib)"));
      return;
    }
    if (sig) {
      const std::string why =
          "worker killed by signal " + std::to_string(sig) + " (" + signal_name(sig) + ")";
      if (config_.requeue_on_signal) {
        requeue_or_fail(w.folder, s, why);
        if (!stopping_) claim_jobs();
      } else {
        finish(w.folder, s, JobState::failed, why);
      }
      return;
    }
    std::string why = last_line(w.folder / "worker.log");
    if (why.empty()) why = "boomsim run exited with code " + std::to_string(code);
    finish(w.folder, s, JobState::failed, why);
  }

  Spool spool_;
  DaemonConfig config_;
  std::string config_path_;
  int workers_option_ = -1;  // --workers, which a reload keeps
  struct stat root_ {};      // the spool folder served: a new folder of the same name is not it
  int lock_fd_ = -1, signal_fd_ = -1, inotify_fd_ = -1, new_watch_ = -1, cancel_watch_ = -1;
  bool stopping_ = false;
  long quarantined_ = 0;
  std::map<pid_t, Worker> workers_;
  std::map<pid_t, Validation> validations_;
  std::set<std::string> active_;       // ids with a worker
  std::set<std::string> finished_;     // ids known to be in a final state
  std::set<std::string> foreign_;      // entries of jobs/ that are not this daemon's folders
  std::map<std::string, bool> queue_;  // ids to start, oldest first; true: still in new/
};

}  // namespace

tl::expected<DaemonConfig, std::string> parse_daemon_config(const std::string& text,
                                                            const std::string& source) {
  Validator v(source);
  const std::optional<toml::table> parsed = v.parse(text);
  if (!parsed) return tl::unexpected(v.message());
  const toml::table& t = *parsed;
  v.reject_unknown_keys(
      t, "", {"workers",     "max_attempts", "max_lost",     "requeue_on_signal", "wall_time",
              "cpu_time",    "memory_mib",   "output_mib",   "llvmpipe_threads",  "rescan_interval",
              "settle_time", "grace_period", "cancel_grace", "validate_time",     "max_duration",
              "max_pixels",  "max_fps",      "max_frames",   "max_steps",         "worker",
              "group",       "share_results"});
  DaemonConfig c;
  // Counts are integers (2.5 workers is a mistake, not 2); times and sizes are numbers.
  for (auto [key, out, lo, hi] : {std::tuple{"workers", &c.workers, 0L, 256L},
                                  {"max_attempts", &c.max_attempts, 1L, 100L},
                                  {"max_lost", &c.max_lost, 0L, 1000L},
                                  {"llvmpipe_threads", &c.llvmpipe_threads, 0L, 256L},
                                  {"max_fps", &c.limits.max_fps, 1L, 1000L}}) {
    long value = *out;
    v.integer(t, "", key, value, lo, hi);
    *out = static_cast<int>(value);
  }
  v.integer(t, "", "max_pixels", c.limits.max_pixels, 4096, 1'000'000'000);
  v.integer(t, "", "max_frames", c.limits.max_frames, 1, 1'000'000'000);
  v.integer(t, "", "max_steps", c.limits.max_steps, 1, kMaxSteps);
  for (auto [key, out, bound] : {std::tuple{"wall_time", &c.wall_time, Bound{1, 1e7}},
                                 {"cpu_time", &c.cpu_time, Bound{1, 1e7}},
                                 {"memory_mib", &c.memory_mib, Bound{0, 1e7}},
                                 {"output_mib", &c.output_mib, Bound{1, 1e7}},
                                 {"rescan_interval", &c.rescan_interval, Bound{0.05, 3600}},
                                 {"settle_time", &c.settle_time, Bound{0, 3600}},
                                 {"grace_period", &c.grace_period, Bound{0, 86400}},
                                 {"cancel_grace", &c.cancel_grace, Bound{0, 3600}},
                                 {"validate_time", &c.validate_time, Bound{0.1, 3600}},
                                 {"max_duration", &c.limits.max_duration, Bound{0.001, 1e6}}}) {
    v.number(t, "", key, *out, bound);
  }
  v.boolean(t, "", "requeue_on_signal", c.requeue_on_signal);
  v.boolean(t, "", "share_results", c.access.share_results);
  if (const toml::node* group = t.get("group")) {
    const char* accepted = "a group name or a gid (an integer from 0 to 4294967294)";
    if (auto gid = group->as_integer()) {
      if (gid->get() >= 0 && gid->get() < 4294967295LL) {
        c.access.group = static_cast<long>(gid->get());
      } else {
        v.problem(group->source(), "group", "got " + std::to_string(gid->get()), accepted);
      }
    } else if (auto name = group->as_string()) {
      ::group entry{}, *found = nullptr;
      char buffer[16384];
      if (getgrnam_r(name->get().c_str(), &entry, buffer, sizeof buffer, &found) == 0 && found) {
        c.access.group = static_cast<long>(found->gr_gid);
      } else {
        v.problem(group->source(), "group", "no group \"" + name->get() + "\" on this machine",
                  accepted);
      }
    } else {
      v.problem(group->source(), "group", std::string("got ") + type_name(group->type()), accepted);
    }
  }
  std::string worker;
  v.string(t, "", "worker", worker, "the path of the boomsim binary");
  if (!worker.empty()) c.worker = worker;
  if (!v.ok()) return tl::unexpected(v.message());
  return c;
}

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
  DaemonConfig config;
  if (!config_path.empty()) {
    auto text = read_whole_file(config_path, /*follow_links=*/true, kMaxConfigBytes);
    if (!text) {
      std::fprintf(stderr, "boomsimd: the config: %s\n", text.error().c_str());
      return 2;
    }
    auto parsed = parse_daemon_config(*text, config_path);
    if (!parsed) {
      std::fprintf(stderr, "%s\n", parsed.error().c_str());
      return 2;
    }
    config = *parsed;
  }
  if (workers >= 0) config.workers = workers;
  if (config.worker.empty()) {
    char self[4096] = {};
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    config.worker = fs::path(n > 0 ? std::string(self, static_cast<std::size_t>(n)) : "boomsimd")
                        .parent_path() /
                    "boomsim";
  }
  if (access(config.worker.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "boomsimd: the worker %s is not an executable\n", config.worker.c_str());
    return 2;
  }
  Daemon daemon(Spool(spool), config, config_path, static_cast<int>(workers));
  return daemon.run();
}

}  // namespace boomsim::server
