// Runs real boomsimd processes on real spools: a batch of jobs, kill -9 of the daemon and of a
// worker, invalid and hostile entries in new/, a second daemon, cancellation, SIGTERM, and a full
// disk (a 1 MiB tmpfs). Every test is bounded in time.
#include <fcntl.h>
#include <grp.h>
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/base/exit_codes.h"
#include "server/spool/spool.h"
#include "tests/shared_spool.h"
#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A job that does almost nothing: a short simulation, its CSV and a three-frame video.
const char* kTinyJob =
    "name = \"tiny\"\noutputs = [\"csv\", \"video\"]\n[simulation]\nduration = 0.3\n"
    "[video]\nwidth = 96\nheight = 64\nfps = 10\nstills = [0.0]\n";
// A job that runs for seconds (600 small frames), to be caught while RUNNING.
const char* kLongJob =
    "name = \"long\"\noutputs = [\"video\"]\n[simulation]\nduration = 20\n"
    "[video]\nwidth = 320\nheight = 240\nfps = 30\nstills = []\nantialias = \"msaa4\"\n";

// A shared spool's group, two of its members and a user outside it (the tests that act as them
// need root).
constexpr gid_t kGroup = 4242;
constexpr uid_t kAlice = 12345, kBob = 12346, kEve = 12347;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Daemon : public ::testing::Test {
 protected:
  testing::TempFolder folder;
  fs::path spool_dir = folder.path / "spool";
  pid_t daemon = 0;
  int daemon_count = 0;

  void TearDown() override { stop(SIGKILL); }

  Spool spool() const { return Spool(spool_dir); }

  // The daemon's config: quick rescans and settling for the tests, no memory limit (the
  // sanitizer build's workers reserve terabytes of shadow address space), then `extra` (whose
  // keys replace the defaults').
  fs::path config(const std::string& extra = "") {
    const fs::path c = folder.path / "boomsimd.toml";
    std::ofstream out(c);
    for (const char* line : {"workers = 2", "rescan_interval = 0.2", "settle_time = 0.3",
                             "cancel_grace = 1", "max_pixels = 921600", "memory_mib = 0"}) {
      const std::string key = std::string(line).substr(0, std::string(line).find(' '));
      if (extra.find(key + " =") == std::string::npos) out << line << "\n";
    }
    out << extra;
    return c;
  }

  std::string notify_socket;  // NOTIFY_SOCKET for the daemons started, when set

  pid_t start(const fs::path& config_file, const std::vector<std::string>& more = {}) {
    const fs::path log = folder.path / ("boomsimd-" + std::to_string(++daemon_count) + ".log");
    const pid_t pid = fork();
    if (pid == 0) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      dup2(fd, STDERR_FILENO);
      if (!notify_socket.empty()) setenv("NOTIFY_SOCKET", notify_socket.c_str(), 1);
      std::vector<std::string> words = {BOOMSIMD_BINARY, "--spool", spool_dir.string(), "--config",
                                        config_file.string()};
      words.insert(words.end(), more.begin(), more.end());
      std::vector<char*> argv;
      for (std::string& w : words) argv.push_back(w.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    // Ready once the lock file names it.
    for (int i = 0; i < 300; ++i) {
      if (read(spool_dir / "boomsimd.lock") == std::to_string(pid) + "\n") break;
      std::this_thread::sleep_for(10ms);
    }
    return pid;
  }
  void run_daemon(const std::string& extra = "") { daemon = start(config(extra)); }

  // A daemon serving the spool for group kGroup, with FOLDER/tiny.toml and FOLDER/long.toml that
  // everybody may read.
  void serve_shared_spool() {
    fs::permissions(folder.path, fs::perms::owner_all | fs::perms::group_read |
                                     fs::perms::group_exec | fs::perms::others_read |
                                     fs::perms::others_exec);
    run_daemon("group = " + std::to_string(kGroup) + "\n");
    ASSERT_TRUE(alive());
    ASSERT_NO_FATAL_FAILURE(testing::expect_shared_spool_folders(spool_dir, kGroup));
    const fs::path job = folder.path / "tiny.toml", long_job = folder.path / "long.toml";
    std::ofstream(job) << kTinyJob;
    std::ofstream(long_job) << kLongJob;
    for (const fs::path& f : {job, long_job})
      fs::permissions(f, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                             fs::perms::others_read);
  }

  int stop(int sig) {
    if (!daemon) return -1;
    kill(daemon, sig);
    int status = 0;
    waitpid(daemon, &status, 0);
    daemon = 0;
    return status;
  }

  std::string submit(const std::string& text) {
    auto id = spool().submit(text);
    EXPECT_TRUE(id) << id.error();
    return id ? *id : "";
  }

  JobStatus wait_final(const std::string& id, std::chrono::seconds limit = 60s) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (auto s = spool().status(id); s && is_final(s->state)) return *s;
      std::this_thread::sleep_for(50ms);
    }
    ADD_FAILURE() << id << " did not finish within " << limit.count() << " s";
    return spool().status(id).value_or(JobStatus{});
  }

  JobStatus wait_state(const std::string& id, JobState state, std::chrono::seconds limit = 30s) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (auto s = spool().status(id);
          s && s->state == state && (state != JobState::running || s->worker_pid)) {
        return *s;
      }
      std::this_thread::sleep_for(20ms);
    }
    ADD_FAILURE() << id << " never was " << to_string(state);
    return spool().status(id).value_or(JobStatus{});
  }

  bool alive() const {
    return daemon && kill(daemon, 0) == 0 && waitpid(daemon, nullptr, WNOHANG) == 0;
  }

  // A completed job's results: every file manifest.json lists is there with its size.
  void expect_complete_results(const std::string& id) {
    const fs::path results = spool().job_folder(id) / "results";
    ASSERT_TRUE(fs::exists(results / "manifest.json")) << id;
    const auto m = nlohmann::json::parse(read(results / "manifest.json"));
    for (const auto& f : m["outputs"]) {
      const fs::path file = results / f["name"].get<std::string>();
      ASSERT_TRUE(fs::exists(file)) << file;
      EXPECT_EQ(fs::file_size(file), f["bytes"].get<std::uintmax_t>()) << file;
    }
  }

  void expect_no_partials(const std::string& id) {
    for (const auto& e : fs::directory_iterator(spool().job_folder(id))) {
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
    }
  }

  // `boomsim WORDS --spool SPOOL`: its exit code and stdout; stderr goes to FOLDER/err.
  std::pair<int, std::string> client(const std::string& words) {
    const std::string command = std::string(BOOMSIM_BINARY) + " " + words + " --spool " +
                                spool_dir.string() + " 2>" + (folder.path / "err").string();
    std::FILE* pipe = popen(command.c_str(), "r");
    std::string out;
    char buffer[4096];
    while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
    const int status = pclose(pipe);
    return std::pair{WEXITSTATUS(status), out};
  }

  int count_lines(const fs::path& file, const std::string& word) {
    std::ifstream in(file);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) n += line.find(word) != std::string::npos;
    return n;
  }
};

// 35,000 levels of dotted keys overflowed the parser's stack inside boomsimd, which died within
// 2 s with its running workers. Job files are validated in a child: the job is REJECTED with its
// line and key, the running job goes on, the daemon lives.
TEST_F(Daemon, ADeeplyNestedJobIsRejectedAndTheDaemonAndItsWorkersLive) {
  run_daemon();
  const std::string running = submit(kLongJob);
  const pid_t worker = static_cast<pid_t>(wait_state(running, JobState::running).worker_pid);
  std::string deep = "name = \"deep\"\nx", header = "[x";
  for (int i = 0; i < 35000; ++i) deep += ".a", header += ".a";
  const std::string dotted_id = submit(deep + " = 1\n"), header_id = submit(header + "]\n");
  for (const auto& [id, where] : {std::pair{dotted_id, "job.toml:2:1: x.a.a.a"},
                                  std::pair{header_id, "job.toml:1:2: x.a.a.a"}}) {
    const JobStatus s = wait_final(id, 30s);
    EXPECT_EQ(s.state, JobState::rejected) << s.message;
    EXPECT_EQ(s.message.rfind(where, 0), 0u) << s.message;
    EXPECT_NE(s.message.find("levels deep; accepted: at most 32"), std::string::npos) << s.message;
  }
  EXPECT_TRUE(alive());
  EXPECT_EQ(kill(worker, 0), 0) << "the running job's worker died";
  EXPECT_EQ(spool().status(running)->state, JobState::running);
  stop(SIGKILL);
}

// A job with a warning (a run shorter than its move): a daemon with strict = true REJECTS it with
// the warning as its message; without it the job runs (the validator child prints only the name).
const std::string kShortMove =
    "name = \"short\"\noutputs = [\"csv\"]\n[reference]\nkind = \"quintic\"\n"
    "[simulation]\nduration = 0.2\n";

TEST_F(Daemon, AStrictDaemonRejectsAJobWithWarningsWithThem) {
  run_daemon("strict = true\n");
  const JobStatus s = wait_final(submit(kShortMove), 30s);
  EXPECT_EQ(s.state, JobState::rejected) << s.message;
  EXPECT_EQ(
      s.message.rfind("job.toml:6:12: simulation.duration: warning: the run ends at 0.2 s", 0), 0u)
      << s.message;
  stop(SIGKILL);
}

TEST_F(Daemon, ALenientDaemonRunsAJobWithWarnings) {
  run_daemon();
  const JobStatus s = wait_final(submit(kShortMove), 30s);
  EXPECT_EQ(s.state, JobState::completed) << s.message;
  stop(SIGKILL);
}

