// Tests server/daemon/recovery.cc on job folders a "previous daemon" left: the log stands, a lost
// worker is no attempt (up to max_lost), complete results are COMPLETED; records and reader agree.
#include "server/daemon/recovery.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "server/daemon/daemon_internal.h"
#include "server/daemon/queue.h"
#include "tests/temp_folder.h"

namespace boomsim::server::boomsimd {
namespace {

namespace fs = std::filesystem;
using boomsim::testing::read_text;

const std::string kId = "20261214T183535.123456Z-3f9a1c";

TEST(LoggedTransition, AFinalStateOrARequeueIsReadBack) {
  auto done = parse_logged_transition("2026-12-14T18:40:00.000Z finish COMPLETED");
  ASSERT_TRUE(done);
  EXPECT_EQ(done->state, JobState::completed);
  EXPECT_EQ(done->message, "");
  EXPECT_EQ(done->time, "2026-12-14T18:40:00.000Z");
  auto failed = parse_logged_transition("T finish FAILED: cannot publish: No space: left");
  ASSERT_TRUE(failed);
  EXPECT_EQ(failed->state, JobState::failed);
  EXPECT_EQ(failed->message, "cannot publish: No space: left");  // split at the first ": "
  auto requeued = parse_logged_transition("T requeue: worker killed by signal 9 (SIGKILL)");
  ASSERT_TRUE(requeued);
  EXPECT_EQ(requeued->state, JobState::pending);
  EXPECT_EQ(requeued->message, "worker killed by signal 9 (SIGKILL)");
}

TEST(LoggedTransition, AnythingElseIsNoTransition) {
  for (const char* line :
       {"", "finish COMPLETED", "T start attempt 1, worker pid 42", "T submit (submitted x)",
        "T finish RUNNING", "T finish PENDING", "T finish UNREADABLE", "T finish DONE",
        "T cancel refused: asked by uid 7, not the owner"}) {
    EXPECT_FALSE(parse_logged_transition(line)) << line;
  }
}

TEST(LostWorker, DoesNotCountAsAnAttemptButIsCounted) {
  JobStatus s;
  s.attempts = 1;
  count_lost_worker(s);
  EXPECT_EQ(s.attempts, 0);
  EXPECT_EQ(s.lost, 1);
  EXPECT_EQ(lost_worker_why(s), "the daemon stopped while it ran (worker lost 1 time)");
  count_lost_worker(s);
  EXPECT_EQ(s.attempts, 0);  // never below zero
  EXPECT_EQ(lost_worker_why(s), "the daemon stopped while it ran (worker lost 2 times)");
}

// A spool with one job folder as a previous daemon left it.
class Recovery : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(spool.create());
    fs::create_directory(folder);
    std::ofstream(folder / "job.toml") << "[simulation]\nduration = 1\n";
  }
  void left_running(int attempts, const std::string& last_event) {
    JobStatus s;
    s.id = kId;
    s.state = JobState::running;
    s.attempts = attempts;
    s.worker_pid = 0;  // no worker to kill: none is started here
    ASSERT_TRUE(write_status(folder, s, false));
    std::ofstream(folder / "events.log") << "T0 submit (submitted x by uid 0)\n"
                                         << last_event << "\n";
  }
  JobStatus status() const { return *spool.status(kId); }

  boomsim::testing::TempFolder temp;
  Spool spool{temp.path / "spool"};
  fs::path folder = spool.job_folder(kId);
  DaemonConfig config;
};

TEST_F(Recovery, ALostWorkerIsRequeuedWithoutCountingItsAttempt) {
  left_running(1, "T1 start attempt 1, worker pid 123");
  fs::create_directory(folder / ".partial-1");
  Daemon d(spool, config, "", -1);
  recover(d);
  const JobStatus s = status();
  EXPECT_EQ(s.state, JobState::pending);
  EXPECT_EQ(s.attempts, 0);
  EXPECT_EQ(s.lost, 1);
  EXPECT_EQ(s.message, "the daemon stopped while it ran (worker lost 1 time); requeued");
  EXPECT_TRUE(d.queue().contains(kId));
  EXPECT_FALSE(fs::exists(folder / ".partial-1"));
  const std::string event = last_line(folder / "events.log");
  EXPECT_TRUE(event.ends_with(" requeue: the daemon stopped while it ran (worker lost 1 time)"))
      << event;
}

