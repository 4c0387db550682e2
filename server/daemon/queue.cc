// boomsimd's queue: pending jobs in id order, each claimed from new/ (renamed into its job folder)
// and started by handing its job file to a validator, while worker slots are free.
#include "server/daemon/queue.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "server/base/atomic_file.h"
#include "server/daemon/daemon_internal.h"
#include "server/daemon/intake.h"
#include "server/daemon/validation.h"
#include "server/daemon/workers.h"
#include "server/job/job.h"

namespace boomsim::server::boomsimd {

namespace fs = std::filesystem;

std::optional<PendingJobs::Entry> PendingJobs::take() {
  if (ids_.empty()) return std::nullopt;
  Entry oldest{ids_.begin()->first, ids_.begin()->second};
  ids_.erase(ids_.begin());
  return oldest;
}

bool is_bounded_regular_file(const fs::path& file) {
  struct stat st {};
  return lstat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
         static_cast<std::size_t>(st.st_size) <= kMaxJobFileBytes;
}

void Queue::claim_jobs() {
  while (!d_.stopping && d_.workers().in_use() < d_.config.workers && !pending_.empty()) {
    const auto [id, from_new] = *pending_.take();
    start(id, from_new);
  }
}

// Claims new/ID.toml: renamed into jobs/ID/job.toml (atomic: one winner, never half a file).
// Its owner is the uid of the file renamed. In a shared spool the file is the submitter's, who
// could change it after it was validated: its bytes are copied into a file of the daemon's,
// after a durable first status that records the owner. nullopt when there is nothing (left) to
// claim.
std::optional<JobStatus> Queue::claim(const std::string& id) {
  const fs::path folder = d_.spool.job_folder(id), source = d_.spool.incoming() / (id + ".toml");
  const fs::path job_file = folder / "job.toml";
  if (mkdir(folder.c_str(), 0700) != 0 && errno != EEXIST) {
    log(kError, "job %s: cannot create %s: %s", id.c_str(), folder.c_str(), std::strerror(errno));
    return std::nullopt;
  }
  // new/ID.toml of an id that jobs/ holds (never a client's: it checks that the id is unused) is
  // not that job: moved aside once, not tried again at every rescan.
  if (!d_.adoptable(folder)) {
    d_.intake().quarantine(id + ".toml", "jobs/" + id + " is not a job folder of this daemon's");
    return std::nullopt;
  }
  // A shared spool's job folder: the group may read its status and events (2750; set-group-id,
  // so that what is made in it belongs to the spool's group).
  if (d_.config.access.shared() && chmod(folder.c_str(), 02750) != 0) {
    log(kError, "job %s: cannot set the mode of %s: %s", id.c_str(), folder.c_str(),
        std::strerror(errno));
  }
  if (renameat2(AT_FDCWD, source.c_str(), AT_FDCWD, job_file.c_str(), RENAME_NOREPLACE) != 0) {
    if (errno == EEXIST) {
      d_.intake().quarantine(id + ".toml", "job " + id + " exists already (jobs/" + id + ")");
    } else if (errno != ENOENT) {  // gone: claimed as cancelled, or taken out of new/ by hand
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
  if (S_ISREG(st.st_mode) && st.st_uid != geteuid()) take_over(folder, s);
  d_.event(folder, id,
           "submit (submitted " + s.submitted + " by uid " + std::to_string(s.owner) + ")");
  return s;
}

void Queue::take_over(const fs::path& folder, const JobStatus& s) {
  const fs::path job_file = folder / "job.toml";
  if (auto w = write_status(folder, s, true, d_.config.access.state_mode()); !w) {
    log(kError, "job %s: %s", s.id.c_str(), w.error().c_str());
  }
  auto text = read_whole_file(job_file, /*follow_links=*/false, kMaxJobFileBytes);
  if (text) {
    if (auto w =
            write_file_atomically(job_file, *text, Durability::data, d_.config.access.state_mode());
        !w) {
      log(kError, "job %s: %s", s.id.c_str(), w.error().c_str());
    }
  }  // else left for start() to reject as not a readable regular file
}

void Queue::start(const std::string& id, bool from_new) {
  const fs::path folder = d_.spool.job_folder(id);
  JobStatus s;
  if (from_new) {
    auto claimed = claim(id);
    if (!claimed) return;
    s = *claimed;
  } else {
    if (!d_.adoptable(folder)) return;
    auto known = d_.spool.status(id);
    if (!known || known->state != JobState::pending) return;  // cancelled meanwhile
    s = *known;
    // Claimed before a crash that lost the first status: the owner is job.toml's.
    struct stat st {};
    if (s.owner < 0 && lstat((folder / "job.toml").c_str(), &st) == 0) s.owner = st.st_uid;
  }
  if (!is_bounded_regular_file(folder / "job.toml")) {
    d_.finish(folder, s, JobState::rejected, "job.toml is not a readable regular file");
    return;
  }
  // Never parsed here: a child validates it, and the job goes on when that child ends
  // (validated()). Meanwhile the loop serves everything else; the child holds a worker slot.
  if (auto started = start_validation(d_, folder, s); !started) {
    d_.finish(folder, s, JobState::rejected, "job.toml could not be validated: " + started.error());
  }
}

}  // namespace boomsim::server::boomsimd
