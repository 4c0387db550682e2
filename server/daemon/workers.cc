// boomsimd's workers: `boomsim run` per job in a child of its own (vfork + exec, limits, progress
// on fd 3), its deadlines and cancellation, and what its exit makes of the job.
#include "server/daemon/workers.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <system_error>

#include "server/base/atomic_file.h"
#include "server/base/exit_codes.h"
#include "server/base/number_format.h"
#include "server/daemon/owner_access.h"
#include "server/daemon/queue.h"
#include "server/daemon/validation.h"
#include "server/run/progress.h"

namespace boomsim::server::boomsimd {

namespace fs = std::filesystem;

WorkerState next_state(WorkerState state, WorkerEvent event) {
  using S = WorkerState;
  switch (event) {
    case WorkerEvent::validate_time_reached:
      return state == S::validating ? S::validation_timed_out : state;
    case WorkerEvent::cancel_requested:
      return is_validation(state) ? state : S::cancelling;
    case WorkerEvent::wall_time_reached:
      return state == S::running ? S::timing_out : state;
    case WorkerEvent::grace_over:
      return state == S::running ? S::stopping : state;
  }
  return state;
}

bool is_validation(WorkerState state) {
  return state == WorkerState::validating || state == WorkerState::validation_timed_out;
}

WorkerOutcome outcome_of(WorkerState state, int wait_status) {
  // Why it was stopped comes first: a cancelled worker that still exits 0 is CANCELLED.
  if (state == WorkerState::cancelling) return WorkerOutcome::cancelled;
  if (state == WorkerState::timing_out) return WorkerOutcome::timed_out;
  if (state == WorkerState::stopping) return WorkerOutcome::stopped;
  if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0) return WorkerOutcome::succeeded;
  if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == kExitLeftEnvelope)
    return WorkerOutcome::left_envelope;
  if (WIFSIGNALED(wait_status)) {
    const int sig = WTERMSIG(wait_status);
    if (sig == SIGXCPU || sig == SIGXFSZ) return WorkerOutcome::over_limit;
    for (int crash : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT})
      if (sig == crash) return WorkerOutcome::crashed;
    return WorkerOutcome::killed;
  }
  return WorkerOutcome::failed;
}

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

std::vector<ChildSpec::Limit> worker_limits(const DaemonConfig& config, double cpu_seconds) {
  const auto mib = [](double v) { return static_cast<rlim_t>(v * 1048576); };
  const auto cpu = static_cast<rlim_t>(std::ceil(cpu_seconds));
  std::vector<ChildSpec::Limit> limits = {
      {RLIMIT_CPU, cpu, cpu + 5},
      {RLIMIT_FSIZE, mib(config.output_mib), mib(config.output_mib)},
      {RLIMIT_CORE, 0, 0}};
  if (config.memory_mib > 0) {
    limits.push_back({RLIMIT_DATA, mib(config.memory_mib), mib(config.memory_mib)});
  }
  return limits;
}

ChildSpec worker_spec(const DaemonConfig& config, const fs::path& folder,
                      const std::string& partial, int progress_fd) {
  ChildSpec spec;
  spec.argv = {config.worker.string(),      "run", "job.toml", "--out", partial, "--plugin-dirs",
               plugin_dirs_argument(config)};
  spec.env = {std::string(kProgressFdVariable) + "=3",
              "LP_NUM_THREADS=" + std::to_string(config.llvmpipe_threads)};
  for (char** e = environ; *e; ++e) {
    const std::string_view word(*e);
    if (!word.starts_with(std::string(kProgressFdVariable) + "=") &&
        !word.starts_with("LP_NUM_THREADS=")) {
      spec.env.emplace_back(*e);
    }
  }
  spec.folder = folder.string();
  spec.limits = worker_limits(config, config.cpu_time);
  spec.fd3 = progress_fd;
  // The worker's stdout is the results folder's path, which the daemon knows: not for the log.
  spec.discard_stdout = true;
  return spec;
}

bool may_cancel(const fs::path& request, long owner, uid_t& asked_by) {
  struct stat st {};
  if (lstat(request.c_str(), &st) != 0) return false;
  asked_by = st.st_uid;
  return may_cancel_job(static_cast<long>(st.st_uid), owner, static_cast<long>(geteuid()));
}

bool take_progress(std::string& buffer, JobStatus& status) {
  bool changed = false;
  for (std::size_t nl; (nl = buffer.find('\n')) != std::string::npos;) {
    const std::optional<ProgressUpdate> update =
        parse_progress_line(std::string_view(buffer).substr(0, nl));
    buffer.erase(0, nl + 1);
    if (update) {
      changed |= update->stage != status.stage || update->fraction - status.progress >= 0.01 ||
                 update->fraction >= 1;
      status.stage = update->stage;
      status.progress = update->fraction;
    }
  }
  if (buffer.size() > 4096) buffer.clear();  // no line is that long: not the protocol
  return changed;
}