TEST_F(Recovery, AJobThatKeepsTakingTheDaemonDownFailsBeyondMaxLost) {
  left_running(1, "T1 start attempt 1, worker pid 123");
  config.max_lost = 0;
  Daemon d(spool, config, "", -1);
  recover(d);
  EXPECT_EQ(status().state, JobState::failed);
  EXPECT_EQ(status().message,
            "the daemon stopped while it ran (worker lost 1 time); more than max_lost = 0");
  EXPECT_TRUE(d.finished.count(kId));
  EXPECT_FALSE(d.queue().contains(kId));
}

TEST_F(Recovery, CompleteResultsAreCompleted) {
  left_running(1, "T1 start attempt 1, worker pid 123");
  fs::create_directories(folder / "results");
  std::ofstream(folder / "results" / "manifest.json") << "{}";
  Daemon d(spool, config, "", -1);
  recover(d);
  EXPECT_EQ(status().state, JobState::completed);
  EXPECT_FALSE(d.queue().contains(kId));
}

TEST_F(Recovery, AStateLoggedButNotRecordedStandsAndIsNotLoggedTwice) {
  left_running(1, "2026-12-14T18:40:00.000Z finish CANCELLED: cancelled while running");
  const std::string events = read_text(folder / "events.log");
  Daemon d(spool, config, "", -1);
  recover(d);
  EXPECT_EQ(status().state, JobState::cancelled);
  EXPECT_EQ(status().message, "cancelled while running");
  EXPECT_EQ(status().finished, "2026-12-14T18:40:00.000Z");
  EXPECT_EQ(read_text(folder / "events.log"), events);
  EXPECT_TRUE(d.finished.count(kId));
}

TEST_F(Recovery, AStopLoggedButNotRecordedPutsTheJobBackUncounted) {
  left_running(2, std::string("T1 requeue: ") + kDaemonStopping);
  const std::string events = read_text(folder / "events.log");
  Daemon d(spool, config, "", -1);
  recover(d);
  EXPECT_EQ(status().state, JobState::pending);
  EXPECT_EQ(status().attempts, 1);
  EXPECT_EQ(status().message, kStoppedMessage);
  EXPECT_TRUE(d.queue().contains(kId));
  EXPECT_EQ(read_text(folder / "events.log"), events);
}

TEST_F(Recovery, AFolderClaimedHalfWayIsRemovedUnlessItsJobIsStillInNew) {
  fs::remove(folder / "job.toml");
  Daemon d(spool, config, "", -1);
  std::ofstream(spool.incoming() / (kId + ".toml")) << "[simulation]\n";
  recover(d);
  EXPECT_TRUE(fs::exists(folder));  // the rescan finishes the claim
  fs::remove(spool.incoming() / (kId + ".toml"));
  recover(d);
  EXPECT_FALSE(fs::exists(folder));
}

TEST_F(Recovery, WhatTheRecordsWriteIsWhatRecoveryReads) {
  Daemon d(spool, config, "", -1);
  JobStatus s;
  s.id = kId;
  d.finish(folder, s, JobState::failed, "boomsim run exited: code 1");
  auto logged = parse_logged_transition(last_line(folder / "events.log"));
  ASSERT_TRUE(logged);
  EXPECT_EQ(logged->state, JobState::failed);
  EXPECT_EQ(logged->message, "boomsim run exited: code 1");
  EXPECT_EQ(logged->time.size(), s.finished.size());
  d.requeue(folder, s, "worker killed by signal 9 (SIGKILL)");
  logged = parse_logged_transition(last_line(folder / "events.log"));
  ASSERT_TRUE(logged);
  EXPECT_EQ(logged->state, JobState::pending);
  EXPECT_EQ(logged->message, "worker killed by signal 9 (SIGKILL)");
}

}  // namespace
}  // namespace boomsim::server::boomsimd
