// Spool: the on-disk protocol between clients and boomsimd.
#include "server/spool/spool.h"

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <sstream>
#include <type_traits>

#include "server/base/atomic_file.h"
#include "server/base/text.h"

namespace boomsim::server {
namespace fs = std::filesystem;

namespace {

std::string iso(std::chrono::system_clock::time_point t, int digits) {
  const auto us =
      std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(us / 1000000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char out[64];
  if (digits == 6) {
    std::snprintf(out, sizeof out, "%04d%02d%02dT%02d%02d%02d.%06lldZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<long long>(us % 1000000));
  } else {
    std::snprintf(out, sizeof out, "%04d-%02d-%02dT%02d:%02d:%02d.%03lldZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<long long>(us % 1000000 / 1000));
  }
  return out;
}

// status.json parsed, read without following a link; the error says why it cannot be (missing,
// unreadable, a link, not JSON).
tl::expected<nlohmann::json, std::string> read_json_file(const fs::path& file) {
  auto text = read_whole_file(file, /*follow_links=*/false, 1 << 20);
  if (!text) return tl::unexpected(text.error());
  try {
    return nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    return tl::unexpected(file.filename().string() + " is not valid JSON: " + e.what());
  }
}

std::string job_name_in(const fs::path& file) {
  auto text = read_whole_file(file, /*follow_links=*/false, 1 << 20);
  std::istringstream in(text ? *text : std::string());
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("name", 0) == 0) {
      const auto a = line.find('"'), b = line.rfind('"');
      if (a != std::string::npos && b > a) return line.substr(a + 1, b - a - 1);
    }
    if (!line.empty() && line[0] == '[') break;
  }
  return "paper";
}

// A jobs/ID that boomsimd would not adopt (it is not a folder of the user the spool's jobs/
// belongs to, the daemon's): FOREIGN, saying what it is, never PENDING for ever.
std::optional<JobStatus> foreign_job_folder(const Spool& spool, const std::string& id) {
  struct stat jobs {
  }, folder{};
  if (lstat(spool.jobs().c_str(), &jobs) != 0 || lstat(spool.job_folder(id).c_str(), &folder) != 0)
    return std::nullopt;
  std::string what;
  if (S_ISLNK(folder.st_mode)) {
    what = "a symbolic link";
  } else if (!S_ISDIR(folder.st_mode)) {
    what = "not a folder";
  } else if (folder.st_uid != jobs.st_uid) {
    what = "a folder of uid " + std::to_string(folder.st_uid) + " (" + user_name(folder.st_uid) +
           "), not of jobs/'s owner and boomsimd's (uid " + std::to_string(jobs.st_uid) + ", " +
           user_name(jobs.st_uid) + ")";
  } else {
    return std::nullopt;
  }
  JobStatus s;
  s.id = id;
  s.name = "-";
  s.owner = folder.st_uid;
  s.state = JobState::foreign;
  s.message =
      "jobs/" + id + " is " + what +
      ": not a job folder boomsimd made, so it never runs (remove it; submit the job again)";
  s.submitted = submitted_time(id);
  return s;
}

}  // namespace

bool is_final(JobState s) {
  return s == JobState::completed || s == JobState::envelope || s == JobState::failed ||
         s == JobState::cancelled || s == JobState::timeout || s == JobState::rejected;
}

nlohmann::json JobStatus::to_json() const {
  nlohmann::json j = {{"id", id},
                      {"name", name},
                      {"state", to_string(state)},
                      {"stage", stage},
                      {"progress", progress},
                      {"attempts", attempts},
                      {"requeues", requeues},
                      {"lost", lost},
                      {"owner", owner},
                      {"exit_code", exit_code ? nlohmann::json(*exit_code) : nullptr},
                      {"signal", signal ? nlohmann::json(*signal) : nullptr},
                      {"message", message},
                      {"submitted", submitted},
                      {"started", started.empty() ? nlohmann::json() : nlohmann::json(started)},
                      {"finished", finished.empty() ? nlohmann::json() : nlohmann::json(finished)},
                      {"worker_pid", worker_pid},
                      {"worker_start", worker_start}};
  return j;
}

tl::expected<JobStatus, std::string> JobStatus::from_json(const nlohmann::json& j) {
  if (!j.is_object()) return tl::unexpected(std::string("status.json: expected an object"));
  std::string problem;
  auto wrong = [&](const char* key, const char* expected) {
    if (problem.empty()) problem = std::string("status.json: ") + key + ": expected " + expected;
  };
  auto str = [&](const char* key, bool nullable = false) {
    if (!j.contains(key) || (nullable && j[key].is_null())) return std::string();
    if (!j[key].is_string()) wrong(key, "a string");
    return j[key].is_string() ? j[key].get<std::string>() : std::string();
  };
  auto integer = [&](const char* key, auto& out) {
    using T = std::decay_t<decltype(out)>;
    if (!j.contains(key)) return;
    const auto& v = j[key];
    if (!v.is_number_integer() || (std::is_unsigned_v<T> && v.get<long long>() < 0)) {
      wrong(key, "an integer");
      return;
    }
    out = v.get<T>();
  };
  auto optional_int = [&](const char* key, std::optional<int>& out) {
    if (!j.contains(key) || j[key].is_null()) return;
    int v = 0;
    integer(key, v);
    out = v;
  };
  JobStatus s;
  s.id = str("id");
  s.name = str("name");
  const std::string state =
      j.contains("state") && j["state"].is_string() ? j["state"].get<std::string>() : "";
  if (auto known = enum_from_name<JobState>(state);
      known && *known != JobState::unreadable && *known != JobState::foreign) {
    s.state = *known;
  } else {
    wrong("state",
          "one of PENDING, RUNNING, COMPLETING, COMPLETED, FAILED, CANCELLED, TIMEOUT, "
          "REJECTED");
  }
  s.stage = str("stage");
  if (j.contains("progress")) {
    if (j["progress"].is_number())
      s.progress = j["progress"].get<double>();
    else
      wrong("progress", "a number");
  }
  integer("attempts", s.attempts);
  integer("requeues", s.requeues);
  integer("lost", s.lost);
  integer("owner", s.owner);
  optional_int("exit_code", s.exit_code);
  optional_int("signal", s.signal);
  s.message = str("message");
  s.submitted = str("submitted");
  s.started = str("started", true);
  s.finished = str("finished", true);
  integer("worker_pid", s.worker_pid);
  integer("worker_start", s.worker_start);
  if (!problem.empty()) return tl::unexpected(problem);
  return s;
}

tl::expected<void, std::string> Spool::create(const SpoolAccess& access) const {
  struct Folder {
    fs::path path;
    mode_t mode;
  };
  const Folder folders[] = {{root_, 02750},
                            {tmp(), 03770},
                            {incoming(), 03770},
                            {jobs(), 02750},
                            {cancel_requests(), 03770},
                            {bad(), 0700}};
  for (const Folder& f : folders) {
    if (mkdir(f.path.c_str(), 0700) != 0 && errno != EEXIST) {
      std::string why = errno_text("cannot create " + f.path.string());
      if (errno == EACCES) why += " (a shared spool takes jobs from the members of its group)";
      return tl::unexpected(why);
    }
    if (!access.shared()) continue;
    // Through a descriptor opened without following a link: a link here is never changed.
    const int fd = open(f.path.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0 || fchown(fd, static_cast<uid_t>(-1), static_cast<gid_t>(access.group)) != 0 ||
        fchmod(fd, f.mode) != 0) {
      char mode[16];
      std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(f.mode));
      std::string why = errno_text("cannot give " + f.path.string() + " to group " +
                                   std::to_string(access.group) + " with mode " + mode);
      if (fd >= 0) close(fd);
      return tl::unexpected(why);
    }
    close(fd);
  }
  return {};
}

tl::expected<std::string, std::string> Spool::submit(const std::string& text) const {
  if (auto c = create(); !c) return tl::unexpected(c.error());
  for (int attempt = 0; attempt < 16; ++attempt) {
    const std::string id = new_job_id();
    const fs::path temp = tmp() / (id + ".toml"), target = incoming() / (id + ".toml");
    // 0640: in a shared spool the file's group is the spool's (set-group-id tmp/), so that the
    // daemon's user can read it; a private spool's folders are 0700.
    const int fd = open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0640);
    if (fd < 0) {
      if (errno == EEXIST) continue;
      return tl::unexpected(errno_text("cannot create " + temp.string()));
    }
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = write(fd, text.data() + done, text.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    const bool ok = done == text.size() && fsync(fd) == 0;
    close(fd);
    if (!ok) {
      unlink(temp.c_str());
      return tl::unexpected(errno_text("cannot write " + temp.string()));
    }
    // The id must never have been used: no job folder, and new/ must not hold it (no replace).
    if (fs::exists(job_folder(id)) ||
        renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) != 0) {
      unlink(temp.c_str());
      if (errno == EEXIST || fs::exists(job_folder(id))) continue;
      return tl::unexpected(errno_text("cannot queue " + target.string()));
    }
    // Queued: the name is in new/; a failed folder sync is reported, the job stays queued.
    if (auto synced = fsync_folder(incoming()); !synced) return tl::unexpected(synced.error());
    return id;
  }
  return tl::unexpected(std::string("could not find an unused job id"));
}