bool Workers::busy(const std::string& id) const {
  return std::any_of(slots_.begin(), slots_.end(),
                     [&](const auto& slot) { return slot.second.status.id == id; });
}

std::size_t Workers::running() const {
  return static_cast<std::size_t>(std::count_if(slots_.begin(), slots_.end(), [](const auto& slot) {
    return !is_validation(slot.second.state);
  }));
}

void Workers::add(Worker w) {
  const pid_t pid = w.pid;
  slots_[pid] = std::move(w);
}

void Workers::spawn(const fs::path& folder, JobStatus s) {
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
    log(kError, "job %s: pipe: %s", s.id.c_str(), std::strerror(errno));
    return;
  }
  s.attempts += 1;
  const std::string partial = ".partial-" + std::to_string(s.attempts);
  fs::remove_all(folder / partial);
  ChildSpec spec = worker_spec(d_.config, folder, partial, pipe_fds[1]);
  // worker.log is opened here, without following a link; in a shared spool it is readable by
  // the job's owner, and what the worker writes is nobody else's until it is published.
  const fs::path log_path = folder / "worker.log";
  spec.output_fd =
      open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (spec.output_fd < 0) {
    const std::string why = errno_text("cannot open worker.log");
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    d_.finish(folder, s, JobState::failed, why);
    return;
  }
  const SpoolAccess& access = d_.config.access;
  if (access.shared()) {
    spec.umask = access.share_results ? 027 : 077;
    if (auto given = grant_owner_read(log_path, s.owner, access.share_results); !given) {
      log(kError, "job %s: %s", s.id.c_str(), given.error().c_str());
    }
  }
  const int log_fd = spec.output_fd;
  const auto started = start_child(std::move(spec));
  close(log_fd);
  close(pipe_fds[1]);
  if (!started) {
    log(kError, "job %s: %s", s.id.c_str(), started.error().c_str());
    close(pipe_fds[0]);
    return;
  }
  record_start(folder, s, partial, *started, pipe_fds[0]);
}

void Workers::record_start(const fs::path& folder, JobStatus& s, const std::string& partial,
                           pid_t pid, int progress_fd) {
  fcntl(progress_fd, F_SETFL, O_NONBLOCK);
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
  d_.event(folder, s.id,
           "start attempt " + std::to_string(s.attempts) + ", worker pid " + std::to_string(pid));
  d_.save(folder, s);
  log(kInfo, "job %s (%s): started, attempt %d, worker pid %d", s.id.c_str(), s.name.c_str(),
      s.attempts, pid);
  Worker w;
  w.state = WorkerState::running;
  w.pid = pid;
  w.fd = progress_fd;
  w.status = s;
  w.folder = folder;
  w.partial = folder / partial;
  w.started = Clock::now();
  w.last_status_write = w.started;
  add(std::move(w));
  sd_notifyf(0, "STATUS=%d running", in_use());
}

void Workers::poll_fds(std::vector<pollfd>& fds, std::vector<pid_t>& owners) const {
  for (const auto& [pid, w] : slots_) {
    if (w.fd >= 0) {
      fds.push_back({w.fd, POLLIN, 0});
      owners.push_back(pid);
    }
  }
}

void Workers::read_pipe(pid_t pid) {
  Worker& w = slots_.at(pid);
  if (is_validation(w.state)) {
    read_validation(w);
  } else {
    read_progress(w);
  }
}

void Workers::read_progress(Worker& w) {
  char buffer[4096];
  while (true) {
    const ssize_t n = ::read(w.fd, buffer, sizeof buffer);
    if (n > 0) {
      w.buffer.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) {
      close(w.fd);
      w.fd = -1;
    }
    break;
  }
  const bool changed = take_progress(w.buffer, w.status);
  const auto now = Clock::now();
  if (changed && now - w.last_status_write > std::chrono::milliseconds(100)) {
    d_.save(w.folder, w.status);
    w.last_status_write = now;
  }
}

void Workers::check_deadlines(Clock::time_point now) {
  for (auto& [pid, w] : slots_) {
    if (is_validation(w.state)) {
      if (now >= w.kill_at) {  // validate_time is over
        w.state = next_state(w.state, WorkerEvent::validate_time_reached);
        kill(-w.pid, SIGKILL);
        w.kill_at = Clock::time_point::max();
      }
      continue;
    }
    const WorkerState over = next_state(w.state, WorkerEvent::wall_time_reached);
    if (over != w.state && now - w.started > seconds(d_.config.wall_time)) {
      w.state = over;
      kill(-w.pid, SIGTERM);
      w.kill_at = now + seconds(d_.config.cancel_grace);
      log(kWarning, "job %s: wall time of %.0f s reached: stopping it", w.status.id.c_str(),
          d_.config.wall_time);
    }
    if (now >= w.kill_at) {
      kill(-w.pid, SIGKILL);
      w.kill_at = Clock::time_point::max();
    }
  }
}

