// boomsimd's intake: each entry of new/ is examined (a complete job file is queued, anything else
// is moved to bad/), and full rescans find the jobs of jobs/ that were put back to PENDING.
#pragma once

#include <sys/stat.h>

#include <string>

namespace boomsim::server::boomsimd {

struct Daemon;

// What an entry of new/ is.
struct Arrival {
  enum Kind {
    gone,       // no longer there
    not_a_job,  // to be moved to bad/, for `why`
    unsettled,  // written in place and changed too recently: it may still be written
    job,        // a complete job file: job `id` is queued
  };
  Kind kind = gone;
  std::string id;   // job
  std::string why;  // not_a_job
};

// Examines entry `name` of new/ from its lstat (`st`, null when it is gone). `announced`: inotify
// saw it renamed in (the maildir hand-over), so it is complete; otherwise it must be left for
// `settle_time` s first (`age`: seconds since it was last modified).
Arrival examine_arrival(const std::string& name, const struct stat* st, bool announced, double age,
                        double settle_time);

class Intake {
 public:
  explicit Intake(Daemon& daemon) : d_(daemon) {}

  // An entry of new/: queued if it is a job file that is complete, moved aside if it is not a
  // job. `announced`: inotify saw it renamed in (the maildir hand-over).
  void examine(const std::string& name, bool announced);
  // The full scan (at start, periodically, after an inotify overflow): new/, and jobs/ for jobs
  // put back to PENDING. Jobs known to be finished are not read again.
  void scan();
  // Moves a non-job entry of new/ aside (into bad/, logged with `why`), so that it is neither run
  // nor seen again.
  void quarantine(const std::string& name, const std::string& why);

 private:
  void rescan_jobs();

  Daemon& d_;
  long quarantined_ = 0;
};

}  // namespace boomsim::server::boomsimd