std::optional<JobStatus> Spool::status(const std::string& id) const {
  if (!valid_job_id(id)) return std::nullopt;
  if (auto foreign = foreign_job_folder(*this, id)) return foreign;
  const fs::path file = job_folder(id) / "status.json";
  std::error_code ec;
  if (fs::symlink_status(file, ec).type() != fs::file_type::not_found) {
    auto parsed = read_json_file(file).and_then(JobStatus::from_json);
    if (parsed) return *parsed;
    JobStatus broken;
    broken.id = id;
    broken.name = job_name_in(job_folder(id) / "job.toml");
    broken.state = JobState::unreadable;
    broken.message = parsed.error();
    broken.submitted = submitted_time(id);
    return broken;
  }
  const fs::path queued = incoming() / (id + ".toml");
  if (fs::exists(queued, ec) || fs::exists(job_folder(id), ec)) {
    JobStatus s;
    s.id = id;
    const fs::path job_file = fs::exists(queued) ? queued : job_folder(id) / "job.toml";
    s.name = job_name_in(job_file);
    s.submitted = submitted_time(id);
    // Not claimed yet: the job is whoever wrote the file's (as the daemon records at the claim).
    if (struct stat st{}; lstat(job_file.c_str(), &st) == 0) s.owner = st.st_uid;
    return s;
  }
  return std::nullopt;
}