void Workers::stop_all(Clock::time_point now) {
  for (auto& [pid, w] : slots_) {
    if (is_validation(w.state)) continue;  // a validator ends within validate_time anyway
    // A worker already cancelled or timed out keeps that outcome, but is stopped again all the
    // same (TERM, then KILL after cancel_grace from now).
    w.state = next_state(w.state, WorkerEvent::grace_over);
    kill(-w.pid, SIGTERM);
    w.kill_at = now + seconds(d_.config.cancel_grace);
    log(kInfo, "job %s: grace period over, stopping its worker", w.status.id.c_str());
  }
}

void Workers::kill_all() {
  for (auto& [pid, w] : slots_) kill(-w.pid, SIGKILL);
}

void Workers::scan_cancel_requests() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(d_.spool.cancel_requests(), ec)) {
    const std::string id = e.path().filename().string();
    if (!valid_job_id(id)) {
      fs::remove(e.path(), ec);
      continue;
    }
    cancel(e.path(), id);
  }
}

// One request in cancel/: a running worker is stopped (TERM, then KILL), a job not yet running
// is CANCELLED at once (claimed from new/ first, to record it); a request from another user
// than the job's owner is refused.
void Workers::cancel(const fs::path& request, const std::string& id) {
  std::error_code ec;
  auto running_worker = std::find_if(slots_.begin(), slots_.end(), [&](const auto& p) {
    return !is_validation(p.second.state) && p.second.status.id == id;
  });
  const fs::path folder = d_.spool.job_folder(id);
  auto s = d_.spool.status(id);
  long owner = -1;
  struct stat queued {};
  if (running_worker != slots_.end()) {
    owner = running_worker->second.status.owner;
  } else if (lstat((d_.spool.incoming() / (id + ".toml")).c_str(), &queued) == 0) {
    owner = queued.st_uid;
  } else if (s) {
    owner = s->owner;
  }
  if (uid_t asked_by = 0; !may_cancel(request, owner, asked_by)) {
    log(kWarning, "job %s: cancel refused: asked by uid %u, not the job's owner (uid %ld)",
        id.c_str(), static_cast<unsigned>(asked_by), owner);
    if (s && own_folder(folder)) {
      d_.event(folder, id,
               "cancel refused: asked by uid " + std::to_string(asked_by) + ", not the owner");
    }
    fs::remove(request, ec);
    return;
  }
  if (running_worker != slots_.end()) {
    Worker& w = running_worker->second;
    if (const WorkerState cancelled = next_state(w.state, WorkerEvent::cancel_requested);
        cancelled != w.state) {
      w.state = cancelled;
      kill(-w.pid, SIGTERM);
      w.kill_at = Clock::now() + seconds(d_.config.cancel_grace);
      log(kInfo, "job %s: cancel: TERM sent to worker %d", id.c_str(), w.pid);
    }
    fs::remove(request, ec);
    return;
  }
  if (!s || is_final(s->state)) {
    fs::remove(request, ec);  // no such job, or it is over
    return;
  }
  if (fs::exists(d_.spool.incoming() / (id + ".toml"))) {
    // Claimed only to record the cancellation.
    if (auto claimed = d_.queue().claim(id)) s = claimed;
  }
  if (is_plain_file(folder / "job.toml") && own_folder(folder)) {
    d_.finish(folder, *s, JobState::cancelled, "cancelled before it ran");
    fs::remove(request, ec);
  }
}

void Workers::reap() {
  int status = 0;
  pid_t pid;
  while ((pid = waitpid(-1, &status, WNOHANG)) > 0) {
    auto it = slots_.find(pid);
    if (it == slots_.end()) continue;
    Worker w = std::move(it->second);
    slots_.erase(it);
    if (is_validation(w.state)) {
      read_validation(w);
      if (w.fd >= 0) close(w.fd);
      kill(-pid, SIGKILL);  // anything it left in its group
      validated(d_, w, status);
      continue;
    }
    if (w.fd >= 0) {
      read_progress(w);
      if (w.fd >= 0) close(w.fd);
    }
    kill(-pid, SIGKILL);  // anything the worker left in its group
    settle(w, status);
    sd_notifyf(0, "STATUS=%d running", in_use());
  }
  if (!d_.stopping) d_.queue().claim_jobs();
}

