// The drawing commands start again with glibc's huge-page setting: when (the rule, case by case)
// and for real (a boomsim process's environment while it draws, and figures unchanged by it).
#include "server/cli/huge_pages.h"

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tests/child_process.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
constexpr const char* kMadvise = "always [madvise] never\n";

TEST(HugePages, ACommandThatDrawsAsksForThemWhereTheKernelHearsIt) {
  for (const char* command : {"run", "study", "figures", "report", "linearize", "stability"}) {
    EXPECT_EQ(huge_page_tunables(command, nullptr, kMadvise), "glibc.malloc.hugetlb=1") << command;
  }
  EXPECT_EQ(huge_page_tunables("run", "", "[always] madvise never"), "glibc.malloc.hugetlb=1");
  // The user's own tunables are kept, the setting added after them.
  EXPECT_EQ(huge_page_tunables("figures", "glibc.malloc.arena_max=2", kMadvise),
            "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
}

TEST(HugePages, NothingChangesWhereTheyWouldNotHelpOrTheUserChose) {
  for (const char* command : {"validate", "check", "submit", "status", "__study-variant", ""}) {
    EXPECT_FALSE(huge_page_tunables(command, nullptr, kMadvise)) << command;
  }
  EXPECT_FALSE(huge_page_tunables("run", nullptr, "always madvise [never]"));
  EXPECT_FALSE(huge_page_tunables("run", nullptr, ""));  // no such file: no THP in the kernel
  EXPECT_FALSE(huge_page_tunables("run", "glibc.malloc.hugetlb=0", kMadvise));
  EXPECT_FALSE(
      huge_page_tunables("run", "glibc.malloc.hugetlb=2:glibc.malloc.arena_max=2", kMadvise));
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string thp_enabled() {
  return read_all("/sys/kernel/mm/transparent_hugepage/enabled");
}

// GLIBC_TUNABLES as `pid` has it, polled until `wanted` is seen or the process ends (at most
// 60 s): the last value seen ("" where there was none).
std::string tunables_seen(pid_t pid, const std::string& wanted) {
  std::string seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    siginfo_t info{};
    if (waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
        info.si_pid == pid)
      break;  // it has ended (still to be reaped)
    const std::string environ = read_all("/proc/" + std::to_string(pid) + "/environ");
    for (std::size_t at = 0; at < environ.size(); at = environ.find('\0', at) + 1) {
      if (environ.compare(at, 15, "GLIBC_TUNABLES=") == 0)
        seen = environ.substr(at + 15, environ.find('\0', at) - at - 15);
      if (environ.find('\0', at) == std::string::npos) break;
    }
    if (seen == wanted) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return seen;
}

class HugePagesCli : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("GLIBC_TUNABLES");  // the children inherit this test's environment
    dir_ = fs::temp_directory_path() / ("huge_pages_test." + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_EQ(testing::run_command(BOOMSIM_BINARY, dir_, {"run", "--out", "run", "--only", "csv"})
                  .exit_code,
              0);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `boomsim figures` of the run into `out` with `env` added: what GLIBC_TUNABLES it drew with.
  std::string draw(const std::string& out, const std::string& env, const std::string& wanted) {
    const pid_t pid = testing::start_child(
        BOOMSIM_BINARY, {"figures", "run", "--out", out, "--sets", "paper", "--formats", "png"},
        {dir_, "/dev/null", "/dev/null", env});
    const std::string seen = tunables_seen(pid, wanted);
    EXPECT_EQ(testing::wait_child(pid), 0);
    return seen;
  }

  fs::path dir_;
};

TEST_F(HugePagesCli, FiguresAreDrawnWithThemAndComeOutTheSame) {
  if (thp_enabled().find("[never]") != std::string::npos || thp_enabled().empty())
    GTEST_SKIP() << "this kernel gives no transparent huge pages on request";
  EXPECT_EQ(draw("with", "", "glibc.malloc.hugetlb=1"), "glibc.malloc.hugetlb=1");
  // The user's choice stands: nothing is added to it.
  EXPECT_EQ(draw("without", "GLIBC_TUNABLES=glibc.malloc.hugetlb=0", "never seen"),
            "glibc.malloc.hugetlb=0");
  for (const char* name : {"fig1_theta2_tracking.png", "fig3_platform_path.png", "fig6_Q2.png"}) {
    const std::string with = read_all(dir_ / "with" / name);
    EXPECT_FALSE(with.empty()) << name;
    EXPECT_EQ(with, read_all(dir_ / "without" / name)) << name;
  }
}

}  // namespace
}  // namespace boomsim::server
