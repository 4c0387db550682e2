// The spool: a folder that the client and boomsimd share, maildir-style.
//   tmp/      a client writes a job here, fsyncs it ...
//   new/      ... and renames it here: boomsimd only ever reads complete files
//   jobs/ID/  a claimed job: job.toml, status.json, events.log, worker.log, results/
//   cancel/   an empty file ID asks for job ID to be cancelled
//   bad/      entries of new/ that are not jobs (links, FIFOs, oversized, bad names), kept aside
//   boomsimd.lock  held (flock) by the one daemon of this spool; holds its pid
//   boomsimd.alive the heartbeat: that daemon's pid, rewritten while it serves the spool and
//                  readable by whoever may read the spool (the lock is the daemon's alone)
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tl/expected.hpp>
#include "server/base/atomic_file.h"
#include "sim/enum_names.h"

namespace boomsim::server {

using boomsim::to_string;

enum class JobState {
  pending,
  running,
  completing,
  completed,
  envelope,  // the run left its envelope and was stopped (boomsim run's exit 5): results published
  failed,
  cancelled,
  timeout,
  rejected,
  unreadable,  // status.json is there but cannot be read or is not a status: not a state of the
               // job's life, shown so that a broken file is never taken for PENDING
  foreign,     // jobs/ID is not a folder the spool's daemon made (another uid's, a link): boomsimd
               // never runs it; not a state of the job's life either
};
bool is_final(JobState state);

// What status.json holds.
struct JobStatus {
  std::string id;
  std::string name;
  JobState state = JobState::pending;
  std::string stage;    // simulate, figures, video, report, publish
  double progress = 0;  // 0..1 within the stage
  int attempts = 0;     // workers started that count toward max_attempts
  int requeues = 0;     // times it went back to PENDING
  int lost = 0;         // workers lost because the daemon itself stopped (they do not count)
  long owner = -1;      // the uid that wrote the job file into new/ (-1: not known)
  std::optional<int> exit_code;
  std::optional<int> signal;
  std::string message;    // the error, validation message, or why it was requeued
  std::string submitted;  // ISO 8601 UTC with milliseconds
  std::string started;
  std::string finished;
  long worker_pid = 0;
  unsigned long long worker_start = 0;  // the worker's start time (/proc/PID/stat field 22)

  nlohmann::json to_json() const;
  // A wrongly typed or missing field, or an unknown state, is an error naming it.
  static tl::expected<JobStatus, std::string> from_json(const nlohmann::json& j);
};

// Who may use a spool. Private (no group, the default): the folders are 0700, one user's. Shared:
// the spool and its folders belong to the daemon's user and to `group` (set-group-id folders);
// the group's members submit into tmp/ and new/ and ask for cancellation in cancel/ (all 3770:
// group-writable, sticky, so that nobody renames or removes another's file); jobs/ and each job's
// folder, status and events are readable by the group (2750, 0640); results and worker.log are
// readable by the job's owner (an ACL entry), and by the group only with `share_results`.
struct SpoolAccess {
  long group = -1;  // gid of a shared spool; -1: private
  bool share_results = false;

  bool shared() const { return group >= 0; }
  // The mode of the daemon's state files (status.json, events.log, job.toml).
  FileMode state_mode() const { return shared() ? FileMode::group_read : FileMode::owner_only; }
  bool operator==(const SpoolAccess&) const = default;
};

class Spool {
 public:
  explicit Spool(std::filesystem::path root) : root_(std::move(root)) {}
  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path tmp() const { return root_ / "tmp"; }
  std::filesystem::path incoming() const { return root_ / "new"; }
  std::filesystem::path jobs() const { return root_ / "jobs"; }
  std::filesystem::path cancel_requests() const { return root_ / "cancel"; }
  std::filesystem::path bad() const { return root_ / "bad"; }
  std::filesystem::path lock_file() const { return root_ / "boomsimd.lock"; }
  std::filesystem::path heartbeat_file() const { return root_ / "boomsimd.alive"; }
  std::filesystem::path job_folder(const std::string& id) const { return jobs() / id; }

  // Creates the folders: 0700 for a new private spool (what a client makes). With a shared
  // `access` (the daemon's), also sets every folder's group and mode as SpoolAccess says.
  tl::expected<void, std::string> create(const SpoolAccess& access = {}) const;

