// boomsimd's intake: entries of new/ examined without following links (a whole job file is queued,
// links, FIFOs, oversized files and bad names go to bad/), and jobs/ rescanned for jobs to queue.
#include "server/daemon/intake.h"

#include <sys/stat.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <system_error>

#include "server/daemon/daemon_internal.h"
#include "server/daemon/queue.h"
#include "server/daemon/workers.h"
#include "server/job/job.h"

namespace boomsim::server::boomsimd {

namespace fs = std::filesystem;

Arrival examine_arrival(const std::string& name, const struct stat* st, bool announced, double age,
                        double settle_time) {
  const std::string id = name.ends_with(".toml") ? name.substr(0, name.size() - 5) : "";
  if (!st) return {Arrival::gone, "", ""};
  if (!valid_job_id(id)) return {Arrival::not_a_job, "", "its name is not ID.toml"};
  if (!S_ISREG(st->st_mode)) {
    return {Arrival::not_a_job, "",
            S_ISLNK(st->st_mode) ? "a symbolic link" : "not a regular file"};
  }
  if (static_cast<std::size_t>(st->st_size) > kMaxJobFileBytes) {
    return {Arrival::not_a_job, "",
            std::to_string(st->st_size) + " bytes, more than " + std::to_string(kMaxJobFileBytes)};
  }
  // A file written in place (not renamed in) must have settled: it may still be written.
  if (!announced && age < settle_time) return {Arrival::unsettled, "", ""};
  return {Arrival::job, id, ""};
}

void Intake::examine(const std::string& name, bool announced) {
  struct stat st {};
  const bool exists = lstat((d_.spool.incoming() / name).c_str(), &st) == 0;
  const double age = static_cast<double>(time(nullptr) - st.st_mtime);
  const Arrival arrival =
      examine_arrival(name, exists ? &st : nullptr, announced, age, d_.config.settle_time);
  if (arrival.kind == Arrival::not_a_job) quarantine(name, arrival.why);
  if (arrival.kind == Arrival::job) d_.queue().add(arrival.id, true);
}

void Intake::quarantine(const std::string& name, const std::string& why) {
  const fs::path to = d_.spool.bad() / (name + "." + std::to_string(++quarantined_));
  if (std::rename((d_.spool.incoming() / name).c_str(), to.c_str()) != 0) {
    std::error_code ec;
    fs::remove(d_.spool.incoming() / name, ec);
  }
  log(kWarning, "new/%s is not a job (%s): moved to %s", name.c_str(), why.c_str(), to.c_str());
}

void Intake::scan() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(d_.spool.incoming(), ec)) {
    examine(e.path().filename().string(), false);
  }
  rescan_jobs();
}

void Intake::rescan_jobs() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(d_.spool.jobs(), ec)) {
    const std::string id = e.path().filename().string();
    if (!valid_job_id(id) || d_.finished.count(id) || d_.workers().busy(id) ||
        d_.queue().contains(id) || !d_.adoptable(e.path())) {
      continue;
    }
    // Claimed but never started (a crash between the claim and the first status write): it
    // is queued again, or it would stay PENDING for ever.
    if (!fs::exists(e.path() / "status.json")) {
      if (fs::exists(e.path() / "job.toml") && !fs::exists(d_.spool.incoming() / (id + ".toml"))) {
        log(kInfo, "job %s: claimed but never started: queued", id.c_str());
        d_.queue().add(id, false);
      }
      continue;
    }
    auto s = d_.spool.status(id);
    if (!s) continue;
    if (s->state == JobState::unreadable) {
      // Left as it is, for a person to look at; logged once, not rescanned.
      log(kError, "job %s: %s; the job is left as it is", id.c_str(), s->message.c_str());
      d_.finished.insert(id);
    } else if (is_final(s->state)) {
      d_.finished.insert(id);
    } else if (s->state == JobState::pending && fs::exists(e.path() / "job.toml")) {
      d_.queue().add(id, false);
    }
  }
}

}  // namespace boomsim::server::boomsimd
