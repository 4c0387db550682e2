// The drawing commands start again with glibc's malloc tuned for big pictures: when (the rules,
// case by case), what the restarted process puts back, and for real (what a real run's manifest
// says it ran with, its name in ps, and figures that come out the same either way).
#include "server/base/drawing_memory.h"

#include <signal.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/child_process.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
constexpr const char* kMadvise = "always [madvise] never\n";
constexpr const char* kHeap =
    "glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=1073741824:"
    "glibc.malloc.top_pad=67108864";
const std::string kAll = std::string("glibc.malloc.hugetlb=1:") + kHeap;

TEST(DrawingMemory, TheCommandsThatDraw) {
  using Args = std::vector<std::string_view>;
  for (const Args& args : std::vector<Args>{{"run"},
                                            {"run", "job.toml", "--out", "o"},
                                            {"run", "--only", "figures"},
                                            {"run", "--only", "csv,video"},
                                            {"run", "--only", "report"},
                                            {"figures", "r", "--out", "o"},
                                            {"report", "a", "b"},
                                            {"linearize", "j.toml"},
                                            {"stability", "j.toml"},
                                            {"study", "run", "s.toml"},
                                            {"study", "resume", "d"},
                                            {"study", "report", "d"},
                                            {"study", "run-task", "d"},
                                            {"__study-variant", "d", "0", "3", "o"}}) {
    EXPECT_TRUE(command_draws(args)) << args[0] << " " << args.back();
  }
  for (const Args& args : std::vector<Args>{{},
                                            {"run", "--only", "csv"},
                                            {"run", "--help"},
                                            {"figures", "-h"},
                                            {"study", "status", "d"},
                                            {"study", "validate", "s.toml"},
                                            {"study"},
                                            {"validate", "j.toml"},
                                            {"check", "d"},
                                            {"submit", "j.toml"}}) {
    EXPECT_FALSE(command_draws(args)) << (args.empty() ? "(none)" : args.back());
  }
}

TEST(DrawingMemory, MallocIsTunedWithHugePagesWhereTheKernelHearsIt) {
  EXPECT_EQ(drawing_tunables(nullptr, nullptr, kMadvise), kAll);
  EXPECT_EQ(drawing_tunables("", "1", "[always] madvise never"), kAll);
  // The heap settings regardless.
  EXPECT_EQ(drawing_tunables(nullptr, nullptr, "always madvise [never]"), kHeap);
  EXPECT_EQ(drawing_tunables(nullptr, nullptr, ""), kHeap);  // no THP in this kernel
}

TEST(DrawingMemory, TheUsersOwnSettingsStandAndTheRestFollowThem) {
  EXPECT_EQ(drawing_tunables("glibc.malloc.arena_max=2", nullptr, kMadvise),
            "glibc.malloc.arena_max=2:" + kAll);
  EXPECT_EQ(drawing_tunables("glibc.malloc.hugetlb=0", nullptr, kMadvise),
            std::string("glibc.malloc.hugetlb=0:") + kHeap);
  EXPECT_EQ(drawing_tunables("glibc.malloc.top_pad=0:glibc.malloc.hugetlb=2", nullptr, kMadvise),
            "glibc.malloc.top_pad=0:glibc.malloc.hugetlb=2:glibc.malloc.mmap_threshold=33554432:"
            "glibc.malloc.trim_threshold=1073741824");
  EXPECT_FALSE(drawing_tunables(kAll.c_str(), nullptr, kMadvise));  // all named already
  EXPECT_FALSE(drawing_tunables(nullptr, "0", kMadvise));           // BOOMSIM_TUNE_MALLOC=0
}

