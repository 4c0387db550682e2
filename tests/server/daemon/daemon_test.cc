// Tests server/daemon/daemon.cc without a daemon: the job records every part writes, the folders
// it adopts, its file and process helpers (tests/integration/daemon_test.cc runs real daemons).
#include "server/daemon/daemon_internal.h"

#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "server/daemon/queue.h"
#include "tests/temp_folder.h"

namespace boomsim::server::boomsimd {
namespace {

namespace fs = std::filesystem;

const std::string kId = "20261214T183535.123456Z-3f9a1c";

TEST(JobRecords, ARequeueClearsTheWorkerAndCountsTheRequeue) {
  JobStatus s;
  s.state = JobState::running;
  s.attempts = 2;
  s.worker_pid = 42;
  s.worker_start = 7;
  s.stage = "video";
  s.progress = 0.5;
  mark_requeued(s, "worker killed by signal 9 (SIGKILL)");
  EXPECT_EQ(s.state, JobState::pending);
  EXPECT_EQ(s.requeues, 1);
  EXPECT_EQ(s.attempts, 2);  // the attempt counts
  EXPECT_EQ(s.message, "worker killed by signal 9 (SIGKILL); requeued");
  EXPECT_EQ(s.worker_pid, 0);
  EXPECT_EQ(s.worker_start, 0u);
  EXPECT_EQ(s.stage, "");
  EXPECT_EQ(s.progress, 0);
}

TEST(JobRecords, AStoppedJobsAttemptDoesNotCountAndItsStageIsCleared) {
  JobStatus s;
  s.state = JobState::running;
  s.attempts = 1;
  s.worker_pid = 42;
  s.stage = "video";  // a PENDING job after a daemon stop showed "video 43%"
  s.progress = 0.43;
  mark_stopped(s);
  EXPECT_EQ(s.state, JobState::pending);
  EXPECT_EQ(s.stage, "");
  EXPECT_EQ(s.progress, 0);
  EXPECT_EQ(s.attempts, 0);
  EXPECT_EQ(s.requeues, 0);
  EXPECT_EQ(s.message, kStoppedMessage);
  EXPECT_EQ(s.worker_pid, 0);
  mark_stopped(s);
  EXPECT_EQ(s.attempts, 0);
}

class Records : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(spool.create());
    fs::create_directory(folder);
  }
  JobStatus status() const { return *spool.status(kId); }

  boomsim::testing::TempFolder temp;
  Spool spool{temp.path / "spool"};
  fs::path folder = spool.job_folder(kId);
  DaemonConfig config;
};

TEST_F(Records, AFinalStateIsLoggedAndRecordedAndKnownFinished) {
  Daemon d(spool, config, "", -1);
  JobStatus s;
  s.id = kId;
  s.state = JobState::running;
  s.worker_pid = 42;
  d.finish(folder, s, JobState::timeout, "wall time limit of 60 s");
  EXPECT_EQ(status().state, JobState::timeout);
  EXPECT_EQ(status().message, "wall time limit of 60 s");
  EXPECT_EQ(status().worker_pid, 0);
  EXPECT_FALSE(status().finished.empty());
  EXPECT_TRUE(
      last_line(folder / "events.log").ends_with(" finish TIMEOUT: wall time limit of 60 s"));
  EXPECT_TRUE(d.finished.count(kId));
  d.finish(folder, s, JobState::completed, "");
  EXPECT_TRUE(last_line(folder / "events.log").ends_with(" finish COMPLETED"));
}

TEST_F(Records, AJobIsRequeuedUntilItHasNoAttemptsLeft) {
  config.max_attempts = 2;
  Daemon d(spool, config, "", -1);
  JobStatus s;
  s.id = kId;
  s.attempts = 1;
  d.requeue_or_fail(folder, s, "worker killed by signal 9 (SIGKILL)");
  EXPECT_EQ(status().state, JobState::pending);
  EXPECT_EQ(status().requeues, 1);
  EXPECT_TRUE(d.queue().contains(kId));
  s.attempts = 2;
  d.requeue_or_fail(folder, s, "worker killed by signal 9 (SIGKILL)");
  EXPECT_EQ(status().state, JobState::failed);
  EXPECT_EQ(status().message, "worker killed by signal 9 (SIGKILL); 2 attempts, no more allowed");
}

