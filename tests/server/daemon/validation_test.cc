// Tests server/daemon/validation.cc without starting a validator: how its end and its output make
// the job's name or the reason it is rejected, and the command line that carries the limits.
#include "server/daemon/validation.h"

#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <csignal>

#include <gtest/gtest.h>

namespace boomsim::server::boomsimd {
namespace {

int exited(int code) {
  return W_EXITCODE(code, 0);
}
int killed_by(int sig) {
  return W_EXITCODE(0, sig);
}

TEST(Validation, ExitZeroWithOneLineNamesTheJob) {
  auto name = validation_result("paper-ramp\n", exited(0), false, 10);
  ASSERT_TRUE(name) << name.error();
  EXPECT_EQ(*name, "paper-ramp");
  // Anything else on exit 0 is not a name: rejected, with what was printed.
  auto two = validation_result("a\nb\n", exited(0), false, 10);
  ASSERT_FALSE(two);
  EXPECT_EQ(two.error(), "a\nb");
  auto none = validation_result("", exited(0), false, 10);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error(), "the validator exited with code 0");
}

TEST(Validation, TheProblemsAreKeptWithoutTheSummaryLine) {
  auto problems = validation_result(
      "job.toml:2:7: simulation.duration: got -1; accepted: a finite number > 0\n"
      "boomsim: job.toml is not a valid job (1 problem)\n",
      exited(2), false, 10);
  ASSERT_FALSE(problems);
  EXPECT_EQ(problems.error(),
            "job.toml:2:7: simulation.duration: got -1; accepted: a finite number > 0");
  auto silent = validation_result("", exited(3), false, 10);
  ASSERT_FALSE(silent);
  EXPECT_EQ(silent.error(), "the validator exited with code 3");
}

TEST(Validation, ASignalOrTheDeadlineNamesWhatStoppedIt) {
  auto crashed = validation_result("half a line", killed_by(SIGSEGV), false, 10);
  ASSERT_FALSE(crashed);
  EXPECT_EQ(crashed.error(),
            "job.toml could not be validated: the validator was killed by SIGSEGV");
  // Killed at validate_time (SIGKILL): the deadline is named, not the signal.
  auto late = validation_result("", killed_by(SIGKILL), true, 2.5);
  ASSERT_FALSE(late);
  EXPECT_EQ(late.error(), "validating job.toml took more than 2.5 s (validate_time)");
}

TEST(Validation, WhatTheValidatorPrintedIsEscapedAndBounded) {
  auto escaped = validation_result("bad \x1b[2J key\n", exited(2), false, 10);
  ASSERT_FALSE(escaped);
  EXPECT_EQ(escaped.error(), "bad \\x1b[2J key");
  std::string many;
  for (int i = 0; i < 30; ++i) many += "problem " + std::to_string(i) + "\n";
  auto bounded = validation_result(many, exited(2), false, 10);
  ASSERT_FALSE(bounded);
  EXPECT_EQ(std::count(bounded.error().begin(), bounded.error().end(), '\n'), kMaxMessageLines);
  EXPECT_TRUE(bounded.error().ends_with("problem 19\n...")) << bounded.error();
}

TEST(Validation, TheValidatorGetsThisServersLimits) {
  DaemonConfig config;
  config.worker = "/opt/boomsim";
  config.limits.max_duration = 120;
  config.limits.max_pixels = 921600;
  config.limits.max_fps = 30;
  config.limits.max_frames = 5000;
  config.limits.max_steps = 1000;
  config.validate_time = 4;
  config.plugin_dirs = {"/srv/laws", "/opt/laws"};
  const ChildSpec spec = validator_spec(config, "/spool/jobs/x", 9);
  EXPECT_EQ(spec.argv, (std::vector<std::string>{
                           "/opt/boomsim", "validate", "job.toml", "--print-name", "--max-duration",
                           "120", "--max-pixels", "921600", "--max-fps", "30", "--max-frames",
                           "5000", "--max-steps", "1000", "--plugin-dirs", "/srv/laws:/opt/laws"}));
  EXPECT_EQ(spec.folder, "/spool/jobs/x");
  EXPECT_EQ(spec.output_fd, 9);
  EXPECT_FALSE(spec.discard_stdout);  // the name comes on stdout
  EXPECT_EQ(spec.fd3, -1);
  const auto cpu = std::find_if(spec.limits.begin(), spec.limits.end(),
                                [](const ChildSpec::Limit& l) { return l.resource == RLIMIT_CPU; });
  ASSERT_NE(cpu, spec.limits.end());
  EXPECT_EQ(cpu->soft, 4u);  // validate_time, as CPU seconds too
}

// strict = true: the validator child is `boomsim validate --strict`, so a job's warnings reject it.
TEST(Validation, AStrictServerValidatesWithStrict) {
  DaemonConfig config;
  config.worker = "/opt/boomsim";
  EXPECT_NE(validator_spec(config, "/spool/jobs/x", 9).argv.back(), "--strict");
  config.strict = true;
  EXPECT_EQ(validator_spec(config, "/spool/jobs/x", 9).argv.back(), "--strict");
  // What it prints then is the job's warnings: the REJECTED message, without the summary line.
  const auto rejected = validation_result(
      "job.toml:2:10: initial.theta1: warning: 60 rad is beyond ±2π: degrees? the unit is rad\n"
      "boomsim: job.toml: invalid job under --strict (1 warning)\n",
      2 << 8, false, 10);
  ASSERT_FALSE(rejected);
  EXPECT_EQ(
      rejected.error(),
      "job.toml:2:10: initial.theta1: warning: 60 rad is beyond ±2π: degrees? the unit is rad");
}

}  // namespace
}  // namespace boomsim::server::boomsimd
