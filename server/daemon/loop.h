// boomsimd's loop: one thread around poll (signalfd, inotify on new/ and cancel/, the workers'
// pipes, a 200 ms tick), the reload on SIGHUP, and the check that its spool is still there.
#pragma once

#include <sys/stat.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "server/daemon/daemon_internal.h"

namespace boomsim::server::boomsimd {

// Why the daemon refuses to serve a spool folder (or one of its folders): "missing", "a symbolic
// link", "not a folder", or another user's; nullopt when it is a folder of this daemon's.
std::optional<std::string> folder_refusal(const std::filesystem::path& folder);

// The folders a daemon serves, as lstat saw them when it started: a new folder of the same name
// is not one of them.
struct ServedFolders {
  struct stat root {};  // the spool
  struct stat jobs {};  // its jobs/, where the running jobs' records and results are
};

// Why the spool this daemon serves is no longer there (removed, replaced, its lock file
// deleted or replaced, its jobs/ moved away or replaced), or nullopt while it is. `lock_fd`: the
// lock file it holds.
std::optional<std::string> spool_gone(const Spool& spool, int lock_fd, const ServedFolders& served);

class Loop {
 public:
  Loop(Daemon& daemon, std::string config_path, int workers_option)
      : d_(daemon), config_path_(std::move(config_path)), workers_option_(workers_option) {}

  // Serves the spool until SIGTERM or SIGINT (0) or until it is gone (1); 1 when it cannot start.
  int run();

 private:
  bool start();  // checks the spool, locks it, sets up the descriptors, recovers
  bool check_spool() const;
  bool lock();
  bool setup_fds();
  void rescan(Clock::time_point now);
  bool wait();  // polls once and handles what came; false when poll fails
  void read_inotify();
  void read_signals();
  void begin_stop();
  void reload();
  void beat(Clock::time_point now);

  Daemon& d_;
  std::string config_path_;
  int workers_option_ = -1;  // --workers, which a reload keeps
  ServedFolders served_;     // the spool folder and its jobs/ as they were at the start
  int lock_fd_ = -1, signal_fd_ = -1, inotify_fd_ = -1, new_watch_ = -1, cancel_watch_ = -1;
  bool watchdog_ = false;
  std::uint64_t watchdog_usec_ = 0;
  Clock::time_point next_rescan_, next_watchdog_, next_heartbeat_;
  bool heartbeat_failed_ = false;  // logged once, until a heartbeat is written again
  Clock::time_point stop_deadline_ = Clock::time_point::max();  // the grace period's end
};

}  // namespace boomsim::server::boomsimd
