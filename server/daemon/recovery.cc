// boomsimd's recovery: at start, the job folders a previous daemon left (RUNNING or COMPLETING,
// half-claimed, logged but not recorded) are killed off, finished or queued again.
#include "server/daemon/recovery.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <system_error>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/base/atomic_file.h"
#include "server/daemon/daemon_internal.h"
#include "server/daemon/queue.h"

namespace boomsim::server::boomsimd {

namespace fs = std::filesystem;

std::optional<LoggedTransition> parse_logged_transition(const std::string& line) {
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

void count_lost_worker(JobStatus& s) {
  s.attempts = std::max(0, s.attempts - 1);
  s.lost += 1;
}

std::string lost_worker_why(const JobStatus& s) {
  return std::string(kDaemonStopped) + " (worker lost " + std::to_string(s.lost) +
         (s.lost == 1 ? " time)" : " times)");
}

namespace {

// Whether a run's manifest (the daemon's own worker wrote it) records that the envelope stopped
// it: `"ended": "envelope"`.
bool ended_at_envelope(const fs::path& manifest) {
  auto text = read_whole_file(manifest, false, 64u << 20);
  if (!text) return false;
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
  return j.is_object() && j.value("ended", "") == "envelope";
}

// A worker of a previous daemon that still runs (its pid and start time recorded) is killed, and
// waited for (5 s at most), so that nothing runs twice.
void kill_previous_worker(const std::string& id, const JobStatus& s) {
  if (!s.worker_pid || process_start(s.worker_pid) != s.worker_start || !s.worker_start) return;
  log(kWarning, "job %s: worker %ld of a previous daemon still runs: killing it", id.c_str(),
      s.worker_pid);
  kill(-static_cast<pid_t>(s.worker_pid), SIGKILL);
  kill(static_cast<pid_t>(s.worker_pid), SIGKILL);
  for (int i = 0; i < 500 && process_start(s.worker_pid) == s.worker_start; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// Killed between logging a final state or a requeue and recording it (the log is written
// ahead): what the log says stands, and is not logged twice.
void restore_logged(Daemon& d, const fs::path& folder, const std::string& id, JobStatus& s,
                    const LoggedTransition& logged) {
  remove_partials(folder);
  if (logged.state == JobState::pending && logged.message == kDaemonStopping) {
    mark_stopped(s);
    d.queue().add(id, false);
  } else if (logged.state == JobState::pending) {
    mark_requeued(s, logged.message);
    if (logged.message.starts_with(kDaemonStopped)) {  // as recovery's own requeue counts
      count_lost_worker(s);
    }
    d.queue().add(id, false);
  } else {
    s.state = logged.state;
    s.message = logged.message;
    s.finished = logged.time;
    s.worker_pid = 0;
    s.worker_start = 0;
    d.finished.insert(id);
  }
  d.save(folder, s, true);
}

void recover_job(Daemon& d, const fs::path& folder) {
  std::error_code ec;
  const std::string id = folder.filename().string();
  if (!valid_job_id(id) || !d.adoptable(folder)) return;
  auto s = d.spool.status(id);
  if (!fs::exists(folder / "job.toml")) {
    if (!fs::exists(d.spool.incoming() / (id + ".toml"))) fs::remove_all(folder, ec);
    return;  // claimed half-way: the rescan finishes the claim
  }
  if (!s || !fs::exists(folder / "status.json")) return;  // never started: the scan queues it
  if (s->state == JobState::unreadable) return;           // the rescan logs it and leaves it
  if (s->state != JobState::running && s->state != JobState::completing) return;
  kill_previous_worker(id, *s);
  if (const auto logged = parse_logged_transition(last_line(folder / "events.log"))) {
    restore_logged(d, folder, id, *s, *logged);
    return;
  }
  if (is_plain_file(folder / "results" / "manifest.json")) {
    remove_partials(folder);
    // The worker's exit code is lost with the daemon: its manifest says how the run ended.
    if (ended_at_envelope(folder / "results" / "manifest.json")) {
      d.finish(folder, *s, JobState::envelope, "the run left its envelope (from its manifest)");
    } else {
      d.finish(folder, *s, JobState::completed, "");
    }
    return;
  }
  remove_partials(folder);
  // The daemon's death is not the job's failure: the attempt does not count, but the losses
  // are capped, so that a job that kills the daemon cannot loop for ever.
  count_lost_worker(*s);
  const std::string why = lost_worker_why(*s);
  if (s->lost > d.config.max_lost) {
    d.finish(folder, *s, JobState::failed,
             why + "; more than max_lost = " + std::to_string(d.config.max_lost));
  } else {
    d.requeue(folder, *s, why);
  }
}

}  // namespace

void recover(Daemon& d) {
  std::error_code ec;
  std::vector<fs::path> folders;
  for (const auto& e : fs::directory_iterator(d.spool.jobs(), ec)) folders.push_back(e.path());
  std::sort(folders.begin(), folders.end());
  for (const fs::path& folder : folders) recover_job(d, folder);
}

}  // namespace boomsim::server::boomsimd