TEST_F(Records, OnlyItsOwnFoldersAreAdoptedAndAForeignOneIsLoggedOnce) {
  Daemon d(spool, config, "", -1);
  EXPECT_TRUE(d.adoptable(folder));
  const fs::path link = spool.job_folder("20261214T183535.123456Z-000000");
  fs::create_directory_symlink(folder, link);
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(d.adoptable(link));
  EXPECT_FALSE(d.adoptable(link));
  const std::string logged = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(logged.find("left alone"), logged.rfind("left alone")) << logged;
  EXPECT_NE(logged.find("jobs/20261214T183535.123456Z-000000 is not a job folder"),
            std::string::npos)
      << logged;
}

TEST_F(Records, PartialResultsAreRemovedAndNothingElse) {
  for (const char* name : {".partial-1", ".partial-2", "..partial-2.boomsim-abc123", "results"}) {
    fs::create_directories(folder / name / "sub");
  }
  std::ofstream(folder / "worker.log") << "x\n";
  remove_partials(folder);
  EXPECT_FALSE(fs::exists(folder / ".partial-1"));
  EXPECT_FALSE(fs::exists(folder / ".partial-2"));
  EXPECT_FALSE(fs::exists(folder / "..partial-2.boomsim-abc123"));
  EXPECT_TRUE(fs::exists(folder / "results" / "sub"));
  EXPECT_TRUE(fs::exists(folder / "worker.log"));
}

// A job folder that cannot be listed (here a file in its place) is a warning naming it, once; the
// daemon goes on (the state is still written).
TEST_F(Records, PartialResultsThatCannotBeListedAreAWarningNamingTheFolder) {
  const fs::path not_a_folder = folder / "not-a-folder";
  std::ofstream(not_a_folder) << "x\n";
  ::testing::internal::CaptureStderr();
  remove_partials(not_a_folder);
  remove_partials(folder / "gone");  // a folder already gone is nothing to say
  const std::string logged = ::testing::internal::GetCapturedStderr();
  const std::string expected = "cannot list " + not_a_folder.string() + " for partial results: ";
  EXPECT_NE(logged.find(expected), std::string::npos) << logged;
  EXPECT_EQ(logged.find(expected), logged.rfind(expected)) << logged;
  EXPECT_EQ(logged.find("gone"), std::string::npos) << logged;
}

TEST(LastLine, IsTheLastLineWrittenEscapedAndNeverThroughALink) {
  boomsim::testing::TempFolder temp;
  const fs::path log = temp.path / "worker.log";
  std::ofstream(log)
      << "first\nsimulate 10%\rsimulate 90%\r\nNo space left \x1b[31m on device \n\n";
  EXPECT_EQ(last_line(log), "No space left \\x1b[31m on device");
  std::ofstream(log) << "a\nprogress 1\rprogress 2\r\n";
  EXPECT_EQ(last_line(log), "progress 2");  // what a terminal would show last
  fs::create_symlink(log, temp.path / "link.log");
  EXPECT_EQ(last_line(temp.path / "link.log"), "");
  EXPECT_EQ(last_line(temp.path / "missing.log"), "");
}

TEST(Processes, AreNamedByPidAndStartTime) {
  EXPECT_NE(process_start(getpid()), 0u);
  EXPECT_EQ(process_start(getpid()), process_start(getpid()));
  EXPECT_EQ(process_start(0), 0u);
  EXPECT_EQ(signal_name(SIGTERM), "SIGTERM");
  EXPECT_EQ(signal_name(SIGXCPU), "SIGXCPU");
  EXPECT_EQ(signal_name(200), "200");
}

}  // namespace
}  // namespace boomsim::server::boomsimd