// A validator that hangs or crashes (a parser bug) costs its job only: killed after validate_time,
// or seen killed by its signal; either way the job is REJECTED saying so, and other jobs run on
// meanwhile.
TEST_F(Daemon, AValidatorThatHangsOrCrashesRejectsItsJobOnly) {
  const fs::path worker = folder.path / "worker.sh";
  {
    std::ofstream script(worker);
    script << "#!/bin/sh\nif [ \"$1\" = validate ]; then\n"
           << "  if grep -q hang job.toml; then echo $$ > ../hung.pid; exec sleep 60; fi\n"
           << "  if grep -q crash job.toml; then kill -SEGV $$; fi\nfi\nexec " BOOMSIM_BINARY
           << " \"$@\"\n";
  }
  fs::permissions(worker, fs::perms::owner_all);
  run_daemon("validate_time = 5\nworker = \"" + worker.string() + "\"\n");
  // The daemon does not wait for a validator: a job submitted after the hung one runs meanwhile.
  const std::string hung_id = submit("name = \"hang\"\n");
  const JobStatus tiny = wait_final(submit(kTinyJob), 30s);
  EXPECT_EQ(tiny.state, JobState::completed) << tiny.message;
  EXPECT_FALSE(is_final(spool().status(hung_id)->state)) << "the hung validation ended first";
  const JobStatus hung = wait_final(hung_id, 30s);
  EXPECT_EQ(hung.state, JobState::rejected);
  EXPECT_EQ(hung.message, "validating job.toml took more than 5 s (validate_time)");
  const JobStatus crashed = wait_final(submit("name = \"crash\"\n"), 30s);
  EXPECT_EQ(crashed.state, JobState::rejected);
  EXPECT_EQ(crashed.message,
            "job.toml could not be validated: the validator was killed by SIGSEGV");
  const long hung_pid = std::stol(read(spool_dir / "jobs" / hung.id / ".." / "hung.pid"));
  EXPECT_NE(kill(static_cast<pid_t>(hung_pid), 0), 0) << "the hung validator still runs";
  EXPECT_EQ(wait_final(submit(kTinyJob)).state, JobState::completed);
  EXPECT_TRUE(alive());
}

// rm -rf of the spool while the daemon ran: it logged errors ten times a second, lost the running
// job's state, and a second daemon could start on the recreated spool (the lock was on the deleted
// file). It now notices, stops its workers and exits 1; so it does when only its lock is removed,
// and when its jobs/ is moved away (it logged a line per progress update, lost the result and
// left the job RUNNING).
TEST_F(Daemon, ADaemonWhoseSpoolOrLockIsRemovedStopsWithItsWorkers) {
  enum Removed { whole_spool, lock, jobs };
  for (const Removed removed : {whole_spool, lock, jobs}) {
    run_daemon();
    const std::string id = submit(kLongJob);
    const pid_t worker = static_cast<pid_t>(wait_state(id, JobState::running).worker_pid);
    std::error_code ec;
    if (removed == whole_spool) {
      for (int i = 0; i < 10 && fs::exists(spool_dir); ++i) fs::remove_all(spool_dir, ec);
    } else if (removed == lock) {
      fs::remove(spool_dir / "boomsimd.lock");
    } else {
      fs::rename(spool().jobs(), folder.path / "jobs.moved");
    }
    int status = 0;
    pid_t done = 0;
    for (int i = 0; i < 200 && done == 0; ++i) {
      done = waitpid(daemon, &status, WNOHANG);
      std::this_thread::sleep_for(50ms);
    }
    ASSERT_EQ(done, daemon) << "the daemon did not stop within 10 s";
    daemon = 0;
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
    for (int i = 0; i < 100 && kill(worker, 0) == 0; ++i) std::this_thread::sleep_for(20ms);
    EXPECT_NE(kill(worker, 0), 0) << "its worker still runs";
    const std::string log =
        read(folder.path / ("boomsimd-" + std::to_string(daemon_count) + ".log"));
    const char* said[] = {"was removed or replaced: stopping", "boomsimd.lock was removed",
                          "jobs was moved away or replaced: stopping"};
    EXPECT_NE(log.find(said[removed]), std::string::npos) << log;
    // A new daemon serves the spool as it now is.
    run_daemon();
    EXPECT_TRUE(alive());
    EXPECT_EQ(wait_final(submit(kTinyJob)).state, JobState::completed);
    stop(SIGTERM);
    fs::remove_all(spool_dir, ec);
    fs::remove_all(folder.path / "jobs.moved", ec);
  }
}

// A jobs/ that was a link had job folders created at its target; a jobs/ID/ made by another user
// was adopted as is; a worker.log linked to a secret put the secret's last line in the status.
TEST_F(Daemon, TheDaemonTrustsNoLinkAndNoFolderItDidNotMake) {
  if (geteuid() != 0) GTEST_SKIP() << "another user's folder needs root to make";
  ASSERT_TRUE(spool().create());
  const fs::path elsewhere = folder.path / "elsewhere";
  fs::create_directories(elsewhere);
  fs::rename(spool_dir / "jobs", folder.path / "jobs.real");
  fs::create_directory_symlink(elsewhere, spool_dir / "jobs");
  daemon = start(config());
  int status = 0;
  ASSERT_EQ(waitpid(daemon, &status, 0), daemon);
  daemon = 0;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  EXPECT_NE(read(folder.path / "boomsimd-1.log")
                .find("jobs is a symbolic link: refusing to serve the spool"),
            std::string::npos)
      << read(folder.path / "boomsimd-1.log");
  EXPECT_TRUE(fs::is_empty(elsewhere));
  fs::remove(spool_dir / "jobs");
  fs::rename(folder.path / "jobs.real", spool_dir / "jobs");

  // Another user's folder in jobs/, and one of ours whose worker.log is a link to a secret.
  const std::string foreign = new_job_id(), linked = new_job_id();
  for (const std::string& id : {foreign, linked}) {
    fs::create_directory(spool().job_folder(id));
    std::ofstream(spool().job_folder(id) / "job.toml")
        << "name = \"short\"\n[simulation]\nmax_steps = 10\n";
  }
  ASSERT_EQ(chown(spool().job_folder(foreign).c_str(), 12345, 12345), 0);
  std::ofstream(folder.path / "secret") << "the secret line\n";
  fs::create_symlink(folder.path / "secret", spool().job_folder(linked) / "worker.log");
  run_daemon();
  const JobStatus s = wait_final(linked);
  EXPECT_EQ(s.state, JobState::failed);
  EXPECT_EQ(s.message.find("secret"), std::string::npos) << s.message;
  EXPECT_EQ(read(folder.path / "secret"), "the secret line\n");
  std::this_thread::sleep_for(1s);  // rescans
  EXPECT_FALSE(fs::exists(spool().job_folder(foreign) / "status.json"));
  EXPECT_NE(read(folder.path / "boomsimd-2.log").find("jobs/" + foreign + " is not a job folder"),
            std::string::npos);
  EXPECT_TRUE(alive());
}

// `boomsim WORDS --spool SPOOL` run as `uid` with the supplementary groups `groups`: exit code,
// stdout and stderr. `hide_proc_locks`: in a mount namespace of its own, with an empty
// /proc/locks (as on a system whose /proc/locks does not show the daemon's lock).
struct AsUser {
  int exit_code;
  std::string out, err;
};
// Why another user cannot run the boomsim under test, or "": a folder above it that others may
// not enter (a checkout in root's 0700 home). Such a tree cannot show another user's view at all.
std::string binary_unreachable_by_others() {
  for (fs::path p = fs::path(BOOMSIM_BINARY).parent_path(); !p.empty(); p = p.parent_path()) {
    struct stat st {};
    if (stat(p.c_str(), &st) == 0 && (st.st_mode & S_IXOTH) == 0) {
      std::ostringstream why;
      why << p.string() << " is not searchable by other users (mode " << std::oct
          << (st.st_mode & 07777) << "): another user cannot run " BOOMSIM_BINARY
          << "; build in a tree others may enter (e.g. under /tmp or /srv) to run this test";
      return why.str();
    }
    if (p == p.root_path()) break;
  }
  return "";
}

