// Tests server/run/progress.h: what the writer prints, the reader reads back; what a hostile or
// broken worker writes on its pipe is refused; $BOOMSIM_PROGRESS_FD is a checked number.
#include "server/run/progress.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

TEST(Progress, WhatTheWriterPrintsTheReaderReadsBack) {
  for (double f : {0.0, 0.25, 0.999, 1.0}) {
    std::string line = progress_line("video", f);
    ASSERT_EQ(line.back(), '\n');
    line.pop_back();
    const auto update = parse_progress_line(line);
    ASSERT_TRUE(update) << line;
    EXPECT_EQ(update->stage, "video");
    EXPECT_NEAR(update->fraction, f, 5e-4);
  }
}

TEST(Progress, LinesThatAreNotTheProtocolAreRefused) {
  for (const char* line :
       {"", "video", "video ", " 0.5", "video 1.5", "video -0.1", "video nan", "video 0.5x",
        "Video 0.5", "vi/deo 0.5", "video 0.5 0.6", "averyveryveryveryveryverylongstagename 0.5"}) {
    EXPECT_FALSE(parse_progress_line(line)) << "'" << line << "'";
  }
}

TEST(Progress, TheDescriptorVariableIsAnOpenDescriptorOrAnError) {
  for (const char* bad : {"x", "-1", "2", "3.5", "99999"}) {
    setenv(kProgressFdVariable, bad, 1);
    auto line = ProgressLine::open();
    EXPECT_FALSE(line) << bad;
    if (!line) {
      EXPECT_NE(line.error().find(kProgressFdVariable), std::string::npos);
    }
    EXPECT_EQ(std::getenv(kProgressFdVariable), nullptr) << "unset after reading";
  }
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const int fd = fcntl(fds[1], F_DUPFD, 10);  // 3 or more
  close(fds[1]);
  setenv(kProgressFdVariable, std::to_string(fd).c_str(), 1);
  {
    auto line = ProgressLine::open();
    ASSERT_TRUE(line) << line.error();
    (*line)->update("simulate", 0.5);
    (*line)->done("simulate", "done");
  }  // closes fd
  char buf[128] = {};
  const ssize_t n = read(fds[0], buf, sizeof buf - 1);
  close(fds[0]);
  ASSERT_GT(n, 0);
  EXPECT_EQ(std::string(buf), "simulate 0.500\nsimulate 1.000\n");
}

}  // namespace
}  // namespace boomsim::server
