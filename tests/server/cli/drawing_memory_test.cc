// The drawing commands start again with glibc's malloc tuned for big pictures: when (the rule,
// case by case) and for real (what a real run's manifest says it ran with, and figures that come
// out the same either way).
#include "server/cli/drawing_memory.h"

#include <filesystem>
#include <fstream>
#include <iterator>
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

TEST(DrawingMemory, ACommandThatDrawsTunesMalloc) {
  for (const char* command : {"run", "study", "figures", "report", "linearize", "stability"}) {
    EXPECT_EQ(drawing_tunables(command, nullptr, nullptr, kMadvise), kAll) << command;
  }
  EXPECT_EQ(drawing_tunables("run", "", "1", "[always] madvise never"), kAll);
  // Huge pages only where the kernel hands them out on request; the heap settings regardless.
  EXPECT_EQ(drawing_tunables("run", nullptr, nullptr, "always madvise [never]"), kHeap);
  EXPECT_EQ(drawing_tunables("run", nullptr, nullptr, ""), kHeap);  // no THP in this kernel
}

TEST(DrawingMemory, TheUsersOwnSettingsStandAndTheRestFollowThem) {
  EXPECT_EQ(drawing_tunables("figures", "glibc.malloc.arena_max=2", nullptr, kMadvise),
            "glibc.malloc.arena_max=2:" + kAll);
  EXPECT_EQ(drawing_tunables("run", "glibc.malloc.hugetlb=0", nullptr, kMadvise),
            std::string("glibc.malloc.hugetlb=0:") + kHeap);
  EXPECT_EQ(
      drawing_tunables("run", "glibc.malloc.top_pad=0:glibc.malloc.hugetlb=2", nullptr, kMadvise),
      "glibc.malloc.top_pad=0:glibc.malloc.hugetlb=2:glibc.malloc.mmap_threshold=33554432:"
      "glibc.malloc.trim_threshold=1073741824");
}

TEST(DrawingMemory, NothingChangesForWhatDrawsNothingOrWhereTheUserSaysSo) {
  for (const char* command : {"validate", "check", "submit", "status", "__study-variant", ""}) {
    EXPECT_FALSE(drawing_tunables(command, nullptr, nullptr, kMadvise)) << command;
  }
  EXPECT_FALSE(drawing_tunables("run", nullptr, "0", kMadvise));
  EXPECT_FALSE(drawing_tunables("run", kAll.c_str(), nullptr, kMadvise));  // all named already
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// `boomsim run --only figures` of the paper job into `dir/out` with `env` added: the
// GLIBC_TUNABLES its manifest says it ran with (null: none). (Not /proc/PID/environ: the dynamic
// loader cuts the string there as it parses it.)
nlohmann::json draw(const fs::path& dir, const std::string& out, const std::string& env) {
  const pid_t pid = testing::start_child(BOOMSIM_BINARY, {"run", "--only", "figures", "--out", out},
                                         {dir, "/dev/null", "/dev/null", env});
  EXPECT_EQ(testing::wait_child(pid), 0) << env;
  return nlohmann::json::parse(read_all(dir / out / "manifest.json"))["glibc_tunables"];
}

TEST(DrawingMemoryCli, FiguresAreDrawnWithTheSettingsAndComeOutTheSame) {
  unsetenv("GLIBC_TUNABLES");  // the children inherit this test's environment
  unsetenv("BOOMSIM_TUNE_MALLOC");
  const fs::path dir =
      fs::temp_directory_path() / ("drawing_memory_test." + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string thp = read_all("/sys/kernel/mm/transparent_hugepage/enabled");
  EXPECT_EQ(draw(dir, "tuned", ""), *drawing_tunables("run", nullptr, nullptr, thp));
  EXPECT_TRUE(draw(dir, "plain", "BOOMSIM_TUNE_MALLOC=0").is_null());
  // The user's own value stands, the rest after it.
  EXPECT_EQ(draw(dir, "own", "GLIBC_TUNABLES=glibc.malloc.top_pad=0"),
            *drawing_tunables("run", "glibc.malloc.top_pad=0", nullptr, thp));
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
