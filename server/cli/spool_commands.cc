// Client commands: files in the spool are the whole protocol (see spool.h); none needs the
// daemon to be running except for a job to make progress.
#include "server/cli/spool_commands.h"

#include <fcntl.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "render/figure_spec.h"
#include "server/base/atomic_file.h"
#include "server/base/command_line.h"
#include "server/base/exit_codes.h"
#include "server/job/job_file.h"
#include "server/job/validator.h"
#include "server/spool/spool.h"

namespace boomsim::server {
namespace fs = std::filesystem;
namespace {

Spool spool_of(const CommandLine& cl) {
  return Spool(cl.get("--spool") ? fs::path(*cl.get("--spool")) : default_spool());
}

std::string one_id(const CommandLine& cl, const char* usage) {
  if (cl.positional.size() != 1) throw UsageError{usage};
  if (!valid_job_id(cl.positional[0])) {
    throw UsageError{"'" + cl.positional[0] +
                     "' is not a job id (e.g. 20261214T183535.123456Z-3f9a1c)"};
  }
  return cl.positional[0];
}

// Whether the job is where a worker has it (its stage and progress mean something): a PENDING
// job is in no stage, whatever a stopped worker left in status.json.
bool in_a_stage(const JobStatus& s) {
  return (s.state == JobState::running || s.state == JobState::completing) && !s.stage.empty();
}

// The STAGE column: a finished job's final state, a running job's stage, nothing otherwise.
std::string stage_shown(const JobStatus& s) {
  if (is_final(s.state)) return to_string(s.state);
  return in_a_stage(s) ? printable(s.stage) : "";
}

std::string percent(const JobStatus& s) {
  if (!in_a_stage(s)) return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.0f%%", 100 * s.progress);
  return text;
}

// Columns as wide as their widest entry: names are never cut.
void print_table(const std::vector<JobStatus>& jobs) {
  struct Row {
    std::string id, name, owner, state, stage, done, attempts, message;
  };
  std::vector<Row> rows = {{"ID", "NAME", "OWNER", "STATE", "STAGE", "DONE", "TRY", "MESSAGE"}};
  for (const JobStatus& s : jobs) {
    // Whatever status.json says is escaped: it may carry text from a job file.
    rows.push_back({s.id, printable(s.name), user_name(s.owner), to_string(s.state), stage_shown(s),
                    percent(s), std::to_string(s.attempts),
                    printable(s.message.substr(0, s.message.find('\n')))});
  }
  std::array<std::size_t, 7> width{};
  for (const Row& r : rows) {
    const std::string* cells[] = {&r.id,    &r.name, &r.owner,   &r.state,
                                  &r.stage, &r.done, &r.attempts};
    for (std::size_t i = 0; i < 7; ++i) width[i] = std::max(width[i], cells[i]->size());
  }
  for (const Row& r : rows) {
    std::printf("%-*s  %-*s  %-*s  %-*s  %-*s  %*s  %*s  %s\n", static_cast<int>(width[0]),
                r.id.c_str(), static_cast<int>(width[1]), r.name.c_str(),
                static_cast<int>(width[2]), r.owner.c_str(), static_cast<int>(width[3]),
                r.state.c_str(), static_cast<int>(width[4]), r.stage.c_str(),
                static_cast<int>(width[5]), r.done.c_str(), static_cast<int>(width[6]),
                r.attempts.c_str(), r.message.c_str());
  }
}

// A spool no daemon serves still queues (it is a queue), but nothing will run: say so.
void warn_without_daemon(const Spool& spool) {
  if (spool.daemon_pid()) return;
  std::cerr << "boomsim: warning: no boomsimd holds " << spool.root().string()
            << " (none has written " << spool.heartbeat_file().filename().string()
            << " in the last " << kHeartbeatStale
            << " s): the job stays PENDING until one is started on this spool "
            << "(boomsimd --spool " << spool.root().string() << ")\n";
}

// Whether this user may not use the spool (to submit or cancel: `write`), after saying what is
// denied and why.
bool denied(const Spool& spool, bool write) {
  const auto problem = spool.access_problem(write);
  if (problem) std::cerr << "boomsim: " << *problem << "\n";
  return problem.has_value();
}

// "no job ID in SPOOL", or why this user cannot see it.
int no_job(const Spool& spool, const std::string& id) {
  if (!denied(spool, false))
    std::cerr << "boomsim: no job " << id << " in " << spool.root().string() << "\n";
  return kExitOther;
}

// A list of jobs as a table, or as a JSON array of status objects.
void print_jobs(const std::vector<JobStatus>& jobs, bool json) {
  if (json) {
    nlohmann::json all = nlohmann::json::array();
    for (const JobStatus& s : jobs) all.push_back(s.to_json());
    std::cout << all.dump(2) << "\n";
  } else {
    print_table(jobs);
  }
}

int exit_code_of(JobState state) {
  switch (state) {
    case JobState::completed:
      return kExitOk;
    case JobState::envelope:
      return kExitLeftEnvelope;
    case JobState::failed:
      return kExitJobFailed;
    case JobState::rejected:
      return kExitJobRejected;
    case JobState::cancelled:
      return kExitJobCancelled;
    case JobState::timeout:
      return kExitJobTimeout;
    default:
      return kExitOther;
  }
}

// `fetch ID PART` of a job whose results hold no PART: says so and lists what they hold, and
// makes no folder.
int nothing_to_fetch(const std::string& id, const std::string& what,
                     std::vector<std::string> present) {
  std::sort(present.begin(), present.end());
  std::cerr << "boomsim: " << id << " has no " << (what == "all" ? "result files" : what)
            << (what == "video" ? " (its job asked for none, or it was not written)" : "")
            << ": nothing fetched";
  if (present.empty()) {
    std::cerr << "; its results folder is empty\n";
    return kExitOther;
  }
  std::cerr << "; its results hold:";
  for (const std::string& name : present) std::cerr << " " << printable(name);
  std::cerr << " (fetch " << id << " all, or one of video, figures, report, csv)\n";
  return kExitOther;
}

}  // namespace

int command_submit(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--spool"}, {"--parsable", "--test-only"});
  if (cl.positional.size() != 1) {
    throw UsageError{"usage: boomsim submit JOB [--spool DIR] [--parsable] [--test-only]"};
  }
  auto loaded = load_job(cl.positional[0]);
  if (!loaded) {
    std::cerr << loaded.error();
    return kExitInvalidJob;
  }
  const Job* job = &loaded->job;
  if (cl.has("--test-only")) {
    std::cerr << "boomsim: " << cl.positional[0] << " is a valid job (\"" << job->name
              << "\"); nothing queued (--test-only)\n";
    return kExitOk;
  }
  const Spool spool = spool_of(cl);
  if (denied(spool, true)) return kExitOther;
  auto id = spool.submit(loaded->text);
  if (!id) {
    std::cerr << "boomsim: " << id.error() << "\n";
    return kExitOther;
  }
  warn_without_daemon(spool);
  if (cl.has("--parsable")) {
    std::cout << *id << "\n";
  } else {
    std::cout << "Submitted job " << *id << " (" << job->name << ") to " << spool.root().string()
              << "\n";
  }
  return kExitOk;
}

int command_status(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--spool"}, {"--json"});
  const Spool spool = spool_of(cl);
  if (auto is = spool.check_is_spool(); !is) {
    std::cerr << "boomsim: " << is.error() << "\n";
    return kExitOther;
  }
  if (cl.positional.empty()) {
    auto jobs = spool.list();
    if (!jobs) {
      std::cerr << "boomsim: " << jobs.error() << "\n";
      return kExitOther;
    }
    print_jobs(*jobs, cl.has("--json"));
    return kExitOk;
  }
  const std::string id = one_id(cl, "usage: boomsim status [ID] [--json] [--spool DIR]");
  auto s = spool.status(id);
  if (!s) return no_job(spool, id);
  if (cl.has("--json")) {
    std::cout << s->to_json().dump(2) << "\n";
  } else {
    print_table({*s});
  }
  return kExitOk;
}

int command_list(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--spool", "--state"}, {"--json"});
  if (!cl.positional.empty()) throw UsageError{"usage: boomsim list [--state S] [--json]"};
  std::optional<JobState> only;
  if (auto st = cl.get("--state")) {
    std::string upper = *st;  // states in any case: completed, Completed, COMPLETED
    for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    only = enum_from_name<JobState>(upper);
    if (!only) {
      throw UsageError{"--state: unknown state '" + *st +
                       "'; accepted: " + enum_name_list<JobState>(false)};
    }
  }
  const Spool spool = spool_of(cl);
  if (auto is = spool.check_is_spool(); !is) {
    std::cerr << "boomsim: " << is.error() << "\n";
    return kExitOther;
  }
  auto all = spool.list();
  if (!all) {
    std::cerr << "boomsim: " << all.error() << "\n";
    return kExitOther;
  }
  std::vector<JobStatus> jobs;
  for (const JobStatus& s : *all) {
    if (!only || s.state == *only) jobs.push_back(s);
  }
  print_jobs(jobs, cl.has("--json"));
  return kExitOk;
}

// Off a terminal (a log): every change of state, or of whether a daemon serves the spool, at
// once; the stage and its progress at most once a minute.
class WaitLog {
 public:
  void show(const std::string& state, const std::string& line) {
    const auto now = std::chrono::steady_clock::now();
    if (state == state_ && (line == line_ || now - printed_ < std::chrono::minutes(1))) return;
    std::fprintf(stderr, "%s %s\n", now_iso().c_str(), line.c_str());
    state_ = state;
    line_ = line;
    printed_ = now;
  }

