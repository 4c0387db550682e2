// boomsimd's event loop: signalfd (TERM, INT, HUP, CHLD), inotify on new/ and cancel/, the
// workers' progress pipes, and a periodic tick for rescans, deadlines and the watchdog.
#include "server/daemon/loop.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/inotify.h>
#include <sys/signalfd.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <vector>

#include "server/base/atomic_file.h"
#include "server/daemon/config.h"
#include "server/daemon/intake.h"
#include "server/daemon/owner_access.h"
#include "server/daemon/queue.h"
#include "server/daemon/recovery.h"
#include "server/daemon/workers.h"

namespace boomsim::server::boomsimd {

namespace fs = std::filesystem;

std::optional<std::string> folder_refusal(const fs::path& folder) {
  if (own_folder(folder)) return std::nullopt;
  struct stat st {};
  if (lstat(folder.c_str(), &st) != 0) return "missing";
  if (S_ISLNK(st.st_mode)) return "a symbolic link";
  if (!S_ISDIR(st.st_mode)) return "not a folder";
  return "owned by uid " + std::to_string(st.st_uid) + ", not this daemon's (uid " +
         std::to_string(geteuid()) + ")";
}

std::optional<std::string> spool_gone(const Spool& spool, int lock_fd,
                                      const ServedFolders& served) {
  struct stat held {
  }, at_path{}, now{};
  const struct stat& root = served.root;
  if (fstat(lock_fd, &held) != 0 || held.st_nlink == 0 ||
      lstat(spool.lock_file().c_str(), &at_path) != 0 || at_path.st_ino != held.st_ino ||
      at_path.st_dev != held.st_dev) {
    return "the lock file " + spool.lock_file().string() + " was removed or replaced";
  }
  if (lstat(spool.root().c_str(), &now) != 0 || now.st_ino != root.st_ino ||
      now.st_dev != root.st_dev) {
    return "the spool " + spool.root().string() + " was removed or replaced";
  }
  // Its running jobs' records and results would go nowhere (or into a folder of the same name).
  if (lstat(spool.jobs().c_str(), &now) != 0 || now.st_ino != served.jobs.st_ino ||
      now.st_dev != served.jobs.st_dev) {
    return "the spool's " + spool.jobs().string() + " was moved away or replaced";
  }
  return std::nullopt;
}

int Loop::run() {
  if (!start()) return 1;
  while (true) {
    const auto now = Clock::now();
    if (now >= next_rescan_) {
      if (auto gone = spool_gone(d_.spool, lock_fd_, served_)) {
        // Its jobs' folders and the lock are gone: a second daemon could start on a new spool
        // of the same name, so this one stops, with its workers.
        log(kError, "%s: stopping, and stopping %zu running workers", gone->c_str(),
            d_.workers().running());
        d_.workers().kill_all();
        sd_notify(0, "STOPPING=1\nSTATUS=the spool is gone");
        return 1;
      }
    }
    if (!d_.stopping && now >= next_rescan_) rescan(now);
    if (now >= next_heartbeat_) beat(now);
    if (watchdog_ && now >= next_watchdog_) {
      sd_notify(0, "WATCHDOG=1");
      next_watchdog_ = now + std::chrono::microseconds(watchdog_usec_ / 2);
    }
    d_.workers().check_deadlines(now);
    if (d_.stopping) {
      if (d_.workers().in_use() == 0) break;
      if (now >= stop_deadline_) {
        d_.workers().stop_all(now);
        // Once: no worker starts while the daemon stops, so every one has been told.
        stop_deadline_ = Clock::time_point::max();
      }
    }
    if (!wait()) break;
  }
  // Stopped with the spool still its own: no heartbeat says that a daemon serves it.
  if (unlink(d_.spool.heartbeat_file().c_str()) != 0 && errno != ENOENT) {
    log(kWarning, "cannot remove %s: %s", d_.spool.heartbeat_file().c_str(), std::strerror(errno));
  }
  log(kInfo, "stopped");
  return 0;
}

void Loop::beat(Clock::time_point now) {
  next_heartbeat_ = now + seconds(kHeartbeatInterval);
  auto written = d_.spool.beat(d_.config.access.state_mode());
  if (!written && !heartbeat_failed_) {
    log(kWarning, "%s: clients will say that no boomsimd holds the spool", written.error().c_str());
  }
  heartbeat_failed_ = !written;
}

bool Loop::start() {
  if (auto c = d_.spool.create(d_.config.access); !c) {
    log(kError, "%s", c.error().c_str());
    return false;
  }
  if (!check_spool() || !lock()) return false;
  for (auto [folder, st] :
       {std::pair{d_.spool.root(), &served_.root}, std::pair{d_.spool.jobs(), &served_.jobs}}) {
    if (lstat(folder.c_str(), st) != 0) {
      log(kError, "cannot stat %s: %s", folder.c_str(), std::strerror(errno));
      return false;
    }
  }
  d_.config = with_defaults(d_.config, machine_cores());
  if (!setup_fds()) return false;
  recover(d_);
  log(kInfo, "serving spool %s with %d workers (pid %d)", d_.spool.root().c_str(),
      d_.config.workers, getpid());
  sd_notifyf(0, "READY=1\nSTATUS=idle, %d workers\nMAINPID=%d", d_.config.workers, getpid());
  watchdog_ = sd_watchdog_enabled(0, &watchdog_usec_) > 0;
  next_rescan_ = Clock::now();
  next_watchdog_ = Clock::now();
  return true;
}

bool Loop::check_spool() const {
  const Spool& spool = d_.spool;
  for (const fs::path& p : {spool.root(), spool.tmp(), spool.incoming(), spool.jobs(),
                            spool.cancel_requests(), spool.bad()}) {
    if (auto why = folder_refusal(p)) {
      log(kError, "%s is %s: refusing to serve the spool", p.c_str(), why->c_str());
      return false;
    }
  }
  if (d_.config.access.shared() && !d_.config.access.share_results &&
      !supports_acls(spool.jobs())) {
    log(kError,
        "%s: its file system has no ACLs, so results could not be shown to their owners "
        "alone: set share_results = true, or put the spool where ACLs work",
        spool.jobs().c_str());
    return false;
  }
  return true;
}

bool Loop::lock() {
  const Spool& spool = d_.spool;
  lock_fd_ = open(spool.lock_file().c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (lock_fd_ < 0) {
    log(kError, "cannot open %s: %s", spool.lock_file().c_str(), std::strerror(errno));
    return false;
  }
  if (flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    char pid[32] = {};
    const ssize_t n = pread(lock_fd_, pid, sizeof pid - 1, 0);
    std::string holder = n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : "unknown";
    while (!holder.empty() && holder.back() == '\n') holder.pop_back();
    log(kError, "another boomsimd (pid %s) already serves the spool %s", holder.c_str(),
        spool.root().c_str());
    return false;
  }
  beat(Clock::now());
  const std::string pid = std::to_string(getpid()) + "\n";
  if (ftruncate(lock_fd_, 0) != 0 || pwrite(lock_fd_, pid.data(), pid.size(), 0) < 0) {
    log(kWarning, "cannot record the pid in %s", spool.lock_file().c_str());
  }
  return true;
}

bool Loop::setup_fds() {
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
      inotify_add_watch(inotify_fd_, d_.spool.incoming().c_str(), IN_MOVED_TO | IN_CLOSE_WRITE);
  cancel_watch_ = inotify_add_watch(inotify_fd_, d_.spool.cancel_requests().c_str(),
                                    IN_MOVED_TO | IN_CLOSE_WRITE | IN_CREATE);
  if (new_watch_ < 0 || cancel_watch_ < 0) {
    log(kWarning, "inotify watches failed (%s): relying on rescans", std::strerror(errno));
  }
  return true;
}

void Loop::rescan(Clock::time_point now) {
  d_.workers().scan_cancel_requests();
  d_.intake().scan();
  d_.queue().claim_jobs();
  next_rescan_ = now + seconds(d_.config.rescan_interval);
}

bool Loop::wait() {
  std::vector<pollfd> fds = {{signal_fd_, POLLIN, 0}, {inotify_fd_, POLLIN, 0}};
  std::vector<pid_t> owners;  // whose pipe fds[2 + i] is
  d_.workers().poll_fds(fds, owners);
  const int ready = poll(fds.data(), fds.size(), 200);
  if (ready < 0 && errno != EINTR) {
    log(kError, "poll: %s", std::strerror(errno));
    return false;
  }
  for (std::size_t i = 2; i < fds.size(); ++i) {
    if (fds[i].revents) d_.workers().read_pipe(owners[i - 2]);
  }
  if (fds[1].revents & POLLIN) read_inotify();
  if (fds[0].revents & POLLIN) read_signals();
  return true;
}

void Loop::read_inotify() {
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
      if (e->len && e->wd == new_watch_) {
        d_.intake().examine(e->name, (e->mask & IN_MOVED_TO) != 0);
      }
      p += sizeof(inotify_event) + e->len;
    }
  }
  if (overflow) log(kWarning, "inotify queue overflowed: rescanning");
  if (overflow) d_.intake().scan();
  if (!d_.stopping) {
    d_.workers().scan_cancel_requests();
    d_.queue().claim_jobs();
  }
}

void Loop::read_signals() {
  signalfd_siginfo info{};
  while (read(signal_fd_, &info, sizeof info) == sizeof info) {
    switch (info.ssi_signo) {
      case SIGCHLD:
        d_.workers().reap();
        break;
      case SIGHUP:
        reload();
        break;
      case SIGTERM:
      case SIGINT:
        begin_stop();
        break;
    }
  }
}

void Loop::begin_stop() {
  if (d_.stopping) return;
  d_.stopping = true;
  stop_deadline_ = Clock::now() + seconds(d_.config.grace_period);
  log(kInfo, "stopping: no new jobs; %zu running get %.0f s to finish", d_.workers().running(),
      d_.config.grace_period);
  sd_notify(0, "STOPPING=1\nSTATUS=stopping");
}

void Loop::reload() {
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
  d_.config = reloaded_config(*parsed, d_.config, workers_option_, machine_cores());
  log(kInfo, "SIGHUP: config reloaded from %s (%d workers)", config_path_.c_str(),
      d_.config.workers);
}

}  // namespace boomsim::server::boomsimd
