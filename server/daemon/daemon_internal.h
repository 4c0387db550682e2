// boomsimd's insides: what its parts (intake, queue, validation, workers, recovery, the loop)
// share: the log, the clock, the job records (events.log ahead of status.json) and `Daemon`.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <set>
#include <string>

#include "server/daemon/daemon.h"
#include "server/spool/spool.h"

namespace boomsim::server::boomsimd {

using Clock = std::chrono::steady_clock;
inline Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// Log lines on stderr; under systemd (JOURNAL_STREAM set) with the <N> level prefix journald reads.
enum Level { kError = 3, kWarning = 4, kInfo = 6, kDebug = 7 };
void log(Level level, const char* format, ...);

// The start time of a process (field 22 of /proc/PID/stat), 0 if it does not exist: with the pid
// it names one process, even after the pid is reused.
unsigned long long process_start(long pid);

// "SIGTERM" for SIGTERM; the number when the signal has no name.
std::string signal_name(int sig);

// The last non-empty line of a worker's log, read from its last 64 KiB without following a link
// (a worker.log linked to a secret must not put the secret into the status).
std::string last_line(const std::filesystem::path& file);

// Whether `path` is a folder of this daemon's (not a link, not another user's): the only kind
// of entry it works in.
bool own_folder(const std::filesystem::path& path);

// What a worker leaves in its job folder when it does not finish: .partial-N (its --out), and
// the run's building folder and lock beside it (..partial-N.boomsim-*).
void remove_partials(const std::filesystem::path& folder);

// Why recovery requeues a job whose worker was lost with the daemon.
inline constexpr const char* kDaemonStopped = "the daemon stopped while it ran";
// Why a stopping daemon (SIGTERM, no drain) puts a running job back, and what its status says.
inline constexpr const char* kDaemonStopping = "daemon stopping";
inline constexpr const char* kStoppedMessage =
    "the daemon stopped; it runs again at the next start";

// What a requeue records in a status (Daemon::requeue writes it; recovery restores it from the
// log).
void mark_requeued(JobStatus& s, const std::string& why);
// What a stopping daemon records for a job it stopped: pending, that attempt not counted.
void mark_stopped(JobStatus& s);

class Intake;
class Queue;
class Workers;
class Loop;

// boomsimd, one process made of parts the Postfix way: the loop serves them all, intake examines
// what arrives in new/, the queue claims and starts jobs, workers run them (a validator first).
// This holds what they share: the spool, the config, whether the daemon is stopping, and the job
// records every part writes.
struct Daemon {
  Daemon(Spool spool, DaemonConfig config, std::string config_path, int workers_option);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  int run();  // the loop; the exit status of boomsimd

  // Final states and requeues are written durably (fsync); the rest (claims, starts, progress)
  // is atomic but not synced: after a crash, recovery rebuilds what such a write said.
  void save(const std::filesystem::path& folder, const JobStatus& s, bool durable = false);
  void event(const std::filesystem::path& folder, const std::string& id, const std::string& text,
             bool durable = false);
  void finish(const std::filesystem::path& folder, JobStatus& s, JobState state,
              const std::string& message);
  void requeue(const std::filesystem::path& folder, JobStatus& s, const std::string& why);
  void requeue_or_fail(const std::filesystem::path& folder, JobStatus& s, const std::string& why);
  // A job folder this daemon may work in: its own, a real folder. Anything else in jobs/ (a link,
  // a file, a folder of another user's) is logged once and left alone, never adopted.
  bool adoptable(const std::filesystem::path& folder);

  Intake& intake() { return *intake_; }
  Queue& queue() { return *queue_; }
  Workers& workers() { return *workers_; }

  Spool spool;
  DaemonConfig config;
  bool stopping = false;           // SIGTERM or SIGINT came: no new claims, no new workers
  std::set<std::string> finished;  // ids known to be in a final state

 private:
  std::set<std::string> foreign_;  // entries of jobs/ that are not this daemon's folders
  std::unique_ptr<Intake> intake_;
  std::unique_ptr<Queue> queue_;
  std::unique_ptr<Workers> workers_;
  std::unique_ptr<Loop> loop_;
};

}  // namespace boomsim::server::boomsimd