 private:
  std::string state_, line_;
  std::chrono::steady_clock::time_point printed_;
};

int command_wait(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--spool", "--timeout"});
  const std::string id = one_id(cl, "usage: boomsim wait ID [--timeout S] [--spool DIR]");
  const double timeout = number_option(cl, "--timeout", 0, 1e9).value_or(-1);
  const Spool spool = spool_of(cl);
  const bool tty = isatty(STDERR_FILENO) == 1;
  const auto start = std::chrono::steady_clock::now();
  auto next_daemon_check = start;
  bool served = true;
  WaitLog log;
  while (true) {
    auto s = spool.status(id);
    if (!s) return no_job(spool, id);
    if (s->state == JobState::foreign) {
      std::cerr << "boomsim: " << printable(s->message) << "\n";
      return kExitOther;
    }
    const std::string where = in_a_stage(*s) ? printable(s->stage) + " " + percent(*s) : "";
    // Checked each second while the job is not finished: a daemon may start or stop meanwhile.
    if (!is_final(s->state) && std::chrono::steady_clock::now() >= next_daemon_check) {
      served = spool.daemon_pid().has_value();
      next_daemon_check = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    }
    const char* unserved = !served && !is_final(s->state) ? "  (no boomsimd holds this spool)" : "";
    if (tty) {
      const int width = 30, filled = static_cast<int>(width * s->progress);
      std::fprintf(stderr, "\r%-12s [%s%s] %s%s          ", to_string(s->state),
                   std::string(is_final(s->state) ? width : filled, '#').c_str(),
                   std::string(is_final(s->state) ? 0 : width - filled, '.').c_str(), where.c_str(),
                   unserved);
    } else {
      const std::string state = std::string(to_string(s->state)) + unserved;
      log.show(state,
               std::string(to_string(s->state)) + (where.empty() ? "" : "  " + where) + unserved);
    }
    if (is_final(s->state)) {
      if (tty) std::fprintf(stderr, "\n");
      std::cout << id << " " << to_string(s->state)
                << (s->message.empty() ? "" : ": " + printable(s->message)) << "\n";
      return exit_code_of(s->state);
    }
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (timeout >= 0 && waited >= timeout) {
      if (tty) std::fprintf(stderr, "\n");
      std::cerr << "boomsim: " << id << " is still " << to_string(s->state) << " after " << timeout
                << " s\n";
      return kExitWaitTimedOut;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

int command_cancel(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--spool"});
  const std::string id = one_id(cl, "usage: boomsim cancel ID [--spool DIR]");
  const Spool spool = spool_of(cl);
  auto s = spool.status(id);
  if (!s) return no_job(spool, id);
  if (is_final(s->state)) {
    std::cout << id << " is already " << to_string(s->state) << "; nothing to cancel\n";
    return kExitOk;
  }
  if (s->state == JobState::foreign) {
    std::cerr << "boomsim: cannot cancel " << id << ": " << printable(s->message) << "\n";
    return kExitOther;
  }
  // The daemon refuses a request from anyone else than those who may (its user owns the spool):
  // said here, not left to its log.
  struct stat root {};
  const long me = static_cast<long>(getuid());
  if (stat(spool.root().c_str(), &root) == 0 && !may_cancel_job(me, s->owner, root.st_uid)) {
    std::cerr << "boomsim: cannot cancel " << id << ": Permission denied: "
              << (s->owner >= 0 ? "it is " + user_name(s->owner) + "'s job (uid " +
                                      std::to_string(s->owner) + "), and only its owner"
                                : std::string("its owner is not known, and only boomsimd's user"))
              << " may cancel it (boomsimd refuses a request of " << user_name(me) << ")\n";
    return kExitOther;
  }
  if (denied(spool, true)) return kExitOther;
  if (auto r = spool.request_cancel(id); !r) {
    std::cerr << "boomsim: " << r.error() << "\n";
    return kExitOther;
  }
  std::cout << "cancel requested for " << id << " (" << to_string(s->state)
            << "); boomsimd stops it\n";
  return kExitOk;
}

int command_fetch(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--spool", "--out"}, {"--force"});
  if (cl.positional.empty() || cl.positional.size() > 2) {
    throw UsageError{
        "usage: boomsim fetch ID [--out DIR] [--force] [video|figures|report|csv|all]"};
  }
  const std::string id = cl.positional[0];
  if (!valid_job_id(id)) throw UsageError{"'" + id + "' is not a job id"};
  const std::string what = cl.positional.size() == 2 ? cl.positional[1] : "all";
  if (what != "video" && what != "figures" && what != "report" && what != "csv" && what != "all") {
    throw UsageError{"fetch: unknown part '" + what +
                     "'; accepted: video, figures, report, csv, all"};
  }
  const Spool spool = spool_of(cl);
  auto s = spool.status(id);
  if (!s) return no_job(spool, id);
  const fs::path results = spool.job_folder(id) / "results";
  const bool has_results = s->state == JobState::completed || s->state == JobState::envelope;
  if (!has_results || !fs::is_directory(results)) {
    std::cerr << "boomsim: " << id << " is " << to_string(s->state) << ": no results to fetch\n";
    return kExitOther;
  }
  auto wanted = [&](const std::string& name) {
    const bool video = name == "video.mp4" || name.rfind("still_", 0) == 0;
    const fs::path file(name);
    const bool figure =
        (file.extension() == ".png" || file.extension() == ".svg") &&
        std::any_of(render::figure_catalogue().begin(), render::figure_catalogue().end(),
                    [&](const auto& f) { return f.name == file.stem().string(); });
    if (what == "all") return true;
    if (what == "video") return video;
    if (what == "figures") return figure;
    if (what == "csv") return name.ends_with(".csv") || name.ends_with(".csv-metadata.json");
    return name == "report.html" || video;  // the report links the video and its poster
  };
  // Listed before DIR is made: results that cannot be read leave nothing behind. Links are
  // followed in neither direction: one in results/ is skipped (and refused when it appears
  // between the listing and the copy), one planted in DIR is replaced by the file.
  std::vector<fs::path> files;
  std::vector<std::string> present, skipped;  // every result file; the links, not followed
  std::error_code ec;
  for (fs::directory_iterator e(results, ec), end; !ec && e != end; e.increment(ec)) {
    const std::string name = e->path().filename().string();
    const bool regular = e->symlink_status().type() == fs::file_type::regular;
    if (regular) present.push_back(name);
    if (!regular && wanted(name)) skipped.push_back(name);
    if (regular && wanted(name)) files.push_back(e->path());
  }
  if (ec) {
    std::cerr << "boomsim: cannot fetch " << id << ": cannot read " << results.string() << ": "
              << ec.message();
    if (ec == std::errc::permission_denied && s->owner != static_cast<long>(getuid())) {
      std::cerr << ": it is " << user_name(s->owner) << "'s job, and a shared spool shows a "
                << "job's results to its owner only (to its whole group with share_results)";
    }
    std::cerr << "\n";
    return kExitOther;
  }
  for (const std::string& name : skipped) {
    std::cerr << "boomsim: skipped " << printable(name)
              << ": not a regular file in the results (a link is not followed)\n";
  }
  if (files.empty()) return nothing_to_fetch(id, what, present);
  const fs::path out = cl.get("--out") ? fs::path(*cl.get("--out")) : fs::path(id);
  // DIR (or the default ./ID) a link someone planted: refused, or with --force replaced.
  if (auto made = make_output_folder(out, cl.has("--force")); !made) {
    std::cerr << "boomsim: " << made.error() << "\n";
    return kExitOther;
  }
  int copied = 0;
  for (const fs::path& file : files) {
    const std::string name = file.filename().string();
    if (auto c = copy_file_atomically(file, out / name, Durability::data); !c) {
      std::cerr << "boomsim: cannot fetch " << name << ": " << c.error() << "\n";
      return kExitOther;
    }
    ++copied;
  }
  if (auto synced = fsync_folder(out); !synced) {
    std::cerr << "boomsim: " << synced.error() << "\n";
    return kExitOther;
  }
  std::cout << "fetched " << copied << " files of " << id << " into " << out.string() << "\n";
  return copied ? kExitOk : kExitOther;
}

int command_logs(const std::vector<std::string>& args) {
  const CommandLine cl = parse_command_line(args, {"--spool"});
  const std::string id = one_id(cl, "usage: boomsim logs ID [--spool DIR]");
  const Spool spool = spool_of(cl);
  const auto s = spool.status(id);
  if (!s) return no_job(spool, id);
  // Opened without following links (a worker.log linked to a secret is not printed), and with
  // control characters escaped, line by line.
  for (const char* name : {"events.log", "worker.log"}) {
    std::cout << "== " << name << "\n";
    const fs::path file = spool.job_folder(id) / name;
    const int fd = open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    struct stat st {};
    if (fd < 0 && errno == EACCES) {
      std::cout << "(cannot read " << name << ": Permission denied: it is " << user_name(s->owner)
                << "'s job, and a shared spool shows a job's " << name << " to its owner only)\n";
      continue;
    }
    if (fd < 0 || fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      if (fd >= 0 || errno != ENOENT) std::cout << "(not a regular file: not shown)\n";
      if (fd >= 0) close(fd);
      continue;
    }
    std::string pending;
    char buffer[1 << 16];
    for (ssize_t n; (n = read(fd, buffer, sizeof buffer)) > 0;) {
      pending.append(buffer, static_cast<std::size_t>(n));
      for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
        std::cout << printable(std::string_view(pending).substr(0, nl)) << "\n";
        pending.erase(0, nl + 1);
      }
    }
    if (!pending.empty()) std::cout << printable(pending) << "\n";
    close(fd);
  }
  return kExitOk;
}

}  // namespace boomsim::server