tl::expected<std::vector<JobStatus>, std::string> Spool::list() const {
  std::vector<std::string> ids;
  for (const fs::path& folder : {jobs(), incoming()}) {
    std::error_code ec;
    fs::directory_iterator entries(folder, ec);
    // A spool not made yet has no jobs; one that cannot be read is an error, never an empty list.
    if (ec && ec != std::errc::no_such_file_or_directory) {
      return tl::unexpected("cannot read " + folder.string() + ": " + ec.message() +
                            (ec == std::errc::permission_denied
                                 ? " (a shared spool shows its jobs to the members of its group)"
                                 : ""));
    }
    for (const auto& e : entries) {
      std::string name = e.path().filename().string();
      if (folder == incoming()) {
        if (!name.ends_with(".toml")) continue;
        name.resize(name.size() - 5);
      }
      if (valid_job_id(name)) ids.push_back(name);
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<JobStatus> out;
  for (const std::string& id : ids) {
    if (auto s = status(id)) out.push_back(*s);
  }
  return out;
}

tl::expected<void, std::string> Spool::check_is_spool() const {
  struct stat st {};
  if (stat(root_.c_str(), &st) != 0) {
    return tl::unexpected(errno_text("no spool at " + root_.string()) +
                          " (boomsimd makes it when it starts, submit when it queues a job)");
  }
  if (!S_ISDIR(st.st_mode)) return tl::unexpected(root_.string() + " is not a folder, not a spool");
  struct stat sub {};
  const bool has_new = stat(incoming().c_str(), &sub) == 0 && S_ISDIR(sub.st_mode);
  const int new_errno = has_new ? 0 : errno;
  const bool has_jobs = stat(jobs().c_str(), &sub) == 0 && S_ISDIR(sub.st_mode);
  // A shared spool that this user may not read is a spool: list() says why it cannot be read.
  if (!has_new && !has_jobs && (new_errno == EACCES || errno == EACCES)) return {};
  if (!has_new && !has_jobs) {
    return tl::unexpected(root_.string() +
                          " is not a boomsim spool: it holds neither new/ nor jobs/ (give the "
                          "spool with --spool DIR or $BOOMSIM_SPOOL)");
  }
  return {};
}

std::optional<long> Spool::daemon_pid() const {
  // Not the lock: it is the daemon's (0600: a member who could open it could flock it and keep a
  // daemon from starting), and /proc/locks names a lock by its file system's device, which is
  // not the one stat() gives on btrfs subvolumes, nor shows the locks of NFS's other clients.
  struct stat st {};
  if (lstat(heartbeat_file().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  const double age = std::difftime(std::time(nullptr), st.st_mtime);
  if (age > kHeartbeatStale || age < -kHeartbeatStale) return std::nullopt;
  auto text = read_whole_file(heartbeat_file(), /*follow_links=*/false, 64);
  if (!text) return std::nullopt;
  const auto pid = parse_integer(text->substr(0, text->find('\n')), 1, 1L << 30);
  // A daemon killed without stopping leaves its last heartbeat: its pid is gone (another user's
  // process that exists answers EPERM).
  if (!pid || (kill(static_cast<pid_t>(*pid), 0) != 0 && errno == ESRCH)) return std::nullopt;
  return *pid;
}

tl::expected<void, std::string> Spool::beat(FileMode mode) const {
  return write_file_atomically(heartbeat_file(), std::to_string(getpid()) + "\n", Durability::none,
                               mode);
}

std::optional<std::string> Spool::access_problem(bool write) const {
  struct stat st {};
  if (stat(root_.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return std::nullopt;
  std::string denied;
  if (access(root_.c_str(), R_OK | X_OK) != 0 && errno == EACCES) {
    denied = root_.string();
  } else if (write) {
    for (const fs::path& folder : {tmp(), incoming(), cancel_requests()}) {
      if (access(folder.c_str(), W_OK | X_OK) != 0 && errno == EACCES) {
        denied = folder.string();
        break;
      }
    }
  }
  if (denied.empty()) return std::nullopt;
  const std::string who =
      user_name(static_cast<long>(getuid())) + " (uid " + std::to_string(getuid()) + ")";
  char mode[8];
  std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
  std::string why = denied + ": Permission denied: " + root_.string();
  if (st.st_mode & S_IRWXG) {
    why += " is a shared spool of group " + group_name(static_cast<long>(st.st_gid)) + " (mode " +
           mode + "), and " + who + " is not a member: only its members may " +
           (write ? "submit and cancel jobs" : "see its jobs") +
           " (its administrator adds one with `adduser USER " +
           group_name(static_cast<long>(st.st_gid)) + "`)";
  } else {
    why += " is the private spool of " + user_name(static_cast<long>(st.st_uid)) + " (mode " +
           mode + "): " + who + " may not use it";
  }
  return why;
}

tl::expected<void, std::string> Spool::request_cancel(const std::string& id) const {
  if (auto c = create(); !c) return tl::unexpected(c.error());
  const fs::path request = cancel_requests() / id;
  const int fd = open(request.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0) return tl::unexpected(errno_text("cannot create " + request.string()));
  close(fd);
  return {};
}

bool may_cancel_job(long asker, long owner, long daemon_user) {
  return asker == 0 || asker == daemon_user || (owner >= 0 && asker == owner);
}

std::string user_name(long uid) {
  if (uid < 0) return "-";
  passwd entry{}, *found = nullptr;
  char buffer[4096];
  if (getpwuid_r(static_cast<uid_t>(uid), &entry, buffer, sizeof buffer, &found) == 0 && found) {
    return printable(found->pw_name);
  }
  return std::to_string(uid);
}

std::string group_name(long gid) {
  group entry{}, *found = nullptr;
  char buffer[4096];
  if (getgrgid_r(static_cast<gid_t>(gid), &entry, buffer, sizeof buffer, &found) == 0 && found) {
    return printable(found->gr_name);
  }
  return std::to_string(gid);
}

std::string new_job_id() {
  static std::mt19937_64 random{std::random_device{}()};
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "-%06llx",
                static_cast<unsigned long long>(random() & 0xffffff));
  return iso(std::chrono::system_clock::now(), 6) + suffix;
}

bool valid_job_id(const std::string& id) {
  // 20261214T183535.123456Z-3f9a1c
  if (id.size() != 30 || id[8] != 'T' || id[15] != '.' || id[22] != 'Z' || id[23] != '-') {
    return false;
  }
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (i == 8 || i == 15 || i == 22 || i == 23) continue;
    const char c = id[i];
    const bool hex = std::isdigit(static_cast<unsigned char>(c)) || (c >= 'a' && c <= 'f');
    if (i < 23 ? !std::isdigit(static_cast<unsigned char>(c)) : !hex) return false;
  }
  return true;
}

std::string submitted_time(const std::string& id) {
  if (!valid_job_id(id)) return "";
  return id.substr(0, 4) + "-" + id.substr(4, 2) + "-" + id.substr(6, 2) + "T" + id.substr(9, 2) +
         ":" + id.substr(11, 2) + ":" + id.substr(13, 2) + "." + id.substr(16, 3) + "Z";
}

std::string now_iso() {
  return iso(std::chrono::system_clock::now(), 3);
}

tl::expected<void, std::string> write_status(const fs::path& job_folder, const JobStatus& status,
                                             bool durable, FileMode mode) {
  return write_file_atomically(job_folder / "status.json", status.to_json().dump(2) + "\n",
                               durable ? Durability::full : Durability::none, mode);
}

tl::expected<void, std::string> append_event(const fs::path& job_folder, const std::string& event,
                                             bool durable, FileMode mode) {
  const fs::path log = job_folder / "events.log";
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | O_NOFOLLOW,
                      mode == FileMode::group_read ? 0640 : 0600);
  if (fd < 0) return tl::unexpected(errno_text("cannot open " + log.string()));
  const std::string line = now_iso() + " " + event + "\n";
  const bool ok = write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) &&
                  (!durable || fdatasync(fd) == 0);
  const int error = errno;
  close(fd);
  errno = error;
  if (!ok) return tl::unexpected(errno_text("cannot append to " + log.string()));
  return {};
}

fs::path default_spool() {
  if (const char* s = std::getenv("BOOMSIM_SPOOL"); s && *s) return s;
  if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x)
    return fs::path(x) / "boomsim" / "spool";
  const char* home = std::getenv("HOME");
  return fs::path(home && *home ? home : "/tmp") / ".local" / "state" / "boomsim" / "spool";
}

}  // namespace boomsim::server
