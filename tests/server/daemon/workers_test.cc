// Tests server/daemon/workers.cc without starting a process: the worker's states and what its exit
// makes of its job, its limits and environment, the progress it reports, who may cancel it.
#include "server/daemon/workers.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "server/run/progress.h"
#include "tests/temp_folder.h"

namespace boomsim::server::boomsimd {
namespace {

using S = WorkerState;
using E = WorkerEvent;

int exited(int code) {
  return W_EXITCODE(code, 0);
}
int killed_by(int sig) {
  return W_EXITCODE(0, sig);
}

TEST(WorkerState, AValidatorIsOnlyEverTimedOut) {
  EXPECT_EQ(next_state(S::validating, E::validate_time_reached), S::validation_timed_out);
  for (E e : {E::cancel_requested, E::wall_time_reached, E::grace_over}) {
    EXPECT_EQ(next_state(S::validating, e), S::validating) << static_cast<int>(e);
    EXPECT_EQ(next_state(S::validation_timed_out, e), S::validation_timed_out);
  }
  EXPECT_TRUE(is_validation(S::validating));
  EXPECT_TRUE(is_validation(S::validation_timed_out));
  for (S s : {S::running, S::cancelling, S::timing_out, S::stopping}) {
    EXPECT_FALSE(is_validation(s));
    EXPECT_EQ(next_state(s, E::validate_time_reached), s);
  }
}

TEST(WorkerState, ARunningWorkerIsCancelledTimedOutOrStopped) {
  EXPECT_EQ(next_state(S::running, E::cancel_requested), S::cancelling);
  EXPECT_EQ(next_state(S::running, E::wall_time_reached), S::timing_out);
  EXPECT_EQ(next_state(S::running, E::grace_over), S::stopping);
}

TEST(WorkerState, ACancellationWinsAndIsMadeOnce) {
  // Cancelled while it times out or stops: it ends CANCELLED.
  EXPECT_EQ(next_state(S::timing_out, E::cancel_requested), S::cancelling);
  EXPECT_EQ(next_state(S::stopping, E::cancel_requested), S::cancelling);
  // Cancelled again: nothing changes (no second TERM).
  EXPECT_EQ(next_state(S::cancelling, E::cancel_requested), S::cancelling);
  // A cancelled or stopping worker does not time out; the end of the grace period changes
  // nothing but a running worker.
  for (S s : {S::cancelling, S::timing_out, S::stopping}) {
    EXPECT_EQ(next_state(s, E::wall_time_reached), s);
    EXPECT_EQ(next_state(s, E::grace_over), s);
  }
}

TEST(WorkerOutcome, WhyAWorkerWasStoppedComesBeforeHowItEnded) {
  for (int status : {exited(0), exited(1), killed_by(SIGKILL), killed_by(SIGXCPU)}) {
    EXPECT_EQ(outcome_of(S::cancelling, status), WorkerOutcome::cancelled);
    EXPECT_EQ(outcome_of(S::timing_out, status), WorkerOutcome::timed_out);
    EXPECT_EQ(outcome_of(S::stopping, status), WorkerOutcome::stopped);
  }
}

TEST(WorkerOutcome, ARunningWorkersExitDecides) {
  EXPECT_EQ(outcome_of(S::running, exited(0)), WorkerOutcome::succeeded);
  EXPECT_EQ(outcome_of(S::running, exited(1)), WorkerOutcome::failed);
  EXPECT_EQ(outcome_of(S::running, exited(2)), WorkerOutcome::failed);
  EXPECT_EQ(outcome_of(S::running, killed_by(SIGXCPU)), WorkerOutcome::over_limit);
  EXPECT_EQ(outcome_of(S::running, killed_by(SIGXFSZ)), WorkerOutcome::over_limit);
  EXPECT_EQ(outcome_of(S::running, killed_by(SIGKILL)), WorkerOutcome::killed);
  EXPECT_EQ(outcome_of(S::running, killed_by(SIGSEGV)), WorkerOutcome::crashed);
  EXPECT_EQ(outcome_of(S::running, killed_by(SIGABRT)), WorkerOutcome::crashed);
  EXPECT_EQ(outcome_of(S::running, killed_by(SIGTERM)), WorkerOutcome::killed);
}

TEST(WorkerLimits, TheCpuLimitIsSignalledBeforeTheKillAndMemoryZeroIsNone) {
  DaemonConfig config;
  config.output_mib = 2;
  config.memory_mib = 0;
  auto limits = worker_limits(config, 9.2);
  auto find = [&](int resource) {
    return std::find_if(limits.begin(), limits.end(),
                        [&](const ChildSpec::Limit& l) { return l.resource == resource; });
  };
  ASSERT_NE(find(RLIMIT_CPU), limits.end());
  EXPECT_EQ(find(RLIMIT_CPU)->soft, 10u);  // rounded up
  EXPECT_EQ(find(RLIMIT_CPU)->hard, 15u);  // SIGXCPU names the limit before SIGKILL
  EXPECT_EQ(find(RLIMIT_FSIZE)->soft, 2u * 1048576);
  EXPECT_EQ(find(RLIMIT_CORE)->hard, 0u);
  EXPECT_EQ(find(RLIMIT_DATA), limits.end());
  config.memory_mib = 16;
  limits = worker_limits(config, 1);
  ASSERT_NE(find(RLIMIT_DATA), limits.end());
  EXPECT_EQ(find(RLIMIT_DATA)->hard, 16u * 1048576);
}

TEST(WorkerSpec, SetsItsOwnProgressDescriptorAndThreadsOverTheDaemons) {
  setenv(kProgressFdVariable, "7", 1);
  setenv("LP_NUM_THREADS", "99", 1);
  DaemonConfig config;
  config.worker = "/opt/boomsim";
  config.llvmpipe_threads = 3;
  const ChildSpec spec = worker_spec(config, "/spool/jobs/x", ".partial-2", 11);
  unsetenv(kProgressFdVariable);
  unsetenv("LP_NUM_THREADS");
  // No plugin_dirs: the worker loads no controller plug-in.
  EXPECT_EQ(spec.argv, (std::vector<std::string>{"/opt/boomsim", "run", "job.toml", "--out",
                                                 ".partial-2", "--plugin-dirs", ""}));
  const auto count = [&](const std::string& prefix) {
    return std::count_if(spec.env.begin(), spec.env.end(),
                         [&](const std::string& e) { return e.starts_with(prefix); });
  };
  EXPECT_EQ(count(std::string(kProgressFdVariable) + "="), 1);
  EXPECT_EQ(count("LP_NUM_THREADS="), 1);
  EXPECT_NE(std::find(spec.env.begin(), spec.env.end(), std::string(kProgressFdVariable) + "=3"),
            spec.env.end());
  EXPECT_NE(std::find(spec.env.begin(), spec.env.end(), "LP_NUM_THREADS=3"), spec.env.end());
  EXPECT_EQ(spec.fd3, 11);
  EXPECT_TRUE(spec.discard_stdout);
  EXPECT_EQ(spec.folder, "/spool/jobs/x");
}

TEST(Progress, IsTakenByWholeLinesAndWrittenOnlyWhenItMatters) {
  JobStatus s;
  s.stage = "start";
  std::string buffer = "simulate 0.250\nsimu";
  EXPECT_TRUE(take_progress(buffer, s));  // a new stage
  EXPECT_EQ(s.stage, "simulate");
  EXPECT_DOUBLE_EQ(s.progress, 0.25);
  EXPECT_EQ(buffer, "simu");  // the half line waits for the rest
  buffer += "late 0.255\n";
  EXPECT_FALSE(take_progress(buffer, s));  // less than 1% more: not worth a write
  EXPECT_DOUBLE_EQ(s.progress, 0.255);
  buffer = "simulate 0.270\n";
  EXPECT_TRUE(take_progress(buffer, s));
  buffer = "not the protocol\nSIMULATE 0.9\n";
  EXPECT_FALSE(take_progress(buffer, s));
  EXPECT_EQ(s.stage, "simulate");
  EXPECT_DOUBLE_EQ(s.progress, 0.27);
  buffer = std::string(5000, 'x');  // no line is that long
  EXPECT_FALSE(take_progress(buffer, s));
  EXPECT_TRUE(buffer.empty());
}

TEST(MayCancel, OnlyTheOwnerRootOrTheDaemonsUserCancels) {
  boomsim::testing::TempFolder temp;
  const auto request = temp.path / "20261214T183535.123456Z-3f9a1c";
  std::ofstream(request).put('\n');
  uid_t asked_by = 12345;
  EXPECT_FALSE(may_cancel(temp.path / "no-such-request", 1000, asked_by));
  // The daemon's own user (root here, or whoever runs the test) may always.
  EXPECT_TRUE(may_cancel(request, 1000, asked_by));
  EXPECT_EQ(asked_by, geteuid());
  if (geteuid() != 0) GTEST_SKIP() << "giving the request to another user needs root";
  ASSERT_EQ(chown(request.c_str(), 4242, 4242), 0);
  EXPECT_TRUE(may_cancel(request, 4242, asked_by));
  EXPECT_EQ(asked_by, 4242u);
  EXPECT_FALSE(may_cancel(request, 4343, asked_by));
  EXPECT_FALSE(may_cancel(request, -1, asked_by));  // owner unknown: only root or the daemon
}

}  // namespace
}  // namespace boomsim::server::boomsimd