  // Queues a job file's text: tmp/ID.toml, fsync, rename (no replace) into new/. Returns ID.
  tl::expected<std::string, std::string> submit(const std::string& text) const;

  // The job's status: status.json of a claimed job, PENDING for one still in new/ (or claimed and
  // not yet started); UNREADABLE, with the reason as message, when status.json is broken;
  // FOREIGN, saying whose it is, when jobs/ID is not a folder of jobs/'s owner (the daemon's).
  std::optional<JobStatus> status(const std::string& id) const;
  // Every job, oldest first; an error when the spool cannot be read (no access).
  tl::expected<std::vector<JobStatus>, std::string> list() const;
  // Whether the folder is a spool at all (a folder holding new/ or jobs/): an error saying what
  // it is instead, for commands that read one.
  tl::expected<void, std::string> check_is_spool() const;
  // The pid of the boomsimd that serves this spool, from its heartbeat: written within the last
  // kHeartbeatStale seconds by a process that still exists; nothing when none serves it. Reading
  // it takes no lock, so a daemon starting meanwhile is never disturbed.
  std::optional<long> daemon_pid() const;
  // The daemon's heartbeat (its pid into heartbeat_file(), atomically, not synced): at its start
  // and every kHeartbeatInterval seconds while it serves the spool.
  tl::expected<void, std::string> beat(FileMode mode) const;

  // Why this user may not use the spool, saying what is denied and why (a shared spool of a
  // group they are not in, another user's private spool); `write`: to submit or cancel, else to
  // read. nullopt when they may, or when there is no spool yet (submit makes one).
  std::optional<std::string> access_problem(bool write) const;

  tl::expected<void, std::string> request_cancel(const std::string& id) const;

 private:
  std::filesystem::path root_;
};

inline constexpr double kHeartbeatInterval = 2;  // s between the daemon's heartbeats
inline constexpr double kHeartbeatStale = 10;    // s after which a heartbeat is no daemon's

// Who may cancel a job: root, the daemon's own user, and the job's owner (`owner` -1: not known,
// then only the first two). The daemon applies it to the uid of each request in cancel/; a client
// to itself, before it asks.
bool may_cancel_job(long asker, long owner, long daemon_user);

// A uid's login name, or the number where it has none ("-" when the owner is not known); a gid's
// group name, or the number. Escaped for a terminal.
std::string user_name(long uid);
std::string group_name(long gid);

// A new job id: submission time in UTC to the microsecond, then random hex, e.g.
// "20261214T183535.123456Z-3f9a1c"; ids sort by submission time.
std::string new_job_id();
bool valid_job_id(const std::string& id);
// The submission time an id carries, as ISO 8601 ("2026-12-14T18:35:35.123Z").
std::string submitted_time(const std::string& id);
std::string now_iso();

// Writes status.json atomically; appends a line to events.log. `durable`: fsynced (final states,
// requeues); otherwise a crash may lose the write, which recovery tolerates (see ARCHITECTURE).
tl::expected<void, std::string> write_status(const std::filesystem::path& job_folder,
                                             const JobStatus& status, bool durable,
                                             FileMode mode = FileMode::owner_only);
tl::expected<void, std::string> append_event(const std::filesystem::path& job_folder,
                                             const std::string& event, bool durable,
                                             FileMode mode = FileMode::owner_only);

// The spool a client uses: --spool, else $BOOMSIM_SPOOL, else $XDG_STATE_HOME/boomsim/spool,
// else ~/.local/state/boomsim/spool.
std::filesystem::path default_spool();

}  // namespace boomsim::server

namespace boomsim {

template <>
struct EnumNames<server::JobState> {
  static constexpr std::array<std::pair<server::JobState, const char*>, 11> names = {{
      {server::JobState::pending, "PENDING"},
      {server::JobState::running, "RUNNING"},
      {server::JobState::completing, "COMPLETING"},
      {server::JobState::completed, "COMPLETED"},
      {server::JobState::envelope, "ENVELOPE"},
      {server::JobState::failed, "FAILED"},
      {server::JobState::cancelled, "CANCELLED"},
      {server::JobState::timeout, "TIMEOUT"},
      {server::JobState::rejected, "REJECTED"},
      {server::JobState::unreadable, "UNREADABLE"},
      {server::JobState::foreign, "FOREIGN"},
  }};
};

}  // namespace boomsim
