// Studies on a real one-node Slurm (tests/slurm_cluster.h; root only, as CI runs): a 3x4 grid
// submitted as 4 array tasks gives the summary a local `study run` gives; a cancelled array
// task's variants are MISSING, and `resume --slurm` runs exactly those; a study folder whose name
// holds '%' and a quote gets its logs. And, with stand-ins for sbatch, squeue, scontrol and
// scancel on PATH (any user), what Slurm's failures make of a submission.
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

// A controller of the user's own, compiled as a C plug-in (examples/controllers/paper_pd.c), in a
// study on Slurm: each array task loads it, and every variant's metrics equal a local run's.
TEST_F(Slurm, APluginControllerRunsInAStudyOnSlurmAsItDoesLocally) {
  std::ofstream(tmp.path / "plugin.toml")
      << "name = \"plugin\"\n[job.controller]\nkind = \"plugin\"\nlibrary = \"" BOOMSIM_PAPER_PD
         "\"\nactuation = \"joints\"\n[job.controller.parameters]\nkp1 = 20676562.5\n"
         "kp2 = 9657416.666666666\nkd1 = 2062500\nkd2 = 963333.3333333333\n"
         "[job.simulation]\nduration = 1.0\n"
         "[[grid]]\nkey = \"controller.parameters.kd1\"\nvalues = [1.5e6, 2062500, 3e6]\n";
  ASSERT_EQ(boomsim(tmp.path, {"study", "run", "plugin.toml", "--out", "local"}).exit_code, 0);
  const auto sub = boomsim(tmp.path, {"study", "submit", "plugin.toml", "--slurm", "--out", "s",
                                      "--tasks", "3", "--allow-local", "--parsable"});
  ASSERT_EQ(sub.exit_code, 0) << sub.err << sub.out;
  const auto [array, collect] = ids(sub.out);
  ASSERT_TRUE(cluster->wait_gone({array, collect}, 90));
  const auto status = boomsim(tmp.path, {"study", "status", "s"});
  EXPECT_EQ(status.out,
            "plugin: 3 variants: 3 completed, 0 failed, 0 running, 0 pending, 0 missing (Slurm "
            "submission 1)\n")
      << read_text(tmp.path / "s" / "slurm" / "1" / "logs" / ("task-" + array + "_0.log"));
  EXPECT_EQ(read_text(tmp.path / "s" / "summary.csv"),
            read_text(tmp.path / "local" / "summary.csv"));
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

// A study folder named "50%j it's": sbatch expanded the %j of its --output patterns, so that the
// tasks' logs went to a folder that does not exist.
TEST_F(Slurm, AStudyFolderWithPercentSignsAndQuotesGetsItsLogs) {
  std::ofstream(tmp.path / "grid.toml") << kGrid;
  const std::string name = "50%j it's";
  const auto sub = boomsim(tmp.path, {"study", "submit", "grid.toml", "--slurm", "--out", name,
                                      "--tasks", "2", "--allow-local", "--parsable"});
  ASSERT_EQ(sub.exit_code, 0) << sub.err << sub.out;
  const auto [array, collect] = ids(sub.out);
  ASSERT_TRUE(cluster->wait_gone({array, collect}, 90));
  const fs::path logs = tmp.path / name / "slurm" / "1" / "logs";
  for (const std::string& log : {"task-" + array + "_0.log", "task-" + array + "_1.log"})
    EXPECT_NE(read_text(logs / log).find("6 variants"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(logs / ("collect-" + collect + ".log")));
  const std::string summary = read_text(tmp.path / name / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 13) << summary;
  EXPECT_EQ(summary.find("MISSING"), std::string::npos) << summary;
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

// Stand-ins for Slurm's commands in FOLDER/bin, which each test puts first on PATH: sbatch records
// its arguments in FOLDER/sbatch.log and answers job ids from 101 (refusing every submission while
// FOLDER/fail-all exists, the collect job while FOLDER/fail-collect does), squeue lists nothing (or
// fails while FOLDER/squeue-fails exists), scancel records its arguments in FOLDER/scancel.log.
class SlurmCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path bin = tmp.path / "bin";
    fs::create_directories(bin);
    const std::string t = tmp.path.string();
    write_script(
        bin / "sbatch",
        "for a in \"$@\"; do printf '%s\\n' \"$a\"; done >> '" + t +
            "/sbatch.log'\n"
            "echo >> '" +
            t +
            "/sbatch.log'\n"
            "if [ -e '" +
            t +
            "/fail-all' ]; then\n"
            "  echo 'sbatch: error: Batch job submission failed: Invalid partition name "
            "specified' >&2; exit 1\nfi\n"
            "case \"$*\" in *--dependency*) if [ -e '" +
            t +
            "/fail-collect' ]; then\n"
            "  echo 'sbatch: error: Batch job submission failed: Job dependency problem' >&2\n"
            "  exit 1\nfi;; esac\n"
            "n=$(cat '" +
            t +
            "/counter' 2>/dev/null || echo 100); n=$((n + 1))\n"
            "echo $n > '" +
            t + "/counter'; echo $n\n");
    write_script(bin / "squeue",
                 "if [ -e '" + t +
                     "/squeue-fails' ]; then\n"
                     "  echo 'slurm_load_jobs error: Unable to contact slurm controller (connect "
                     "failure)' >&2; exit 1\nfi\n");
    write_script(bin / "scontrol", "echo 'MaxArraySize            = 1001'\n");
    write_script(bin / "scancel", "echo \"$@\" >> '" + t + "/scancel.log'\n");
    std::ofstream(tmp.path / "grid.toml") << kGrid;
  }
  static void write_script(const fs::path& file, const std::string& body) {
    std::ofstream(file) << "#!/bin/sh\n" << body;
    fs::permissions(file, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  }
  // boomsim ARGS in FOLDER with PATH = `path` (FOLDER/bin and the system's, unless told).
  boomsim::server::CommandResult boomsim_here(std::vector<std::string> args,
                                              std::string path = "") {
    if (path.empty()) path = (tmp.path / "bin").string() + ":/usr/bin:/bin";
    std::vector<std::string> argv = {"env",
                                     "PATH=" + path,
                                     "/bin/sh",
                                     "-c",
                                     "cd \"$0\" && exec \"$@\"",
                                     tmp.path.string(),
                                     BOOMSIM_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_command(argv, 120);
  }
  boomsim::testing::TempFolder tmp;
};

// With squeue failing, `resume --slurm` took "nothing is queued" and submitted the same variants
// again. It refuses, since it cannot tell, unless --force.
TEST_F(SlurmCommands, ResumeRefusesWhileSqueueDoesNotAnswerUnlessForced) {
  const auto first = boomsim_here(
      {"study", "submit", "grid.toml", "--slurm", "--out", "s", "--allow-local", "--parsable"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  ASSERT_TRUE(fs::exists(tmp.path / "s" / "slurm" / "1" / "submission.json"));
  std::ofstream(tmp.path / "squeue-fails");
  const auto refused = boomsim_here({"study", "resume", "s", "--slurm", "--allow-local"});
  EXPECT_EQ(refused.exit_code, 1) << refused.out;
  EXPECT_NE(refused.err.find("cannot tell whether submission 1 of study grid is still queued: "
                             "squeue did not answer (slurm_load_jobs error: Unable to contact "
                             "slurm controller (connect failure))"),
            std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("give --force"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(tmp.path / "s" / "slurm" / "2"));
  const auto forced =
      boomsim_here({"study", "resume", "s", "--slurm", "--allow-local", "--force", "--parsable"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_TRUE(fs::exists(tmp.path / "s" / "slurm" / "2" / "submission.json"));
}

// A submission sbatch refused left DIR/slurm/N/ behind and the next took N + 1; with no sbatch on
// PATH the message was "exit -1".
TEST_F(SlurmCommands, AFailedSubmissionLeavesNothingAndTheNextTakesItsNumber) {
  std::ofstream(tmp.path / "fail-all");
  const auto refused = boomsim_here(
      {"study", "submit", "grid.toml", "--slurm", "--out", "s", "--allow-local", "--parsable"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("sbatch refused array 0 (exit 1): sbatch: error: Batch job "
                             "submission failed: Invalid partition name specified"),
            std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(tmp.path / "s" / "slurm" / "1"));
  fs::remove(tmp.path / "fail-all");
  std::ofstream(tmp.path / "fail-collect");
  const auto no_collect = boomsim_here({"study", "resume", "s", "--slurm", "--allow-local"});
  EXPECT_EQ(no_collect.exit_code, 1);
  EXPECT_NE(no_collect.err.find("sbatch refused the collect job (exit 1): sbatch: error: Batch "
                                "job submission failed: Job dependency problem; the arrays were "
                                "cancelled"),
            std::string::npos)
      << no_collect.err;
  EXPECT_EQ(read_text(tmp.path / "scancel.log"), "101\n");  // the array it took
  EXPECT_FALSE(fs::exists(tmp.path / "s" / "slurm" / "1"));
  fs::remove(tmp.path / "fail-collect");
  const fs::path bare = tmp.path / "bare";  // Slurm's other commands, not sbatch
  fs::create_directories(bare);
  for (const char* command : {"squeue", "scontrol", "scancel"})
    fs::copy_file(tmp.path / "bin" / command, bare / command);
  const auto missing =
      boomsim_here({"study", "resume", "s", "--slurm", "--allow-local"}, bare.string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.err.find("exit -1"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("cannot run sbatch (sbatch: No such file or directory): Slurm's "
                             "sbatch is not on this PATH"),
            std::string::npos)
      << missing.err;
  EXPECT_FALSE(fs::exists(tmp.path / "s" / "slurm" / "1"));
  const auto accepted = boomsim_here({"study", "resume", "s", "--slurm", "--allow-local"});
  EXPECT_EQ(accepted.exit_code, 0) << accepted.err;
  EXPECT_TRUE(fs::exists(tmp.path / "s" / "slurm" / "1" / "submission.json"));
  EXPECT_FALSE(fs::exists(tmp.path / "s" / "slurm" / "2"));
}

// `watch it with: boomsim study status DIR` printed DIR unquoted; a '%' in DIR reached sbatch's
// --output patterns as it was (Slurm expands %j, %x...); --time and the other values went to
// sbatch unchecked, newlines included.
TEST_F(SlurmCommands, TheValuesGivenToSbatchAreCheckedQuotedAndEscaped) {
  const std::string name = "50%j it's";
  const auto sub = boomsim_here({"study", "submit", "grid.toml", "--slurm", "--out", name,
                                 "--allow-local", "--time", "1:30"});
  ASSERT_EQ(sub.exit_code, 0) << sub.err;
  const std::string sdir = fs::absolute(tmp.path / name / "slurm" / "1").string();
  const std::string escaped = "50%%j it's";
  const std::string log = read_text(tmp.path / "sbatch.log");
  EXPECT_NE(
      log.find("--output=" + (tmp.path / escaped).string() + "/slurm/1/logs/task-%A_%a.log\n"),
      std::string::npos)
      << log;
  EXPECT_NE(
      log.find("--output=" + (tmp.path / escaped).string() + "/slurm/1/logs/collect-%j.log\n"),
      std::string::npos)
      << log;
  EXPECT_NE(log.find("--time=1:30\n"), std::string::npos) << log;
  const std::string watch = "watch it with: boomsim study status ";
  const std::size_t at = sub.out.find(watch);
  ASSERT_NE(at, std::string::npos) << sub.out;
  std::string word = sub.out.substr(at + watch.size());
  word = word.substr(0, word.find('\n'));
  EXPECT_EQ(word, "'50%j it'\\''s'");
  // What it prints runs as it says.
  const auto watched = run_command(
      {"env", "PATH=" + (tmp.path / "bin").string() + ":/usr/bin:/bin", "/bin/sh", "-c",
       "cd \"$0\" && exec \"$1\" study status " + word, tmp.path.string(), BOOMSIM_BINARY},
      60);
  EXPECT_EQ(watched.exit_code, 0) << watched.err;
  EXPECT_EQ(watched.out.rfind("grid: 12 variants", 0), 0u) << watched.out;

  const std::string calls = log;
  for (const auto& [words, said] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--time", "1:00\n#SBATCH --mem=1T"},
            "--time: '1:00\\x0a#SBATCH --mem=1T' is not a "
            "Slurm time limit; accepted: MINUTES"},
           {{"--time", "an hour"}, "--time: 'an hour' is not a Slurm time limit"},
           {{"--partition", "debug\nx"}, "--partition: 'debug\\x0ax' is not a partition name"},
           {{"--", "--comment=a\nb"},
            "sbatch argument '--comment=a\\x0ab' after --: holds a "
            "control character"},
       }) {
    std::vector<std::string> args = {"study", "submit", "grid.toml",    "--slurm",
                                     "--out", "t",      "--allow-local"};
    args.insert(args.end(), words.begin(), words.end());
    const auto refused = boomsim_here(args);
    EXPECT_EQ(refused.exit_code, 1) << words[0];
    EXPECT_NE(refused.err.find(said), std::string::npos) << refused.err;
    EXPECT_FALSE(fs::exists(tmp.path / "t")) << words[0] << ": the folder was made";
  }
  const auto backslash =
      boomsim_here({"study", "submit", "grid.toml", "--slurm", "--out", "a\\b", "--allow-local"});
  EXPECT_EQ(backslash.exit_code, 1);
  EXPECT_NE(backslash.err.find("holds a backslash, with which Slurm would not expand"),
            std::string::npos)
      << backslash.err;
  EXPECT_FALSE(fs::exists(tmp.path / "a\\b"));
  EXPECT_EQ(read_text(tmp.path / "sbatch.log"), calls) << "sbatch ran for a refused submission";
}

}  // namespace
