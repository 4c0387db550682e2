// boomsimd's workers: the children in its worker slots (a job's validator, then `boomsim run`):
// started with vfork + exec, read, stopped at deadlines or on cancel, reaped and settled.
#pragma once

#include <poll.h>
#include <sys/resource.h>
#include <sys/types.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "server/daemon/daemon_internal.h"
#include "server/spool/spool.h"

namespace boomsim::server::boomsimd {

// Where a worker slot is in its life. A job's validator holds the slot first; when it names the
// job, `boomsim run` (a new child) takes the slot, running until it ends or is stopped.
enum class WorkerState {
  validating,            // the validator runs; its output names the job or says what is wrong
  validation_timed_out,  // the validator outlived validate_time and was killed: REJECTED
  running,               // `boomsim run` runs
  cancelling,            // cancelled: TERM sent, KILL after cancel_grace; it ends CANCELLED
  timing_out,            // over its wall time: TERM sent, KILL after cancel_grace; TIMEOUT
  stopping,              // the daemon stops and the grace period is over: TERM, then KILL;
                         // the job goes back to PENDING, that attempt not counted
};

// What can happen to a worker before it exits.
enum class WorkerEvent {
  validate_time_reached,  // a validator's deadline
  cancel_requested,       // its owner (or root, or the daemon's user) asked
  wall_time_reached,
  grace_over,  // the daemon was asked to stop and the grace period has passed
};

// The state after `event`. A validator is only ever timed out; a worker is cancelled once, even
// while it times out or stops (the cancellation is what its job ends as), and times out or is
// stopped only while it just runs.
WorkerState next_state(WorkerState state, WorkerEvent event);
bool is_validation(WorkerState state);

// What a worker's exit makes of its job.
enum class WorkerOutcome {
  cancelled,      // CANCELLED, whatever the worker did
  timed_out,      // TIMEOUT
  stopped,        // PENDING again: the daemon stopped it (the attempt does not count)
  succeeded,      // exit 0: its results are published, then COMPLETED
  left_envelope,  // exit 5: the run stopped at its envelope; results published, then ENVELOPE
  over_limit,     // SIGXCPU or SIGXFSZ, a resource limit: FAILED at once, naming the limit
  crashed,        // SIGSEGV, SIGBUS, SIGFPE, SIGILL or SIGABRT (a controller plug-in's crash, say):
                  // FAILED at once with the signal and the worker's last stderr line
  killed,         // another signal: requeued or FAILED (requeue_on_signal)
  failed,         // a non-zero exit: FAILED with the worker's last stderr line
};
WorkerOutcome outcome_of(WorkerState state, int wait_status);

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
tl::expected<pid_t, std::string> start_child(ChildSpec spec);

// A worker's limits: CPU seconds (the hard limit a little above, so that the worker is stopped
// by SIGXCPU, which names the limit, not by SIGKILL), memory (RLIMIT_DATA; 0: none), the
// largest file (SIGXFSZ beyond it), no core.
std::vector<ChildSpec::Limit> worker_limits(const DaemonConfig& config, double cpu_seconds);

// The `boomsim run` of one attempt: its results into `partial` (a name in `folder`), its progress
// on descriptor 3 (`progress_fd`), the daemon's environment but for the two it sets itself.
ChildSpec worker_spec(const DaemonConfig& config, const std::filesystem::path& folder,
                      const std::string& partial, int progress_fd);

// A cancel request is honoured from the job's owner, root or the daemon's own user; the owner
// is the uid that wrote the request's file in cancel/. `asked_by`: that uid.
bool may_cancel(const std::filesystem::path& request, long owner, uid_t& asked_by);

// Takes the complete progress lines of `buffer` (what a worker wrote on its progress pipe) into
// `status`; whether the change is worth a status write (a new stage, 1% more, or the end).
bool take_progress(std::string& buffer, JobStatus& status);

// A child in a worker slot: a validator, or `boomsim run`.
struct Worker {
  WorkerState state = WorkerState::running;
  pid_t pid = 0;
  int fd = -1;         // progress (the worker's fd 3), or the validator's stdout and stderr
  std::string buffer;  // read from fd: progress not yet taken, or all a validator printed
  JobStatus status;
  std::filesystem::path folder, partial;
  Clock::time_point started;
  Clock::time_point kill_at = Clock::time_point::max();  // KILL then (after TERM), when set
  Clock::time_point last_status_write;
};

class Workers {
 public:
  explicit Workers(Daemon& daemon) : d_(daemon) {}

  // Worker slots in use: workers, and validators (each job's validation takes its slot).
  int in_use() const { return static_cast<int>(slots_.size()); }
  std::size_t running() const;             // the slots of workers (not validators)
  bool busy(const std::string& id) const;  // whether job `id` holds a slot
  void add(Worker w);
  // Starts `boomsim run` for job `s` (validated) in `folder`.
  void spawn(const std::filesystem::path& folder, JobStatus s);

  // The pipes to poll, each with the pid whose pipe it is; then what came on one of them.
  void poll_fds(std::vector<pollfd>& fds, std::vector<pid_t>& owners) const;
  void read_pipe(pid_t pid);

  void check_deadlines(Clock::time_point now);
  // The grace period of a stop is over: every worker (not the validators) is stopped.
  void stop_all(Clock::time_point now);
  void kill_all();  // SIGKILL to every slot's process group
  void scan_cancel_requests();
  void reap();

 private:
  // Records a started worker: its status RUNNING, its event, its slot.
  void record_start(const std::filesystem::path& folder, JobStatus& s, const std::string& partial,
                    pid_t pid, int progress_fd);
  void cancel(const std::filesystem::path& request, const std::string& id);
  void read_progress(Worker& w);
  // The outcome of a worker that exited.
  void settle(Worker& w, int wait_status);
  void publish(Worker& w, JobState final_state, const std::string& message);

  Daemon& d_;
  std::map<pid_t, Worker> slots_;
};

}  // namespace boomsim::server::boomsimd