void Workers::settle(Worker& w, int wait_status) {
  JobStatus& s = w.status;
  const bool exited = WIFEXITED(wait_status);
  const int code = exited ? WEXITSTATUS(wait_status) : -1;
  const int sig = WIFSIGNALED(wait_status) ? WTERMSIG(wait_status) : 0;
  if (exited) s.exit_code = code;
  if (sig) s.signal = sig;
  const WorkerOutcome outcome = outcome_of(w.state, wait_status);
  if (outcome == WorkerOutcome::succeeded) {
    publish(w, JobState::completed, "");
    return;
  }
  if (outcome == WorkerOutcome::left_envelope) {
    // Its results are whole (boomsim run wrote every output up to the moment it stopped).
    publish(w, JobState::envelope, last_line(w.folder / "worker.log"));
    return;
  }
  remove_partials(w.folder);  // frees space first: a full disk must still take the status
  switch (outcome) {
    case WorkerOutcome::cancelled:
      d_.finish(w.folder, s, JobState::cancelled, "cancelled while running");
      return;
    case WorkerOutcome::timed_out:
      d_.finish(
          w.folder, s, JobState::timeout,
          "wall time limit of " + std::to_string(static_cast<long>(d_.config.wall_time)) + " s");
      return;
    case WorkerOutcome::stopped:
      mark_stopped(s);  // the daemon stopped it: that attempt does not count
      d_.event(w.folder, s.id, std::string("requeue: ") + kDaemonStopping, true);
      d_.save(w.folder, s, true);
      return;
    case WorkerOutcome::over_limit:
      // A resource limit is the job's own doing: running it again would only waste the limit
      // again.
      d_.finish(
          w.folder, s, JobState::failed,
          "worker stopped by " + signal_name(sig) +
              (sig == SIGXCPU ? ": over this server's CPU time limit of " +
                                    format_number(d_.config.cpu_time) + " s (cpu_time)"
                              : ": it wrote a file over this server's limit of " +
                                    format_number(d_.config.output_mib) + " MiB (output_mib)"));
      return;
    case WorkerOutcome::crashed: {
      // The same job would crash again: what it printed last says where (boomsim names a
      // controller plug-in that crashed).
      const std::string said = last_line(w.folder / "worker.log");
      d_.finish(w.folder, s, JobState::failed,
                "worker crashed with signal " + std::to_string(sig) + " (" + signal_name(sig) +
                    ")" + (said.empty() ? "" : ": " + said));
      return;
    }
    case WorkerOutcome::killed: {
      const std::string why =
          "worker killed by signal " + std::to_string(sig) + " (" + signal_name(sig) + ")";
      if (d_.config.requeue_on_signal) {
        d_.requeue_or_fail(w.folder, s, why);
        if (!d_.stopping) d_.queue().claim_jobs();
      } else {
        d_.finish(w.folder, s, JobState::failed, why);
      }
      return;
    }
    case WorkerOutcome::failed: {
      std::string why = last_line(w.folder / "worker.log");
      if (why.empty()) why = "boomsim run exited with code " + std::to_string(code);
      d_.finish(w.folder, s, JobState::failed, why);
      return;
    }
    case WorkerOutcome::succeeded:
    case WorkerOutcome::left_envelope:
      return;  // published above
  }
}

// Exit 0 (or 5): the results are published by renaming .partial-N to results/, made readable by
// the job's owner in a shared spool and durable; only then is the job COMPLETED (or ENVELOPE).
void Workers::publish(Worker& w, JobState final_state, const std::string& message) {
  JobStatus& s = w.status;
  std::error_code ec;
  s.state = JobState::completing;
  s.stage = "publish";
  d_.save(w.folder, s);
  if (std::rename(w.partial.c_str(), (w.folder / "results").c_str()) != 0) {
    const std::string why = std::string("cannot publish the results: ") + std::strerror(errno);
    remove_partials(w.folder);
    d_.finish(w.folder, s, JobState::failed, why);
    return;
  }
  // In a shared spool: readable by the job's owner (and the group, with share_results).
  if (d_.config.access.shared()) {
    if (auto given =
            grant_owner_read(w.folder / "results", s.owner, d_.config.access.share_results);
        !given) {
      fs::remove_all(w.folder / "results", ec);
      d_.finish(w.folder, s, JobState::failed, given.error());
      return;
    }
  }
  // Results that could not be made durable are not COMPLETED.
  if (auto synced = fsync_folder(w.folder); !synced) {
    fs::remove_all(w.folder / "results", ec);  // or recovery would take them for complete
    d_.finish(w.folder, s, JobState::failed, "cannot make the results durable: " + synced.error());
    return;
  }
  s.progress = 1;
  d_.finish(w.folder, s, final_state, message);
}

}  // namespace boomsim::server::boomsimd
