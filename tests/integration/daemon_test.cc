// Runs real boomsimd processes on real spools: a batch of jobs, kill -9 of the daemon and of a
// worker, invalid and hostile entries in new/, a second daemon, cancellation, SIGTERM, and a full
// disk (a 1 MiB tmpfs). Every test is bounded in time.
#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/spool.h"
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

  // The daemon's config: quick rescans and settling for the tests, then `extra` (whose keys
  // replace the defaults').
  fs::path config(const std::string& extra = "") {
    const fs::path c = folder.path / "boomsimd.toml";
    std::ofstream out(c);
    for (const char* line : {"workers = 2", "rescan_interval = 0.2", "settle_time = 0.3",
                             "cancel_grace = 1", "max_pixels = 921600"}) {
      const std::string key = std::string(line).substr(0, std::string(line).find(' '));
      if (extra.find(key + " =") == std::string::npos) out << line << "\n";
    }
    out << extra;
    return c;
  }

  pid_t start(const fs::path& config_file, const std::vector<std::string>& more = {}) {
    const fs::path log = folder.path / ("boomsimd-" + std::to_string(++daemon_count) + ".log");
    const pid_t pid = fork();
    if (pid == 0) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      dup2(fd, STDERR_FILENO);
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
      EXPECT_EQ(e.path().filename().string().rfind(".partial", 0), std::string::npos) << e.path();
    }
  }

  int count_lines(const fs::path& file, const std::string& word) {
    std::ifstream in(file);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) n += line.find(word) != std::string::npos;
    return n;
  }
};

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
  EXPECT_EQ(spool().list().size(), 20u);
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
  EXPECT_EQ(spool().list().size(), 12u);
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
  EXPECT_EQ(count_lines(spool().job_folder(id) / "events.log", "start attempt"), 0);
  // Over the server's limits: rejected before running too.
  const std::string big = submit("[video]\nwidth = 1920\nheight = 1080\n");
  EXPECT_EQ(wait_final(big).state, JobState::rejected);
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

TEST_F(Daemon, AFullDiskFailsTheJobWithAClearMessageAndTheDaemonLives) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  fs::create_directories(spool_dir);
  ASSERT_EQ(mount("tmpfs", spool_dir.c_str(), "tmpfs", 0, "size=1m"), 0) << std::strerror(errno);
  struct Unmount {
    fs::path p;
    ~Unmount() { umount2(p.c_str(), MNT_DETACH); }
  } unmount{spool_dir};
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

}  // namespace
}  // namespace boomsim::server
