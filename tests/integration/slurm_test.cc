// Studies on a real one-node Slurm (tests/slurm_cluster.h; root only, as CI runs): a 3x4 grid
// submitted as 4 array tasks gives the summary a local `study run` gives; a cancelled array
// task's variants are MISSING, and `resume --slurm` runs exactly those.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/slurm_cluster.h"
#include "tests/study_folder.h"

namespace {

namespace fs = std::filesystem;
using boomsim::server::run_command;
using boomsim::testing::read_text;
using boomsim::testing::started_times;
using nlohmann::json;

// boomsim ARGS in `dir`.
boomsim::server::CommandResult boomsim(const fs::path& dir, std::vector<std::string> args) {
  std::vector<std::string> argv = {"sh", "-c", "cd \"$0\" && exec \"$@\"", dir.string(),
                                   BOOMSIM_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_command(argv, 120);
}

// "ARRAY;COLLECT" from --parsable.
std::pair<std::string, std::string> ids(const std::string& out) {
  const std::size_t semi = out.find(';');
  std::string collect = out.substr(semi + 1);
  while (!collect.empty() && collect.back() == '\n') collect.pop_back();
  return {out.substr(0, semi), collect};
}

const char* kGrid =
    "name = \"grid\"\n[job.simulation]\nduration = 2.0\n"
    "[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 10, 20]\n"
    "[[grid]]\nkey = \"controller.c2\"\nvalues = [5, 10, 20, 40]\n";

template <long kMaxArraySize>
class SlurmCluster : public ::testing::Test {
 protected:
  static inline boomsim::testing::LocalSlurm* cluster = nullptr;
  static void SetUpTestSuite() { cluster = new boomsim::testing::LocalSlurm(kMaxArraySize); }
  static void TearDownTestSuite() {
    delete cluster;
    cluster = nullptr;
  }
  void SetUp() override {
    if (!cluster->skip.empty()) GTEST_SKIP() << "no local Slurm: " << cluster->skip;
    ASSERT_TRUE(cluster->error.empty()) << "the local Slurm did not start: " << cluster->error;
  }
  boomsim::testing::TempFolder tmp;
};
using Slurm = SlurmCluster<1001>;
using SlurmSmallArrays = SlurmCluster<3>;  // MaxArraySize 3: four tasks need two arrays

TEST_F(Slurm, AGridAsFourArrayTasksGivesTheSummaryOfALocalRun) {
  std::cout << "the one-node cluster was idle after " << cluster->up_seconds << " s\n";
  std::ofstream(tmp.path / "grid.toml") << kGrid;
  // A folder under /tmp is refused unless --allow-local, before anything is made.
  auto refused = boomsim(tmp.path, {"study", "submit", "grid.toml", "--slurm", "--out", "s"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("which each node has for itself"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(tmp.path / "s"));
  auto no_slurm = boomsim(tmp.path, {"study", "submit", "grid.toml", "--out", "s"});
  EXPECT_EQ(no_slurm.exit_code, 1);
  EXPECT_NE(no_slurm.err.find("give --slurm"), std::string::npos) << no_slurm.err;

  ASSERT_EQ(boomsim(tmp.path, {"study", "run", "grid.toml", "--out", "local"}).exit_code, 0);
  const auto sub = boomsim(tmp.path, {"study", "submit", "grid.toml", "--slurm", "--out", "s",
                                      "--tasks", "4", "--allow-local", "--parsable"});
  ASSERT_EQ(sub.exit_code, 0) << sub.err << sub.out;
  const auto [array, collect] = ids(sub.out);
  ASSERT_FALSE(array.empty());
  ASSERT_FALSE(collect.empty());
  const json tasks = json::parse(read_text(tmp.path / "s" / "slurm" / "1" / "tasks.json"));
  EXPECT_EQ(tasks["tasks"].size(), 4u);
  ASSERT_TRUE(cluster->wait_gone({array, collect}, 90));
  ASSERT_TRUE(fs::exists(tmp.path / "s" / "slurm" / "1" / "collected.json"))
      << read_text(tmp.path / "s" / "slurm" / "1" / "logs" / ("collect-" + collect + ".log"));
  // Every variant's metrics equal the local run's, bit for bit.
  EXPECT_EQ(read_text(tmp.path / "s" / "summary.csv"),
            read_text(tmp.path / "local" / "summary.csv"));
  const auto status = boomsim(tmp.path, {"study", "status", "s"});
  EXPECT_EQ(status.out,
            "grid: 12 variants: 12 completed, 0 failed, 0 running, 0 pending, 0 missing (Slurm "
            "submission 1)\n");
  // Each task ran its own variants: four logs, each naming three.
  for (int k = 0; k < 4; ++k) {
    const std::string log = read_text(tmp.path / "s" / "slurm" / "1" / "logs" /
                                      ("task-" + array + "_" + std::to_string(k) + ".log"));
    EXPECT_NE(log.find("task " + std::to_string(k) + ": 3 variants"), std::string::npos) << log;
  }
}

TEST_F(Slurm, ACancelledTaskLeavesItsVariantsMissingAndResumeRunsExactlyThose) {
  std::ofstream(tmp.path / "grid.toml") << kGrid;
  // Held at submission (sbatch --hold after --), so that task 3 is cancelled before it can run.
  const auto sub =
      boomsim(tmp.path, {"study", "submit", "grid.toml", "--slurm", "--out", "s", "--tasks", "4",
                         "--allow-local", "--parsable", "--", "--hold"});
  ASSERT_EQ(sub.exit_code, 0) << sub.err << sub.out;
  const auto [array, collect] = ids(sub.out);
  const auto status_held = boomsim(tmp.path, {"study", "status", "s"});
  EXPECT_NE(status_held.out.find("0 running, 12 pending, 0 missing"), std::string::npos)
      << status_held.out << status_held.err;
  ASSERT_EQ(run_command({"scancel", array + "_3"}, 30).exit_code, 0);
  ASSERT_EQ(run_command({"scontrol", "release", array}, 30).exit_code, 0);
  ASSERT_EQ(run_command({"scontrol", "release", collect}, 30).exit_code, 0);
  ASSERT_TRUE(cluster->wait_gone({array, collect}, 90));
  const json tasks = json::parse(read_text(tmp.path / "s" / "slurm" / "1" / "tasks.json"));
  std::set<std::size_t> cancelled;
  for (const json& r : tasks["tasks"][3])
    for (std::size_t i = r[0]; i <= r[1].get<std::size_t>(); ++i) cancelled.insert(i);
  ASSERT_EQ(cancelled.size(), 3u);
  const std::string summary = read_text(tmp.path / "s" / "summary.csv");
  for (std::size_t i = 0; i < 12; ++i) {
    const bool missing = summary.find("\n" + std::to_string(i) + ",MISSING,") != std::string::npos;
    EXPECT_EQ(missing, cancelled.count(i) > 0) << i << "\n" << summary;
  }
  EXPECT_NE(boomsim(tmp.path, {"study", "status", "s"})
                .out.find("9 completed, 0 failed, 0 running, 0 pending, 3 missing"),
            std::string::npos);
  const auto before = started_times(tmp.path / "s" / "runs");
  EXPECT_EQ(before.size(), 9u);

  const auto resume =
      boomsim(tmp.path, {"study", "resume", "s", "--slurm", "--allow-local", "--parsable"});
  ASSERT_EQ(resume.exit_code, 0) << resume.err << resume.out;
  const auto [array2, collect2] = ids(resume.out);
  const json tasks2 = json::parse(read_text(tmp.path / "s" / "slurm" / "2" / "tasks.json"));
  std::set<std::size_t> resubmitted;
  for (const json& task : tasks2["tasks"])
    for (const json& r : task)
      for (std::size_t i = r[0]; i <= r[1].get<std::size_t>(); ++i) resubmitted.insert(i);
  EXPECT_EQ(resubmitted, cancelled);
  ASSERT_TRUE(cluster->wait_gone({array2, collect2}, 90));
  const auto after = started_times(tmp.path / "s" / "runs");
  EXPECT_EQ(after.size(), 12u);
  for (const auto& [i, t] : before) EXPECT_EQ(after.at(i), t) << "variant " << i << " ran again";
  const std::string complete = read_text(tmp.path / "s" / "summary.csv");
  EXPECT_EQ(complete.find("MISSING"), std::string::npos) << complete;
}

TEST_F(SlurmSmallArrays, TasksBeyondMaxArraySizeGoIntoFurtherArrays) {
  std::ofstream(tmp.path / "grid.toml") << kGrid;
  const auto sub = boomsim(tmp.path, {"study", "submit", "grid.toml", "--slurm", "--out", "s",
                                      "--tasks", "4", "--allow-local", "--parsable"});
  ASSERT_EQ(sub.exit_code, 0) << sub.err << sub.out;
  const auto [arrays, collect] = ids(sub.out);
  const std::size_t comma = arrays.find(',');
  ASSERT_NE(comma, std::string::npos) << "one array for 4 tasks with MaxArraySize 3: " << arrays;
  const std::string first = arrays.substr(0, comma), second = arrays.substr(comma + 1);
  EXPECT_NE(read_text(tmp.path / "s" / "slurm" / "1" / "array-1.sh").find("--task \"$((3 + "),
            std::string::npos);
  ASSERT_TRUE(cluster->wait_gone({first, second, collect}, 90));
  const std::string summary = read_text(tmp.path / "s" / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 13);
  EXPECT_EQ(summary.find("MISSING"), std::string::npos) << summary;
  // The second array's one task ran the last three variants.
  EXPECT_NE(read_text(tmp.path / "s" / "slurm" / "1" / "logs" / ("task-" + second + "_0.log"))
                .find("task 3: 3 variants"),
            std::string::npos);
}

}  // namespace