TEST(DrawingMemory, TheRestartedProcessPutsTheUsersValueBack) {
  char program[] = "boomsim", command[] = "run";
  char* argv[] = {program, command, nullptr};
  setenv("BOOMSIM_USERS_GLIBC_TUNABLES", "+glibc.malloc.arena_max=2", 1);
  setenv("GLIBC_TUNABLES", ("glibc.malloc.arena_max=2:" + kAll).c_str(), 1);
  restart_for_drawing(2, argv);  // restarted: nothing is executed
  EXPECT_STREQ(std::getenv("GLIBC_TUNABLES"), "glibc.malloc.arena_max=2");
  EXPECT_EQ(std::getenv("BOOMSIM_USERS_GLIBC_TUNABLES"), nullptr);
  EXPECT_EQ(glibc_tunables_in_effect(), "glibc.malloc.arena_max=2:" + kAll);

  setenv("BOOMSIM_USERS_GLIBC_TUNABLES", "-", 1);  // the user had none
  setenv("GLIBC_TUNABLES", kAll.c_str(), 1);
  restart_for_drawing(2, argv);
  EXPECT_EQ(std::getenv("GLIBC_TUNABLES"), nullptr);
  EXPECT_EQ(glibc_tunables_in_effect(), kAll);
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// `boomsim run --only figures` of the paper job into `dir/out` with `env` added: the
// GLIBC_TUNABLES its manifest says it ran with (null: none). The names the process had in
// /proc/PID/comm while it ran go into `names`.
nlohmann::json draw(const fs::path& dir, const std::string& out, const std::string& env,
                    std::set<std::string>& names) {
  const pid_t pid = testing::start_child(BOOMSIM_BINARY, {"run", "--only", "figures", "--out", out},
                                         {dir, "/dev/null", "/dev/null", env});
  for (;;) {
    siginfo_t info{};
    if (waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0 ||
        info.si_pid == pid)
      break;  // ended (still to be reaped)
    std::string name = read_all("/proc/" + std::to_string(pid) + "/comm");
    if (!name.empty()) names.insert(name.substr(0, name.find('\n')));
  }
  EXPECT_EQ(testing::wait_child(pid), 0) << env;
  return nlohmann::json::parse(read_all(dir / out / "manifest.json"))["glibc_tunables"];
}

TEST(DrawingMemoryCli, FiguresAreDrawnWithTheSettingsAndComeOutTheSame) {
  unsetenv("GLIBC_TUNABLES");  // the children inherit this test's environment
  unsetenv("BOOMSIM_TUNE_MALLOC");
  unsetenv("BOOMSIM_USERS_GLIBC_TUNABLES");
  const fs::path dir =
      fs::temp_directory_path() / ("drawing_memory_test." + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string thp = read_all("/sys/kernel/mm/transparent_hugepage/enabled");
  // On every core this test may use: one thread draws, another encodes (one CI run saw fig3's
  // PNG differ here while two threads drew at once, which MathGL does not bear: render/plot.h).
  std::set<std::string> names;
  EXPECT_EQ(draw(dir, "tuned", "", names), *drawing_tunables(nullptr, nullptr, thp));
  EXPECT_TRUE(draw(dir, "plain", "BOOMSIM_TUNE_MALLOC=0", names).is_null());
  // The user's own value stands, the rest after it.
  EXPECT_EQ(draw(dir, "own", "GLIBC_TUNABLES=glibc.malloc.top_pad=0", names),
            *drawing_tunables("glibc.malloc.top_pad=0", nullptr, thp));
  // Restarted by its own path: ps shows boomsim, never "exe" (before its exec, the child has
  // this test's name).
  EXPECT_EQ(names.count("exe"), 0u);
  EXPECT_EQ(names.count("boomsim"), 1u);
  for (const char* name :
       {"fig1_theta2_tracking.png", "fig3_platform_path.png", "fig6_Q2.png", "fig6_Q2.svg"}) {
    const std::string tuned = read_all(dir / "tuned" / name);
    EXPECT_FALSE(tuned.empty()) << name;
    EXPECT_EQ(tuned, read_all(dir / "plain" / name)) << name;
    EXPECT_EQ(tuned, read_all(dir / "own" / name)) << name;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace boomsim::server
