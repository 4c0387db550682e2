// boomsimd's queue: the pending jobs, oldest id (so first submitted) first, claimed from new/
// into jobs/ and started (a validator first) while worker slots are free.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "server/spool/spool.h"

namespace boomsim::server::boomsimd {

struct Daemon;

// The jobs waiting for a worker slot, in memory, ordered by id; fed by inotify renames and by
// full rescans. A job queued again keeps the place and the origin it was first queued with.
class PendingJobs {
 public:
  struct Entry {
    std::string id;
    bool from_new = false;  // still in new/: to be claimed before it starts
  };
  void add(const std::string& id, bool from_new) { ids_.emplace(id, from_new); }
  bool contains(const std::string& id) const { return ids_.count(id) != 0; }
  bool empty() const { return ids_.empty(); }
  // The oldest job, taken out of the queue; nullopt when none waits.
  std::optional<Entry> take();

 private:
  std::map<std::string, bool> ids_;  // ids to start, oldest first; true: still in new/
};

// job.toml, checked without following links: a regular file of bounded size.
bool is_bounded_regular_file(const std::filesystem::path& file);

class Queue {
 public:
  explicit Queue(Daemon& daemon) : d_(daemon) {}

  void add(const std::string& id, bool from_new) { pending_.add(id, from_new); }
  bool contains(const std::string& id) const { return pending_.contains(id); }
  // Starts queued jobs, oldest id first, while workers are free (never while stopping).
  void claim_jobs();
  // Claims new/ID.toml into jobs/ID/job.toml; nullopt when there is nothing (left) to claim.
  std::optional<JobStatus> claim(const std::string& id);

 private:
  void start(const std::string& id, bool from_new);
  // The bytes of a submitter's job file copied into a file of the daemon's (see claim).
  void take_over(const std::filesystem::path& folder, const JobStatus& s);

  Daemon& d_;
  PendingJobs pending_;
};

}  // namespace boomsim::server::boomsimd