AsUser as_user(uid_t uid, const std::vector<gid_t>& groups, const std::vector<std::string>& words,
               const fs::path& spool, bool hide_proc_locks = false) {
  int out[2], err[2];
  if (pipe(out) != 0 || pipe(err) != 0) return {-1, "", "pipe"};
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    dup2(err[1], STDERR_FILENO);
    if (hide_proc_locks &&
        (unshare(CLONE_NEWNS) != 0 || mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) ||
         mount("/dev/null", "/proc/locks", nullptr, MS_BIND, nullptr) != 0)) {
      _exit(124);
    }
    const gid_t primary = groups.empty() ? uid : groups[0];
    if (setgroups(groups.size(), groups.data()) != 0 || setresgid(primary, primary, primary) != 0 ||
        setresuid(uid, uid, uid) != 0) {
      _exit(125);
    }
    std::vector<std::string> all = {BOOMSIM_BINARY};
    all.insert(all.end(), words.begin(), words.end());
    all.insert(all.end(), {"--spool", spool.string()});
    std::vector<char*> argv;
    for (std::string& w : all) argv.push_back(w.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(out[1]);
  close(err[1]);
  auto drain = [](int fd) {
    std::string text;
    char buffer[4096];
    for (ssize_t n; (n = ::read(fd, buffer, sizeof buffer)) > 0;)
      text.append(buffer, static_cast<std::size_t>(n));
    close(fd);
    return text;
  };
  AsUser r{0, drain(out[0]), drain(err[0])};
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// The id `boomsim submit JOB --parsable` printed; a failure is the test's.
std::string submitted_id(const AsUser& submitted) {
  EXPECT_EQ(submitted.exit_code, 0) << submitted.err;
  return submitted.out.substr(0, submitted.out.find('\n'));
}

// The spool was 0700 and its results 0600 whatever the umask: another user's submit failed with
// "Permission denied", list showed an empty table with exit 0, and nothing recorded who owned a
// job. A shared spool (group = GID) takes jobs from its group's members, records each job's owner,
// shows results to the owner alone, honours a cancel from the owner only, and tells a user
// without access so.
TEST_F(Daemon, ASharedSpoolTakesJobsFromItsGroupAndKeepsEachJobItsOwners) {
  if (geteuid() != 0) GTEST_SKIP() << "acting as other users needs root";
  if (const std::string why = binary_unreachable_by_others(); !why.empty()) GTEST_SKIP() << why;
  ASSERT_NO_FATAL_FAILURE(serve_shared_spool());
  const fs::path job = folder.path / "tiny.toml", long_job = folder.path / "long.toml";

  // A member submits; the job is hers.
  const AsUser submitted =
      as_user(kAlice, {kGroup}, {"submit", job.string(), "--parsable"}, spool_dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  // The daemon's lock file is not hers to open; that a daemon holds it is still hers to see.
  EXPECT_EQ(submitted.err.find("no boomsimd holds"), std::string::npos) << submitted.err;
  const std::string id = submitted.out.substr(0, submitted.out.find('\n'));
  const JobStatus done = wait_final(id);
  EXPECT_EQ(done.state, JobState::completed) << done.message;
  EXPECT_EQ(done.owner, static_cast<long>(kAlice));
  // Her results are hers to read, nobody's to write; another member sees the job, not its results.
  for (const uid_t user : {kAlice, kBob}) {
    const fs::path out = folder.path / ("fetched-" + std::to_string(user));
    fs::create_directory(out);
    ASSERT_EQ(chown(out.c_str(), user, kGroup), 0);
    const AsUser fetched =
        as_user(user, {kGroup}, {"fetch", id, "csv", "--out", out.string()}, spool_dir);
    EXPECT_EQ(fetched.exit_code, user == kAlice ? 0 : 1) << user << ": " << fetched.err;
    EXPECT_EQ(fs::exists(out / "trajectory.csv"), user == kAlice) << user;
    const AsUser listed = as_user(user, {kGroup}, {"list"}, spool_dir);
    EXPECT_EQ(listed.exit_code, 0) << listed.err;
    EXPECT_NE(listed.out.find(id), std::string::npos) << listed.out;
  }
  const pid_t writer = fork();
  if (writer == 0) {
    if (setresgid(kGroup, kGroup, kGroup) != 0 || setresuid(kAlice, kAlice, kAlice) != 0)
      _exit(125);
    const int fd = open((spool().job_folder(id) / "results" / "trajectory.csv").c_str(), O_WRONLY);
    _exit(fd < 0 && errno == EACCES ? 0 : 1);
  }
  int status = 0;
  waitpid(writer, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the owner could write her results";

  // A user outside the group is told, with exit 1: no empty list, no silent failure.
  const AsUser outsider = as_user(kEve, {}, {"list"}, spool_dir);
  EXPECT_EQ(outsider.exit_code, 1);
  EXPECT_NE(outsider.err.find("Permission denied"), std::string::npos) << outsider.err;
  const AsUser refused = as_user(kEve, {}, {"submit", job.string()}, spool_dir);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("Permission denied"), std::string::npos) << refused.err;

  // Only the owner's cancel is honoured.
  const AsUser long_submitted =
      as_user(kAlice, {kGroup}, {"submit", long_job.string(), "--parsable"}, spool_dir);
  ASSERT_EQ(long_submitted.exit_code, 0) << long_submitted.err;
  const std::string long_id = long_submitted.out.substr(0, long_submitted.out.find('\n'));
  wait_state(long_id, JobState::running);
  // Bob's client refuses (MembersAreToldWhatIsDeniedAndWhy); a request he makes himself is
  // refused by the daemon.
  const pid_t asker = fork();
  if (asker == 0) {
    if (setgroups(1, &kGroup) != 0 || setresgid(kGroup, kGroup, kGroup) != 0 ||
        setresuid(kBob, kBob, kBob) != 0)
      _exit(125);
    const int fd = open((spool().cancel_requests() / long_id).c_str(), O_WRONLY | O_CREAT, 0600);
    _exit(fd < 0 ? 1 : 0);
  }
  waitpid(asker, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "Bob could not ask";
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < until &&
         read(spool().job_folder(long_id) / "events.log").find("cancel refused") ==
             std::string::npos) {
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_NE(
      read(spool().job_folder(long_id) / "events.log").find("cancel refused: asked by uid 12346"),
      std::string::npos);
  EXPECT_EQ(spool().status(long_id)->state, JobState::running);
  EXPECT_EQ(as_user(kAlice, {kGroup}, {"cancel", long_id}, spool_dir).exit_code, 0);
  EXPECT_EQ(wait_final(long_id).state, JobState::cancelled);
  EXPECT_TRUE(alive());
}

// A member's client said "cancel requested ... boomsimd stops it" (exit 0) of another's job, which
// the daemon refused; fetch of another's job printed a raw "filesystem error: directory
// iterator..."; logs said "not a regular file" of a worker.log that is one, unreadable; a
// non-member's submit said "cannot create .../tmp" of a folder that exists. Each now says what is
// denied and why, with exit 1.
TEST_F(Daemon, MembersAreToldWhatIsDeniedAndWhy) {
  if (geteuid() != 0) GTEST_SKIP() << "acting as other users needs root";
  if (const std::string why = binary_unreachable_by_others(); !why.empty()) GTEST_SKIP() << why;
  ASSERT_NO_FATAL_FAILURE(serve_shared_spool());
  const fs::path job = folder.path / "tiny.toml", long_job = folder.path / "long.toml";
  const std::string id =
      submitted_id(as_user(kAlice, {kGroup}, {"submit", job.string(), "--parsable"}, spool_dir));
  ASSERT_EQ(wait_final(id).state, JobState::completed);

  const fs::path out = folder.path / "bobs";
  const AsUser fetched = as_user(kBob, {kGroup}, {"fetch", id, "--out", out.string()}, spool_dir);
  EXPECT_EQ(fetched.exit_code, 1);
  EXPECT_EQ(fetched.err.find("filesystem error"), std::string::npos) << fetched.err;
  EXPECT_NE(fetched.err.find("Permission denied: it is " + std::to_string(kAlice) +
                             "'s job, and a shared spool shows a job's results to its owner only"),
            std::string::npos)
      << fetched.err;
  EXPECT_FALSE(fs::exists(out)) << "a fetch that could read nothing made its folder";

  const AsUser logs = as_user(kBob, {kGroup}, {"logs", id}, spool_dir);
  EXPECT_EQ(logs.exit_code, 0) << logs.err;
  EXPECT_NE(logs.out.find("finish COMPLETED"), std::string::npos) << logs.out;  // events.log
  EXPECT_EQ(logs.out.find("not a regular file"), std::string::npos) << logs.out;
  EXPECT_NE(logs.out.find("(cannot read worker.log: Permission denied: it is " +
                          std::to_string(kAlice) + "'s job"),
            std::string::npos)
      << logs.out;

  const AsUser outsider = as_user(kEve, {}, {"submit", job.string()}, spool_dir);
  EXPECT_EQ(outsider.exit_code, 1);
  EXPECT_EQ(outsider.err.find("cannot create"), std::string::npos) << outsider.err;
  EXPECT_NE(outsider.err.find(spool_dir.string() + ": Permission denied: " + spool_dir.string() +
                              " is a shared spool of group " + std::to_string(kGroup)),
            std::string::npos)
      << outsider.err;
  EXPECT_NE(outsider.err.find("uid " + std::to_string(kEve) + ") is not a member"),
            std::string::npos)
      << outsider.err;

  const std::string long_id = submitted_id(
      as_user(kAlice, {kGroup}, {"submit", long_job.string(), "--parsable"}, spool_dir));
  wait_state(long_id, JobState::running);
  const AsUser refused = as_user(kBob, {kGroup}, {"cancel", long_id}, spool_dir);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(refused.out.find("cancel requested"), std::string::npos) << refused.out;
  EXPECT_NE(refused.err.find("cannot cancel " + long_id + ": Permission denied: it is " +
                             std::to_string(kAlice) + "'s job (uid " + std::to_string(kAlice) +
                             "), and only its owner may cancel it"),
            std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(spool().cancel_requests() / long_id));
  const AsUser cancelled = as_user(kAlice, {kGroup}, {"cancel", long_id}, spool_dir);
  EXPECT_EQ(cancelled.exit_code, 0) << cancelled.err;
  EXPECT_EQ(wait_final(long_id).state, JobState::cancelled);
  EXPECT_TRUE(alive());
}

// A member could not tell that a daemon served the spool where /proc/locks does not show the
// daemon's lock (it names a lock by a device that stat() does not give on btrfs subvolumes):
// submit warned "no boomsimd holds" and wait marked the job "(no boomsimd holds this spool)". The
// heartbeat is the member's to read; a daemon killed without stopping leaves one that says none.
TEST_F(Daemon, AMemberSeesThatADaemonServesTheSpoolFromItsHeartbeat) {
  if (geteuid() != 0) GTEST_SKIP() << "acting as other users needs root";
  if (const std::string why = binary_unreachable_by_others(); !why.empty()) GTEST_SKIP() << why;
  ASSERT_NO_FATAL_FAILURE(serve_shared_spool());
  const AsUser submitted =
      as_user(kAlice, {kGroup}, {"submit", (folder.path / "long.toml").string(), "--parsable"},
              spool_dir, /*hide_proc_locks=*/true);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  EXPECT_EQ(submitted.err.find("no boomsimd holds"), std::string::npos) << submitted.err;
  const std::string id = submitted.out.substr(0, submitted.out.find('\n'));
  struct stat beat {};
  EXPECT_EQ(lstat(spool().heartbeat_file().c_str(), &beat), 0);
  EXPECT_EQ(beat.st_mode & 07777, 0640u);  // the group's to read, nobody's to write
  EXPECT_EQ(beat.st_gid, kGroup);
  wait_state(id, JobState::running);
  // While the job runs, wait sees its daemon (3 s: the wait ends first).
  const AsUser waited = as_user(kAlice, {kGroup}, {"wait", id, "--timeout", "3"}, spool_dir, true);
  EXPECT_EQ(waited.exit_code, kExitWaitTimedOut) << waited.err;
  EXPECT_NE(waited.err.find("RUNNING"), std::string::npos) << waited.err;
  EXPECT_EQ(waited.err.find("no boomsimd holds"), std::string::npos) << waited.err;
  stop(SIGKILL);
  const AsUser orphaned =
      as_user(kAlice, {kGroup}, {"wait", id, "--timeout", "1"}, spool_dir, true);
  EXPECT_NE(orphaned.err.find("(no boomsimd holds this spool)"), std::string::npos) << orphaned.err;
  // A daemon that stops removes its heartbeat (the job is removed first: it would run again).
  fs::remove_all(spool().job_folder(id));
  run_daemon("group = " + std::to_string(kGroup) + "\n");
  EXPECT_TRUE(fs::exists(spool().heartbeat_file()));
  EXPECT_EQ(WEXITSTATUS(stop(SIGTERM)), 0);
  EXPECT_FALSE(fs::exists(spool().heartbeat_file()));
}

// new/ID.toml of an id that jobs/ holds (a member's, or left by hand) was tried at every rescan
// for ever ("cannot claim: File exists"): it is moved to bad/ once, with the reason.
TEST_F(Daemon, AFileInNewWithTheIdOfAnExistingJobIsMovedToBadOnce) {
  run_daemon();
  const std::string id = submit(kTinyJob);
  ASSERT_EQ(wait_final(id).state, JobState::completed);
  const fs::path events = spool().job_folder(id) / "events.log";
  const std::string events_before = read(events);
  std::ofstream(spool().tmp() / (id + ".toml")) << kTinyJob;
  fs::rename(spool().tmp() / (id + ".toml"), spool().incoming() / (id + ".toml"));
  std::this_thread::sleep_for(2s);  // ten rescans
  EXPECT_FALSE(fs::exists(spool().incoming() / (id + ".toml")));
  std::vector<std::string> bad;
  for (const auto& e : fs::directory_iterator(spool().bad())) bad.push_back(e.path().filename());
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_EQ(bad[0].rfind(id + ".toml.", 0), 0u) << bad[0];
  const fs::path log = folder.path / "boomsimd-1.log";
  EXPECT_EQ(count_lines(log, "cannot claim"), 0) << read(log);
  EXPECT_EQ(count_lines(log, "new/" + id + ".toml is not a job (job " + id +
                                 " exists already (jobs/" + id + ")): moved to"),
            1)
      << read(log);
  EXPECT_EQ(read(events), events_before);
  EXPECT_EQ(spool().status(id)->state, JobState::completed);
  EXPECT_TRUE(alive());
}

// A crash between the claim (job.toml in jobs/ID/) and the first status write left a job PENDING
// for ever: recovery and rescans skipped it.
TEST_F(Daemon, AJobClaimedButNeverStartedRunsAfterARestart) {
  const std::string id = new_job_id();
  ASSERT_TRUE(spool().create());
  fs::create_directory(spool().job_folder(id));
  std::ofstream(spool().job_folder(id) / "job.toml") << kTinyJob;
  run_daemon();
  const JobStatus s = wait_final(id, 60s);
  EXPECT_EQ(s.state, JobState::completed) << s.message;
  expect_complete_results(id);
  // And while it runs: a claimed folder that appears later is found by a rescan.
  const std::string later = new_job_id();
  fs::create_directory(spool().job_folder(later));
  std::ofstream(spool().job_folder(later) / "job.toml") << kTinyJob;
  EXPECT_EQ(wait_final(later, 60s).state, JobState::completed);
  EXPECT_TRUE(alive());
}

// A daemon killed between logging a job's final state and writing its status (the log is written
// ahead) left a RUNNING status: the next daemon finished the job again and logged "finish" twice,
// or requeued a job the log called FAILED.
TEST_F(Daemon, AFinalStateLoggedButNotRecordedStandsAfterARestartAndIsLoggedOnce) {
  ASSERT_TRUE(spool().create());
  const auto killed_after_logging = [&](const std::string& final_line) {
    const std::string id = new_job_id();
    const fs::path folder = spool().job_folder(id);
    fs::create_directory(folder);
    std::ofstream(folder / "job.toml") << kTinyJob;
    JobStatus s;
    s.id = id;
    s.name = "tiny";
    s.state = JobState::running;
    s.attempts = 1;
    s.worker_pid = 0;
    EXPECT_TRUE(write_status(folder, s, true, FileMode::owner_only));
    EXPECT_TRUE(append_event(folder, "start attempt 1, worker pid 1", true, FileMode::owner_only));
    EXPECT_TRUE(append_event(folder, final_line, true, FileMode::owner_only));
    return id;
  };
  const std::string failed = killed_after_logging("finish FAILED: the worker said no");
  const std::string completed = killed_after_logging("finish COMPLETED");
  const std::string requeued = killed_after_logging("requeue: worker killed by SIGKILL");
  fs::create_directories(spool().job_folder(completed) / "results");
  std::ofstream(spool().job_folder(completed) / "results" / "manifest.json") << "{}\n";
  run_daemon();
  const JobStatus f = wait_final(failed, 30s);
  EXPECT_EQ(f.state, JobState::failed);
  EXPECT_EQ(f.message, "the worker said no");
  EXPECT_EQ(f.requeues, 0);
  const JobStatus c = wait_final(completed, 30s);
  EXPECT_EQ(c.state, JobState::completed) << c.message;
  // The requeue the log names is recorded (not a second one for the lost worker) and it runs.
  const JobStatus r = wait_final(requeued, 60s);
  EXPECT_EQ(r.state, JobState::completed) << r.message;
  EXPECT_EQ(r.requeues, 1);
  EXPECT_EQ(r.lost, 0);
  EXPECT_EQ(r.attempts, 2);
  const fs::path requeued_events = spool().job_folder(requeued) / "events.log";
  EXPECT_EQ(count_lines(requeued_events, "requeue"), 1) << read(requeued_events);
  EXPECT_EQ(count_lines(requeued_events, "start attempt"), 2) << read(requeued_events);
  for (const std::string& id : {failed, completed}) {
    const fs::path events = spool().job_folder(id) / "events.log";
    EXPECT_EQ(count_lines(events, "finish"), 1) << read(events);
    EXPECT_EQ(count_lines(events, "start attempt"), 1) << read(events);
  }
  EXPECT_TRUE(alive());
}

TEST_F(Daemon, TwentyJobsSubmittedAtOnceAllComplete) {
  run_daemon();
  std::vector<std::string> ids;
  for (int i = 0; i < 20; ++i) ids.push_back(submit(kTinyJob));
  for (const std::string& id : ids) {
    const JobStatus s = wait_final(id, 120s);
    EXPECT_EQ(s.state, JobState::completed) << id << ": " << s.message;
    EXPECT_EQ(s.attempts, 1);
    expect_complete_results(id);
    EXPECT_TRUE(fs::exists(spool().job_folder(id) / "results" / "video.mp4"));
    expect_no_partials(id);
  }
  EXPECT_TRUE(alive());
  EXPECT_EQ(spool().list().value().size(), 20u);
}

TEST_F(Daemon, KillNineAtRandomMomentsLosesNoJobAndLeavesNoPartialResult) {
  run_daemon("max_attempts = 10\n");
  std::vector<std::string> ids;
  for (int i = 0; i < 12; ++i) ids.push_back(submit(kTinyJob));
  std::mt19937 random(20261214);
  for (int round = 0; round < 4; ++round) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200 + random() % 1200));
    stop(SIGKILL);
    run_daemon("max_attempts = 10\n");
  }
  for (const std::string& id : ids) {
    const JobStatus s = wait_final(id, 120s);
    EXPECT_EQ(s.state, JobState::completed) << id << ": " << s.message;
    expect_complete_results(id);
    expect_no_partials(id);
    const fs::path events = spool().job_folder(id) / "events.log";
    EXPECT_EQ(count_lines(events, "finish"), 1) << read(events);
    EXPECT_EQ(count_lines(events, "submit"), 1) << read(events);
    // Every start after the first follows a requeue or a daemon killed between logging a start
    // and recording it (the event log is written ahead): never two workers at once.
    const int starts = count_lines(events, "start attempt");
    const int requeues = count_lines(events, "requeue");
    EXPECT_GE(starts, 1 + requeues) << read(events);
    EXPECT_LE(starts, 1 + requeues + 4) << read(events);
  }
  EXPECT_EQ(spool().list().value().size(), 12u);
}

// A job running through three daemon kills ended FAILED ("3 attempts, no more allowed"): a worker
// lost with the daemon is requeued without counting as an attempt, up to max_lost losses.
TEST_F(Daemon, WorkersLostWithTheDaemonDoNotCountAsAttemptsUpToMaxLost) {
  for (const int max_lost : {10, 1}) {
    const std::string settings = "max_attempts = 1\nmax_lost = " + std::to_string(max_lost) + "\n";
    run_daemon(settings);
    const std::string id = submit(kLongJob);
    long previous = 0;
    for (int round = 0; round < 3; ++round) {
      // A worker of this daemon, not the record of the last one's.
      const auto until = std::chrono::steady_clock::now() + 30s;
      long worker = 0;
      while (std::chrono::steady_clock::now() < until && !worker) {
        auto s = spool().status(id);
        if (s && s->state == JobState::running && s->worker_pid && s->worker_pid != previous &&
            kill(static_cast<pid_t>(s->worker_pid), 0) == 0) {
          worker = s->worker_pid;
        }
        std::this_thread::sleep_for(20ms);
      }
      ASSERT_TRUE(worker) << "round " << round;
      if (auto s = spool().status(id); s && is_final(s->state)) break;
      previous = worker;
      stop(SIGKILL);
      run_daemon(settings);
      if (max_lost == 1 && round == 1) break;
    }
    const JobStatus s = wait_final(id, 120s);
    if (max_lost == 10) {
      EXPECT_EQ(s.state, JobState::completed) << s.message;
      EXPECT_EQ(s.attempts, 1);
      EXPECT_EQ(s.lost, 3);
    } else {
      EXPECT_EQ(s.state, JobState::failed) << s.message;
      EXPECT_EQ(s.lost, 2);
      EXPECT_EQ(s.message,
                "the daemon stopped while it ran (worker lost 2 times); more than max_lost = 1");
    }
    stop(SIGTERM);
  }
}

// A worker stopped by a resource limit was requeued as if the failure were transient, wasting
// the limit max_attempts times: it is FAILED at once, naming the limit.
TEST_F(Daemon, AWorkerOverAResourceLimitFailsAtOnceNamingTheLimit) {
  run_daemon("cpu_time = 1\n");
  const JobStatus cpu = wait_final(submit(kLongJob), 60s);
  EXPECT_EQ(cpu.state, JobState::failed);
  EXPECT_EQ(cpu.attempts, 1);
  EXPECT_EQ(cpu.requeues, 0);
  EXPECT_EQ(cpu.message,
            "worker stopped by SIGXCPU: over this server's CPU time limit of 1 s (cpu_time)");
  stop(SIGTERM);
  run_daemon("output_mib = 1\n");
  const JobStatus big = wait_final(
      submit("outputs = [\"csv\"]\n[simulation]\nduration = 20\nsample_interval = 0.0005\n"), 60s);
  EXPECT_EQ(big.state, JobState::failed);
  EXPECT_EQ(big.attempts, 1);
  EXPECT_EQ(big.message,
            "worker stopped by SIGXFSZ: it wrote a file over this server's limit of 1 MiB "
            "(output_mib)");
  expect_no_partials(big.id);
}

TEST_F(Daemon, AWorkerKilledByASignalIsRequeuedOrFailedByPolicy) {
  for (const bool requeue : {true, false}) {
    run_daemon(std::string("requeue_on_signal = ") + (requeue ? "true" : "false") + "\n");
    const std::string id = submit(kLongJob);
    const JobStatus running = wait_state(id, JobState::running);
    ASSERT_GT(running.worker_pid, 0);
    ASSERT_EQ(kill(static_cast<pid_t>(running.worker_pid), SIGKILL), 0);
    if (requeue) {
      const JobStatus s = wait_final(id, 120s);
      EXPECT_EQ(s.state, JobState::completed) << s.message;
      EXPECT_EQ(s.attempts, 2);
      EXPECT_EQ(s.requeues, 1);
      EXPECT_NE(read(spool().job_folder(id) / "events.log").find("signal 9 (SIGKILL)"),
                std::string::npos);
    } else {
      const JobStatus s = wait_final(id);
      EXPECT_EQ(s.state, JobState::failed);
      ASSERT_TRUE(s.signal);
      EXPECT_EQ(*s.signal, SIGKILL);
      EXPECT_NE(s.message.find("signal 9 (SIGKILL)"), std::string::npos) << s.message;
      EXPECT_FALSE(fs::exists(spool().job_folder(id) / "results"));
    }
    expect_no_partials(id);
    EXPECT_TRUE(alive());
    stop(SIGTERM);
  }
}

TEST_F(Daemon, AnInvalidJobIsRejectedWithItsValidationMessageAndTheDaemonLives) {
  run_daemon();
  // Queued the maildir way by hand: written in tmp/, renamed into new/.
  const std::string id = new_job_id();
  std::ofstream(spool_dir / "tmp" / (id + ".toml")) << "name = \"bad\"\n[vehicle]\nl1 = -7.5\n";
  fs::rename(spool_dir / "tmp" / (id + ".toml"), spool_dir / "new" / (id + ".toml"));
  const JobStatus s = wait_final(id);
  EXPECT_EQ(s.state, JobState::rejected);
  EXPECT_NE(s.message.find("job.toml:3:6: vehicle.l1"), std::string::npos) << s.message;
  EXPECT_EQ(s.message.find("invalid job"), std::string::npos) << "no summary line: " << s.message;
  EXPECT_EQ(count_lines(spool().job_folder(id) / "events.log", "start attempt"), 0);
  // Over the server's limits: rejected before running too.
  const std::string big = submit("[video]\nwidth = 1920\nheight = 1080\n");
  const JobStatus over = wait_final(big);
  EXPECT_EQ(over.state, JobState::rejected);
  EXPECT_EQ(over.message,
            "job.toml: video.width x video.height is over this server's limit of 921600 pixels");
  // The video limits bind only a job that makes the video.
  const std::string no_video = submit(
      "outputs = [\"csv\"]\n[simulation]\nduration = 0.3\n[video]\nwidth = 1920\nheight = 1080\n");
  EXPECT_EQ(wait_final(no_video).state, JobState::completed);
  EXPECT_TRUE(alive());
  EXPECT_EQ(wait_final(submit(kTinyJob)).state, JobState::completed);
}

TEST_F(Daemon, ASecondDaemonOnTheSameSpoolRefusesNamingTheFirst) {
  run_daemon();
  const pid_t second = start(config());
  int status = 0;
  ASSERT_EQ(waitpid(second, &status, 0), second);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0);
  const std::string log = read(folder.path / "boomsimd-2.log");
  EXPECT_NE(log.find("another boomsimd (pid " + std::to_string(daemon) + ")"), std::string::npos)
      << log;
  EXPECT_TRUE(alive());
}

TEST_F(Daemon, CancelsPendingAndRunningJobs) {
  run_daemon("workers = 1\n");
  const std::string running = submit(kLongJob);
  const std::string pending = submit(kTinyJob);
  wait_state(running, JobState::running);
  ASSERT_TRUE(spool().request_cancel(pending));
  const JobStatus p = wait_final(pending, 20s);
  EXPECT_EQ(p.state, JobState::cancelled);
  EXPECT_EQ(count_lines(spool().job_folder(pending) / "events.log", "start attempt"), 0);
  ASSERT_TRUE(spool().request_cancel(running));
  const JobStatus r = wait_final(running, 20s);
  EXPECT_EQ(r.state, JobState::cancelled);
  EXPECT_FALSE(fs::exists(spool().job_folder(running) / "results"));
  expect_no_partials(running);
  EXPECT_TRUE(alive());
}

TEST_F(Daemon, SigtermLetsRunningJobsFinishOrLeavesThemPendingForTheNextStart) {
  run_daemon("grace_period = 60\n");
  const std::string finishes = submit(kTinyJob);
  wait_state(finishes, JobState::running);
  int status = stop(SIGTERM);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(spool().status(finishes)->state, JobState::completed);

  run_daemon("grace_period = 0.3\n");
  const std::string stopped = submit(kLongJob);
  wait_state(stopped, JobState::running);
  status = stop(SIGTERM);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const JobStatus s = *spool().status(stopped);
  EXPECT_EQ(s.state, JobState::pending) << s.message;
  expect_no_partials(stopped);
  run_daemon();
  EXPECT_EQ(wait_final(stopped, 120s).state, JobState::completed);
}

TEST_F(Daemon, NeitherLinksNorFifosNorOversizedNorHalfWrittenFilesAreRun) {
  run_daemon();
  const fs::path incoming = spool_dir / "new";
  const std::string link = new_job_id(), fifo = new_job_id(), big = new_job_id(),
                    half = new_job_id();
  std::ofstream(folder.path / "target.toml") << kTinyJob;
  fs::create_symlink(folder.path / "target.toml", incoming / (link + ".toml"));
  ASSERT_EQ(mkfifo((incoming / (fifo + ".toml")).c_str(), 0600), 0);
  std::ofstream(incoming / (big + ".toml")) << std::string(2 << 20, '#');
  std::ofstream(incoming / "not-a-job.txt") << "hello";
  {
    std::ofstream partly(incoming / (half + ".toml"));
    partly << "name = \"half\"\n[simulation]\nduration = ";
  }
  const JobStatus h = wait_final(half);
  EXPECT_EQ(h.state, JobState::rejected) << h.message;
  for (const std::string& id : {link, fifo, big}) {
    EXPECT_FALSE(fs::exists(spool().job_folder(id))) << id;
    EXPECT_FALSE(fs::exists(incoming / (id + ".toml"))) << id << " is moved aside";
  }
  int aside = 0;
  for (const auto& e : fs::directory_iterator(spool_dir / "bad"))
    aside += e.exists() || e.is_symlink();
  EXPECT_EQ(aside, 4);
  EXPECT_TRUE(alive());
  EXPECT_EQ(wait_final(submit(kTinyJob)).state, JobState::completed);
}

// What systemd's Type=notify sees: the daemon's datagrams on $NOTIFY_SOCKET.
TEST_F(Daemon, TellsSystemdItIsReadyBusyAndStopping) {
  const int sock = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(sock, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  notify_socket = (folder.path / "notify").string();
  std::strncpy(address.sun_path, notify_socket.c_str(), sizeof address.sun_path - 1);
  ASSERT_EQ(bind(sock, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  timeval wait{10, 0};
  setsockopt(sock, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
  std::string all;
  auto receive_until = [&](const std::string& word) {
    char buffer[4096];
    while (all.find(word) == std::string::npos) {
      const ssize_t n = recv(sock, buffer, sizeof buffer, 0);
      if (n <= 0) return false;
      all.append(buffer, static_cast<std::size_t>(n)).append("\n");
    }
    return true;
  };
  run_daemon();
  EXPECT_TRUE(receive_until("READY=1")) << all;
  EXPECT_NE(all.find("MAINPID=" + std::to_string(daemon)), std::string::npos) << all;
  wait_final(submit(kTinyJob));
  EXPECT_TRUE(receive_until("STATUS=1 running")) << all;
  stop(SIGTERM);
  EXPECT_TRUE(receive_until("STOPPING=1")) << all;
  close(sock);
}

// The client commands, as a user types them, against a running daemon.
// Without a daemon a spool still queues, but submit warns and wait says so while it waits; a
// folder that is not a spool is an error for list and status, not an empty table; names are never
// cut in the table; a usage error is one line and a hint, and each command has --help.
TEST_F(Daemon, ClientsSayWhatTheSpoolCannotDo) {
  const fs::path job = folder.path / "long-name.toml";
  std::ofstream(job) << "name = \"quintic-joints-mismatch-long\"\n"
                     << "[simulation]\nduration = 0.3\n";
  auto [rc, id] = client("submit " + job.string() + " --parsable");
  ASSERT_EQ(rc, 0) << read(folder.path / "err");
  while (!id.empty() && id.back() == '\n') id.pop_back();
  EXPECT_NE(read(folder.path / "err").find("warning: no boomsimd holds"), std::string::npos)
      << read(folder.path / "err");
  auto [wait_rc, wait_out] = client("wait " + id + " --timeout 1.5");
  EXPECT_EQ(wait_rc, 9);
  EXPECT_NE(read(folder.path / "err").find("(no boomsimd holds this spool)"), std::string::npos)
      << read(folder.path / "err");
  auto [table_rc, table] = client("list");
  EXPECT_EQ(table_rc, 0);
  EXPECT_NE(table.find("quintic-joints-mismatch-long"), std::string::npos) << table;
  // With a daemon on the spool: no warning.
  run_daemon();
  auto [rc2, id2] = client("submit " + job.string() + " --parsable");
  EXPECT_EQ(rc2, 0);
  EXPECT_EQ(read(folder.path / "err").find("warning"), std::string::npos)
      << read(folder.path / "err");
  // Not a spool, and no spool at all.
  for (const std::string& where : {folder.path.string(), (folder.path / "nowhere").string()}) {
    for (const char* command : {"list", "status"}) {
      const std::string line = std::string(BOOMSIM_BINARY) + " " + command + " --spool " + where +
                               " >/dev/null 2>" + (folder.path / "err2").string();
      EXPECT_EQ(WEXITSTATUS(std::system(line.c_str())), 1) << command << " " << where;
      EXPECT_NE(read(folder.path / "err2").find("spool"), std::string::npos);
    }
  }
  // A usage error: one line and a hint; --help for the command.
  auto [bad_rc, bad_out] = client("list --frobnicate");
  EXPECT_EQ(bad_rc, 1);
  const std::string err = read(folder.path / "err");
  EXPECT_NE(err.find("Try 'boomsim list --help'."), std::string::npos) << err;
  EXPECT_LE(std::count(err.begin(), err.end(), '\n'), 2) << err;
  auto [help_rc, help] = client("list --help");
  EXPECT_EQ(help_rc, 0);
  EXPECT_EQ(help.rfind("usage: boomsim list", 0), 0u) << help;
}

// A job whose booms fall through the ground: boomsim run exits 5 with its outputs, the daemon
// publishes them and calls the job ENVELOPE (not FAILED), and `wait` exits 5.
TEST_F(Daemon, AJobThatLeavesItsEnvelopeEndsEnvelopeWithItsResultsAndWaitExitsFive) {
  run_daemon();
  const fs::path job = folder.path / "fall.toml";
  std::ofstream(job) << "name = \"fall\"\noutputs = [\"csv\"]\n[controller]\nactuation = "
                        "\"joints\"\n[actuators]\ntorque_limit = [20000, 20000]\n"
                        "[simulation]\nduration = 5\n";
  auto [rc, id] = client("submit " + job.string() + " --parsable");
  ASSERT_EQ(rc, 0);
  while (!id.empty() && id.back() == '\n') id.pop_back();
  auto [wait_rc, wait_out] = client("wait " + id + " --timeout 60");
  EXPECT_EQ(wait_rc, 5) << wait_out << read(folder.path / "err");
  EXPECT_NE(wait_out.find(id + " ENVELOPE"), std::string::npos) << wait_out;
  auto [status_rc, status_json] = client("status " + id + " --json");
  ASSERT_EQ(status_rc, 0);
  const auto s = nlohmann::json::parse(status_json);
  EXPECT_EQ(s["state"], "ENVELOPE");
  EXPECT_EQ(s["exit_code"], 5);
  EXPECT_NE(s["message"].get<std::string>().find("left its envelope"), std::string::npos) << s;
  EXPECT_TRUE(fs::is_regular_file(spool().job_folder(id) / "results" / "trajectory.csv"));
  const fs::path out = folder.path / "fetched";
  auto [fetch_rc, fetch_out] = client("fetch " + id + " csv --out " + out.string());
  EXPECT_EQ(fetch_rc, 0) << fetch_out;
  EXPECT_TRUE(fs::exists(out / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(out / "trajectory.csv-metadata.json")) << "csv brings the units";
}

TEST_F(Daemon, ClientSubmitsWaitsShowsFetchesAndCancels) {
  run_daemon();
  const fs::path job = folder.path / "tiny.toml";
  std::ofstream(job) << kTinyJob;
  auto [test_rc, test_out] = client("submit " + job.string() + " --test-only");
  EXPECT_EQ(test_rc, 0);
  EXPECT_EQ(spool().list().value().size(), 0u) << "--test-only queues nothing";
  auto [rc, id] = client("submit " + job.string() + " --parsable");
  ASSERT_EQ(rc, 0);
  while (!id.empty() && id.back() == '\n') id.pop_back();
  ASSERT_TRUE(valid_job_id(id)) << id;
  auto [wait_rc, wait_out] = client("wait " + id + " --timeout 60");
  EXPECT_EQ(wait_rc, 0) << wait_out << read(folder.path / "err");
  EXPECT_NE(wait_out.find(id + " COMPLETED"), std::string::npos) << wait_out;
  // Not a terminal: plain progress lines, the stages among them.
  const std::string progress = read(folder.path / "err");
  EXPECT_NE(progress.find("RUNNING"), std::string::npos) << progress;

  auto [status_rc, status_json] = client("status " + id + " --json");
  ASSERT_EQ(status_rc, 0);
  const auto s = nlohmann::json::parse(status_json);
  for (const char* key : {"id", "name", "state", "stage", "progress", "attempts", "exit_code",
                          "message", "submitted", "started", "finished"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  EXPECT_EQ(s["state"], "COMPLETED");
  EXPECT_EQ(s["name"], "tiny");
  EXPECT_EQ(s["exit_code"], 0);
  auto [list_rc, list_json] = client("list --state COMPLETED --json");
  EXPECT_EQ(nlohmann::json::parse(list_json).size(), 1u);
  for (const char* state : {"completed", "Completed"}) {  // states in any case
    auto [any_rc, any_json] = client(std::string("list --json --state ") + state);
    EXPECT_EQ(any_rc, 0) << read(folder.path / "err");
    EXPECT_EQ(nlohmann::json::parse(any_json).size(), 1u) << state;
  }
  auto [table_rc, table] = client("list");
  EXPECT_NE(table.find("COMPLETED"), std::string::npos) << table;
  // The worker's stdout (its results folder) is not in worker.log.
  const std::string worker_log = read(spool().job_folder(id) / "worker.log");
  EXPECT_EQ(worker_log.find(".partial-"), std::string::npos) << worker_log;

  const fs::path out = folder.path / "fetched";
  auto [fetch_rc, fetch_out] = client("fetch " + id + " video --out " + out.string());
  EXPECT_EQ(fetch_rc, 0) << fetch_out;
  EXPECT_TRUE(fs::exists(out / "video.mp4"));
  EXPECT_TRUE(fs::exists(out / "still_0.000.png"));
  EXPECT_FALSE(fs::exists(out / "trajectory.csv")) << "only the video was asked for";
  // fetch figures brings every figure the catalogue names, whatever its set, and nothing else.
  std::ofstream(folder.path / "figures.toml")
      << "name = \"figs\"\noutputs = [\"csv\", \"figures\"]\n[simulation]\nduration = 0.3\n"
         "[figures]\nsets = [\"paper\", \"energy\", \"solver\"]\nformats = [\"png\"]\n"
         "width = 300\nheight = 200\ndpi = 50\n";
  auto [figs_rc, figs_id] =
      client("submit " + (folder.path / "figures.toml").string() + " --parsable");
  while (!figs_id.empty() && figs_id.back() == '\n') figs_id.pop_back();
  EXPECT_EQ(client("wait " + figs_id + " --timeout 60").first, 0) << read(folder.path / "err");
  const fs::path figs_out = folder.path / "fetched-figures";
  EXPECT_EQ(client("fetch " + figs_id + " figures --out " + figs_out.string()).first, 0);
  for (const char* name : {"fig1_theta2_tracking.png", "energy_lyapunov.png", "energy_total.png",
                           "solver_step_size.png"}) {
    EXPECT_TRUE(fs::exists(figs_out / name)) << name;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(figs_out), fs::directory_iterator()),
            10);  // 6 paper, 3 energy, 1 solver
  auto [logs_rc, logs] = client("logs " + id);
  EXPECT_NE(logs.find("start attempt 1"), std::string::npos) << logs;
  EXPECT_NE(logs.find("video"), std::string::npos) << "the worker's stderr" << logs;
  EXPECT_EQ(client("cancel " + id).first, 0) << "cancelling a finished job is not an error";

  // wait's exit codes: REJECTED, CANCELLED, and the wait itself timing out.
  const std::string bad = new_job_id();
  std::ofstream(spool_dir / "tmp" / (bad + ".toml")) << "[video]\nfps = 0\n";
  fs::rename(spool_dir / "tmp" / (bad + ".toml"), spool_dir / "new" / (bad + ".toml"));
  EXPECT_EQ(client("wait " + bad + " --timeout 30").first, 6);
  std::ofstream(folder.path / "long.toml") << kLongJob;
  auto [long_rc, long_id] =
      client("submit " + (folder.path / "long.toml").string() + " --parsable");
  while (!long_id.empty() && long_id.back() == '\n') long_id.pop_back();
  EXPECT_EQ(client("wait " + long_id + " --timeout 0.2").first, 9);
  EXPECT_EQ(client("cancel " + long_id).first, 0);
  EXPECT_EQ(client("wait " + long_id + " --timeout 30").first, 7);
  // An invalid file is refused by submit itself, naming the line.
  std::ofstream(folder.path / "bad.toml") << "[video]\nwidth = 641\n";
  EXPECT_EQ(client("submit " + (folder.path / "bad.toml").string()).first, 2);
  EXPECT_NE(read(folder.path / "err").find("bad.toml:2:9: video.width"), std::string::npos);
}

// fetch wrote through links planted in --out DIR and copied links found in results/ (one to
// /etc/shadow was copied out); logs printed the target of a linked worker.log; status and wait
// echoed control characters raw.
TEST_F(Daemon, FetchAndLogsFollowNoLinkAndNothingPrintsControlCharacters) {
  run_daemon();
  const std::string id = submit(kTinyJob);
  ASSERT_EQ(wait_final(id).state, JobState::completed);
  const fs::path job = spool().job_folder(id);
  std::ofstream(folder.path / "secret") << "the secret\n";
  fs::create_symlink(folder.path / "secret", job / "results" / "secret.csv");
  const fs::path out = folder.path / "out";
  fs::create_directories(out);
  std::ofstream(folder.path / "victim") << "victim";
  fs::create_symlink(folder.path / "victim", out / "trajectory.csv");
  auto [rc, text] = client("fetch " + id + " csv --out " + out.string());
  EXPECT_EQ(rc, 0) << text << read(folder.path / "err");
  EXPECT_EQ(read(folder.path / "victim"), "victim");
  EXPECT_FALSE(fs::is_symlink(out / "trajectory.csv"));
  EXPECT_EQ(read(out / "trajectory.csv"), read(job / "results" / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(out / "secret.csv"));

  fs::rename(job / "worker.log", folder.path / "worker.log");
  fs::create_symlink(folder.path / "secret", job / "worker.log");
  auto [logs_rc, logs] = client("logs " + id);
  EXPECT_EQ(logs_rc, 0);
  EXPECT_EQ(logs.find("the secret"), std::string::npos) << logs;
  EXPECT_NE(logs.find("(not a regular file: not shown)"), std::string::npos) << logs;

  // A status whose message and name carry terminal escapes (a job file's text can end up there).
  JobStatus s = *spool().status(id);
  s.name = "n\x1b[2Jx";
  s.message = "m\x1b]0;owned\x07";
  ASSERT_TRUE(write_status(job, s, false));
  for (const std::string& command : {"status " + id, std::string("list"), "wait " + id}) {
    auto [status_rc, shown] = client(command);
    EXPECT_EQ(shown.find('\x1b'), std::string::npos) << command << ": " << shown;
    EXPECT_EQ(shown.find('\x07'), std::string::npos) << command << ": " << shown;
  }
  EXPECT_NE(client("wait " + id).second.find("m\\x1b]0;owned\\x07"), std::string::npos);
}

// fetch ID video of a job without a video printed "fetched 0 files" and left an empty folder; a
// linked result file was skipped without a word.
TEST_F(Daemon, FetchOfAPartAJobHasNotSaysSoAndListsWhatItHas) {
  run_daemon();
  const std::string id =
      submit("name = \"csv-only\"\noutputs = [\"csv\"]\n[simulation]\nduration = 0.3\n");
  ASSERT_EQ(wait_final(id).state, JobState::completed);
  const fs::path out = folder.path / "video-out";
  auto [rc, text] = client("fetch " + id + " video --out " + out.string());
  const std::string err = read(folder.path / "err");
  EXPECT_EQ(rc, 1) << text << err;
  EXPECT_EQ(text.find("fetched 0 files"), std::string::npos) << text;
  EXPECT_NE(err.find(id + " has no video"), std::string::npos) << err;
  EXPECT_NE(err.find("its results hold:"), std::string::npos) << err;
  EXPECT_NE(err.find(" trajectory.csv"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out)) << "a fetch of nothing made its folder";
  // A linked result file is skipped, by name.
  std::ofstream(folder.path / "secret") << "the secret\n";
  fs::create_symlink(folder.path / "secret", spool().job_folder(id) / "results" / "secret.csv");
  auto [csv_rc, csv_text] = client("fetch " + id + " csv --out " + out.string());
  EXPECT_EQ(csv_rc, 0) << csv_text;
  EXPECT_NE(read(folder.path / "err").find("skipped secret.csv"), std::string::npos)
      << read(folder.path / "err");
  EXPECT_FALSE(fs::exists(out / "secret.csv"));
}

TEST_F(Daemon, AJobOverItsWallTimeEndsTimeoutAndSighupReloadsTheLimits) {
  run_daemon("wall_time = 600\n");
  config("wall_time = 1\n");  // rewritten in place; the daemon reads it on SIGHUP
  ASSERT_EQ(kill(daemon, SIGHUP), 0);
  const fs::path log = folder.path / "boomsimd-1.log";
  for (int i = 0; i < 200 && read(log).find("config reloaded") == std::string::npos; ++i) {
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_NE(read(log).find("config reloaded"), std::string::npos) << read(log);
  const std::string id = submit(kLongJob);
  const JobStatus s = wait_final(id);
  EXPECT_EQ(s.state, JobState::timeout) << s.message;
  EXPECT_NE(s.message.find("wall time limit of 1 s"), std::string::npos) << s.message;
  expect_no_partials(id);
  // A broken config on SIGHUP keeps the running one, and says why.
  std::ofstream(folder.path / "boomsimd.toml") << "workers = many\n";
  ASSERT_EQ(kill(daemon, SIGHUP), 0);
  for (int i = 0; i < 200 && read(log).find("keeping the running config") == std::string::npos;
       ++i) {
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_NE(read(log).find("keeping the running config"), std::string::npos) << read(log);
  EXPECT_TRUE(alive());
  // A config file that is gone is no empty config: the running one (wall_time = 1) stays.
  fs::remove(folder.path / "boomsimd.toml");
  ASSERT_EQ(kill(daemon, SIGHUP), 0);
  for (int i = 0; i < 200 && read(log).find("cannot read") == std::string::npos; ++i) {
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_NE(read(log).find("keeping the running config: cannot read " +
                           (folder.path / "boomsimd.toml").string()),
            std::string::npos)
      << read(log);
  const JobStatus again = wait_final(submit(kLongJob));
  EXPECT_EQ(again.state, JobState::timeout) << again.message;
  EXPECT_TRUE(alive());
}

// A status.json that is not JSON, or whose fields have the wrong types, shows as UNREADABLE with
// the reason (never as PENDING), does not take the daemon down, and other jobs still run.
TEST_F(Daemon, ABrokenStatusFileShowsAsUnreadableAndTheDaemonLives) {
  ASSERT_TRUE(spool().create());
  const std::vector<std::pair<std::string, std::string>> broken = {
      {"{not json", "not valid JSON"},
      {R"({"id": "x", "state": "RUNNING", "attempts": "three"})", "attempts: expected an integer"},
      {R"({"state": 7})", "state: expected one of"},
      {R"({"state": "DONE"})", "state: expected one of"},
  };
  std::vector<std::string> ids;
  for (const auto& [text, why] : broken) {
    const std::string id = new_job_id();
    fs::create_directories(spool().job_folder(id));
    std::ofstream(spool().job_folder(id) / "job.toml") << kTinyJob;
    std::ofstream(spool().job_folder(id) / "status.json") << text;
    ids.push_back(id);
    const auto s = spool().status(id);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->state, JobState::unreadable) << text;
    EXPECT_NE(s->message.find(why), std::string::npos) << s->message;
  }
  run_daemon();
  const JobStatus ok = wait_final(submit(kTinyJob));
  EXPECT_EQ(ok.state, JobState::completed) << ok.message;
  EXPECT_TRUE(alive());
  int listed = 0;
  const std::vector<JobStatus> all = spool().list().value();
  for (const JobStatus& s : all) listed += s.state == JobState::unreadable;
  EXPECT_EQ(listed, 4);
  for (const std::string& id : ids) {
    EXPECT_FALSE(fs::exists(spool().job_folder(id) / "results")) << "a broken job is not run";
  }
  EXPECT_NE(read(folder.path / "boomsimd-1.log").find("status.json"), std::string::npos);
}

TEST(DaemonArguments, AreCheckedWithAClearError) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--workers", "many"},
                                               {"--workers", "-1"},
                                               {"--workers", "3x"},
                                               {"--workers"},
                                               {"--bogus", "1"},
                                               {"stray"}}) {
    const pid_t pid = fork();
    if (pid == 0) {
      std::freopen("/dev/null", "w", stderr);
      std::vector<char*> argv{const_cast<char*>(BOOMSIMD_BINARY)};
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(BOOMSIMD_BINARY, argv.data());
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << args.front();
  }
}

// A daemon config goes through the job files' depth guard: 35,000 dotted keys are refused at
// their line and key, at the start (exit 2) and on SIGHUP (the running config is kept).
TEST_F(Daemon, ADeeplyNestedConfigIsRefusedWithLineAndKeyAtStartAndOnReload) {
  std::string deep = "x";
  for (int i = 0; i < 35000; ++i) deep += ".a";
  deep += " = 1\n";
  const fs::path deep_config = folder.path / "deep.toml";
  std::ofstream(deep_config) << "workers = 1\n" << deep;
  const pid_t refused = start(deep_config);
  int status = 0;
  ASSERT_EQ(waitpid(refused, &status, 0), refused);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status;
  const std::string first_log = read(folder.path / "boomsimd-1.log");
  EXPECT_NE(first_log.find("deep.toml:2:1: x.a.a.a"), std::string::npos)
      << first_log.substr(0, 300);
  EXPECT_NE(first_log.find("levels deep; accepted: at most 32"), std::string::npos) << first_log;
  run_daemon();
  ASSERT_TRUE(alive());
  std::ofstream(folder.path / "boomsimd.toml", std::ios::trunc) << deep;
  kill(daemon, SIGHUP);
  const std::string id = submit(kTinyJob);
  EXPECT_EQ(wait_final(id).state, JobState::completed);
  EXPECT_TRUE(alive());
  const std::string log = read(folder.path / "boomsimd-2.log");
  EXPECT_NE(log.find("boomsimd.toml:1:1: x.a.a.a"), std::string::npos) << log.substr(0, 600);
}

TEST_F(Daemon, AFullDiskFailsTheJobWithAClearMessageAndTheDaemonLives) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const testing::SmallDisk disk(spool_dir, "1m");
  ASSERT_EQ(disk.error, "");
  run_daemon();
  const std::string id = submit("name = \"big\"\noutputs = [\"csv\"]\n");  // 1.3 MB of CSV
  const JobStatus s = wait_final(id);
  EXPECT_EQ(s.state, JobState::failed);
  EXPECT_NE(s.message.find("No space left on device"), std::string::npos) << s.message;
  EXPECT_FALSE(fs::exists(spool().job_folder(id) / "results"));
  expect_no_partials(id);
  EXPECT_TRUE(alive());
  EXPECT_EQ(wait_final(submit(kTinyJob)).state, JobState::completed);
  stop(SIGTERM);
}

// The whitespace-separated cells of `boomsim list`'s row for job `id` (empty when none).
std::vector<std::string> list_row(const std::string& table, const std::string& id) {
  std::istringstream lines(table);
  for (std::string line; std::getline(lines, line);) {
    if (!line.starts_with(id)) continue;
    std::istringstream words(line);
    std::vector<std::string> cells;
    for (std::string w; words >> w;) cells.push_back(w);
    return cells;
  }
  return {};
}

// Off a terminal `wait` printed a line per percent of progress (about 100 for a video job): it
// prints each state change and at most one progress line a minute. The finished job's STAGE
// column read "publish": it shows its final state.
TEST_F(Daemon, WaitOffATerminalLogsStateChangesAndAFinishedJobsStageIsItsState) {
  run_daemon();
  std::ofstream(folder.path / "long.toml") << kLongJob;
  auto [rc, id] = client("submit " + (folder.path / "long.toml").string() + " --parsable");
  ASSERT_EQ(rc, 0);
  while (!id.empty() && id.back() == '\n') id.pop_back();
  const auto started = std::chrono::steady_clock::now();
  auto [wait_rc, wait_out] = client("wait " + id + " --timeout 120");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_EQ(wait_rc, 0) << wait_out << read(folder.path / "err");
  const std::string log = read(folder.path / "err");
  const auto lines = std::count(log.begin(), log.end(), '\n');
  // PENDING, RUNNING, COMPLETING, COMPLETED, and a progress line for each minute waited.
  EXPECT_LE(lines, 4 + static_cast<long>(seconds / 60)) << seconds << " s:\n" << log;
  EXPECT_NE(log.find("RUNNING"), std::string::npos) << log;
  EXPECT_NE(log.find("COMPLETED"), std::string::npos) << log;
  std::cout << "wait printed " << lines << " lines in " << seconds << " s\n";
  const std::string help = client("wait --help").second;  // it said "5 FAILED"
  EXPECT_NE(help.find("at most one progress line a minute"), std::string::npos) << help;
  EXPECT_NE(help.find("5 ENVELOPE"), std::string::npos) << help;
  EXPECT_NE(help.find("10 FAILED"), std::string::npos) << help;
  const std::vector<std::string> row = list_row(client("list").second, id);
  ASSERT_GE(row.size(), 5u) << client("list").second;
  EXPECT_EQ(row[3], "COMPLETED");
  EXPECT_EQ(row[4], "COMPLETED") << "STAGE";
  EXPECT_EQ(spool().status(id)->stage, "");
}

// A job a daemon stopped (SIGTERM, grace over) went back to PENDING still showing "video 43%".
TEST_F(Daemon, APendingJobAfterADaemonStopShowsNoStaleStage) {
  run_daemon("grace_period = 0.3\n");
  const std::string id = submit(kLongJob);
  const auto until = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < until) {
    const auto s = spool().status(id);
    if (s && s->stage == "video" && s->progress > 0) break;
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(spool().status(id)->stage, "video");
  const int status = stop(SIGTERM);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const JobStatus s = *spool().status(id);
  EXPECT_EQ(s.state, JobState::pending) << s.message;
  EXPECT_EQ(s.stage, "");
  EXPECT_EQ(s.progress, 0);
  const std::string table = client("list").second;
  const std::vector<std::string> row = list_row(table, id);
  ASSERT_GE(row.size(), 4u) << table;
  EXPECT_EQ(row[3], "PENDING");
  const std::string line = table.substr(table.find(id));
  EXPECT_EQ(line.substr(0, line.find('\n')).find('%'), std::string::npos) << table;
  EXPECT_EQ(line.substr(0, line.find('\n')).find("video"), std::string::npos) << table;
}

// A folder in jobs/ of another uid (the daemon leaves it alone) was listed PENDING for ever and
// `wait` waited for ever: it shows as FOREIGN, saying whose it is, and `wait` and `cancel` end.
TEST_F(Daemon, AJobsFolderOfAnotherUidShowsAsForeign) {
  if (geteuid() != 0) GTEST_SKIP() << "another user's folder needs root to make";
  ASSERT_TRUE(spool().create());
  const std::string foreign = new_job_id();
  fs::create_directory(spool().job_folder(foreign));
  std::ofstream(spool().job_folder(foreign) / "job.toml") << "name = \"left\"\n";
  ASSERT_EQ(chown(spool().job_folder(foreign).c_str(), kAlice, kAlice), 0);
  run_daemon();
  std::this_thread::sleep_for(1s);  // rescans
  const std::string table = client("list").second;
  const std::vector<std::string> row = list_row(table, foreign);
  ASSERT_GE(row.size(), 4u) << table;
  EXPECT_EQ(row[3], "FOREIGN") << table;
  EXPECT_NE(table.find("is a folder of uid 12345"), std::string::npos) << table;
  EXPECT_NE(table.find("never runs"), std::string::npos) << table;
  const auto started = std::chrono::steady_clock::now();
  EXPECT_EQ(client("wait " + foreign + " --timeout 30").first, 1);
  EXPECT_LT(std::chrono::steady_clock::now() - started, 10s);
  EXPECT_NE(read(folder.path / "err").find("not a job folder boomsimd made"), std::string::npos)
      << read(folder.path / "err");
  EXPECT_EQ(client("cancel " + foreign).first, 1);
  auto [status_rc, status_json] = client("status " + foreign + " --json");
  EXPECT_EQ(status_rc, 0) << read(folder.path / "err");
  EXPECT_EQ(nlohmann::json::parse(status_json)["state"], "FOREIGN") << status_json;
  EXPECT_TRUE(alive());
}

// A vehicle's job through the daemon: clamped-free booms (vehicle-clamped.toml's, shortened to a
// 4 s run with one quick move and no wind), every output. Its results show the platform swaying:
// trajectory.csv's sway_x, sway_y are the platform's displacement from the rigid kinematics of
// its own θ1, θ2 columns (recomputed here from the lengths), tip1, tip2 the tip deflections
// q_j1 + q_j2 (the modes are normalised to φ(l) = 1), and with boom 2 starting straight it sags
// towards the cantilever's static tip deflection under its weight and the load; metrics.json's
// platform_sway.peak is the largest |sway| of the CSV, and the report and figures carry it.
const char* kClampedJob =
    "name = \"clamped\"\noutputs = [\"csv\", \"figures\", \"video\", \"report\"]\n"
    "[vehicle]\nmodel = \"full\"\nmodes = \"clamped-free\"\nEI1 = 2.0e7\nEI2 = 5.0e6\n"
    "load = 200\ndamping = 0.02\n[initial]\nplatform = [4.0, 10.0]\n"
    "[reference]\nkind = \"platform-path\"\nwaypoints = [[4.0, 10.0], [4.6, 10.3]]\n"
    "max_speed = 1.0\nmax_accel = 2.0\nstart_time = 0.3\n[controller]\nkind = \"pd\"\n"
    "[simulation]\nduration = 4.0\n"
    "[figures]\nsets = [\"sway\"]\nformats = [\"png\"]\nwidth = 300\nheight = 200\ndpi = 50\n"
    "[video]\nwidth = 96\nheight = 64\nfps = 10\nstills = [0.0]\n";

// trajectory.csv's columns by name.
std::map<std::string, std::vector<double>> read_columns(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream header(line); std::getline(header, line, ',');) names.push_back(line);
  std::map<std::string, std::vector<double>> out;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    for (std::size_t k = 0; k < names.size() && std::getline(row, line, ','); ++k)
      out[names[k]].push_back(std::stod(line));
  }
  return out;
}

TEST_F(Daemon, AClampedFreeJobRunsThroughEveryOutputWithThePlatformSwaying) {
  run_daemon();
  const std::string id = submit(kClampedJob);
  const JobStatus s = wait_final(id, 120s);
  ASSERT_EQ(s.state, JobState::completed)
      << s.message << read(spool().job_folder(id) / "worker.log");
  ASSERT_NO_FATAL_FAILURE(expect_complete_results(id));
  const fs::path results = spool().job_folder(id) / "results";
  auto c = read_columns(results / "trajectory.csv");
  for (const char* name : {"t", "theta1", "theta2", "q11", "q12", "q21", "q22", "x", "y", "sway_x",
                           "sway_y", "tip1", "tip2"})
    ASSERT_EQ(c[name].size(), c["t"].size()) << name;
  const std::size_t n = c["t"].size();
  ASSERT_GT(n, 100u);
  // The defaults' lengths, masses, gravity (docs/JOB-KEYS.md).
  const double l1 = 7.5, l2 = 8.5, m2 = 550, load = 200, g = 9.81, EI2 = 5.0e6;
  double peak_sway = 0, peak_tip[2] = {0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const double t1 = c["theta1"][i], t2 = c["theta2"][i];
    const double rigid_x = l1 * std::cos(t1) + l2 * std::cos(t2);
    const double rigid_y = l1 * std::sin(t1) + l2 * std::sin(t2);
    // The CSV's 17 significant digits: agreement to 1e-12 m at 10 m.
    EXPECT_NEAR(c["sway_x"][i], c["x"][i] - rigid_x, 1e-12) << c["t"][i];
    EXPECT_NEAR(c["sway_y"][i], c["y"][i] - rigid_y, 1e-12) << c["t"][i];
    EXPECT_NEAR(c["tip1"][i], c["q11"][i] + c["q12"][i], 1e-15) << c["t"][i];
    EXPECT_NEAR(c["tip2"][i], c["q21"][i] + c["q22"][i], 1e-15) << c["t"][i];
    // Each tip deflection moves the platform along its boom's normal (−sin θ, cos θ).
    EXPECT_NEAR(c["sway_x"][i], -c["tip1"][i] * std::sin(t1) - c["tip2"][i] * std::sin(t2), 1e-9);
    EXPECT_NEAR(c["sway_y"][i], c["tip1"][i] * std::cos(t1) + c["tip2"][i] * std::cos(t2), 1e-9);
    peak_sway = std::max(peak_sway, std::hypot(c["sway_x"][i], c["sway_y"][i]));
    for (int j = 0; j < 2; ++j)
      peak_tip[j] = std::max(peak_tip[j], std::abs(c[j ? "tip2" : "tip1"][i]));
  }
  EXPECT_NEAR(std::hypot(c["sway_x"].front(), c["sway_y"].front()), 0, 1e-12) << "straight at 0";
  // Boom 2 as a cantilever at θ2(0) under its weight and the load (Euler-Bernoulli): the tip
  // sags by cos θ2 g (ρ l⁴/8 + M l³/3)/EI. Released straight with 2 % damping it swings about
  // that value: its peak is above it, and below twice it but for what the move adds (25 %).
  const double sag2 = std::cos(c["theta2"].front()) * g *
                      (m2 / l2 * std::pow(l2, 4) / 8 + load * std::pow(l2, 3) / 3) / EI2;
  EXPECT_GT(peak_tip[1], sag2);
  EXPECT_LT(peak_tip[1], 2.5 * sag2);
  EXPECT_GT(peak_tip[0], 0.0);

  const auto m = nlohmann::json::parse(read(results / "metrics.json"));
  ASSERT_TRUE(m.contains("platform_sway"));
  const auto& sway = m["platform_sway"];
  EXPECT_TRUE(sway["applies"].get<bool>()) << sway.dump();
  EXPECT_NEAR(sway["peak"].get<double>(), peak_sway, 1e-12 * peak_sway);
  EXPECT_NEAR(sway["peak_tip_deflection"]["boom2"].get<double>(), peak_tip[1], 1e-15);
  EXPECT_GT(sway["rms"].get<double>(), 0.0);
  bool after_move = false;
  for (const auto& a : sway["after"])
    after_move |= a["event"].get<std::string>().ends_with(" ends") && a["residual"] > 0;
  EXPECT_TRUE(after_move) << sway.dump();
  const auto manifest = nlohmann::json::parse(read(results / "manifest.json"));
  EXPECT_TRUE(manifest["frequencies"]["cantilever"]["applies"].get<bool>());
  std::set<std::string> files;
  for (const auto& f : manifest["outputs"]) files.insert(f["name"].get<std::string>());
  for (const char* name : {"trajectory.csv", "metrics.json", "report.html", "video.mp4",
                           "sway_platform.png", "sway_tip_deflection.png"})
    EXPECT_TRUE(files.count(name)) << name;
  const std::string report = read(results / "report.html");
  EXPECT_NE(report.find("peak platform sway"), std::string::npos);
  EXPECT_NE(report.find("<h2>Frequencies</h2>"), std::string::npos);
  EXPECT_TRUE(alive());
}

}  // namespace
}  // namespace boomsim::server
