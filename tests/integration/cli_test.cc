// Runs the real `boomsim` binary: outputs, exit codes and error messages as a user sees them.
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/child_process.h"
#include "tests/temp_folder.h"

namespace {

namespace fs = std::filesystem;

using Result = boomsim::testing::CommandResult;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "boomsim-cli-XXXXXX").string();
    dir = mkdtemp(tmpl.data());
  }
  void TearDown() override { fs::remove_all(dir); }

  Result boomsim(std::vector<std::string> args) {
    return boomsim::testing::run_command(BOOMSIM_BINARY, dir, std::move(args));
  }
  void write_job(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
  }
};

// Output files get 0666 & ~umask, like any tool's (the video's and the CSV's alike).
TEST_F(Cli, OutputFilesFollowTheUmask) {
  write_job("short.toml",
            "[simulation]\nduration = 0.2\n[video]\nwidth = 96\nheight = 64\n"
            "fps = 10\nstills = [0.0]\n[figures]\nformats = [\"png\"]\n"
            "width = 300\nheight = 200\n");
  const mode_t old = umask(027);
  const Result r = boomsim({"run", "short.toml", "--out", "out"});
  umask(old);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "out")) {
    EXPECT_EQ(static_cast<unsigned>(e.status().permissions() & fs::perms::all), 0640u)
        << e.path().filename();
    ++files;
  }
  EXPECT_GT(files, 10);
}

TEST_F(Cli, RunWithoutAJobRunsThePaperJobIntoBoomsimOut) {
  const Result r = boomsim({"run"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path csv = dir / "boomsim-out" / "paper" / "trajectory.csv";
  ASSERT_TRUE(fs::exists(csv)) << r.err;
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,theta1,theta2,q11,", 0), 0u);
  std::size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 2001u);
  EXPECT_TRUE(fs::exists(dir / "boomsim-out" / "paper" / "job.resolved.toml"));
  EXPECT_NE(r.err.find("steps"), std::string::npos) << "statistics are reported: " << r.err;
  // The video and its stills, and what made them in the manifest.
  const fs::path out = dir / "boomsim-out" / "paper";
  EXPECT_GT(fs::file_size(out / "video.mp4"), 100000u);
  for (const char* still :
       {"still_0.000.png", "still_0.100.png", "still_0.500.png", "still_20.000.png"}) {
    EXPECT_TRUE(fs::exists(out / still)) << still;
  }
  EXPECT_NE(r.err.find("600 frames 1280x720"), std::string::npos) << r.err;
  std::ifstream manifest_file(out / "manifest.json");
  const auto manifest = nlohmann::json::parse(manifest_file);
  EXPECT_NE(manifest["libraries"]["gl_renderer"].get<std::string>().find("llvmpipe"),
            std::string::npos);
  EXPECT_NE(manifest["libraries"]["ffmpeg_encoder"].get<std::string>().find("libx264"),
            std::string::npos);
  EXPECT_EQ(manifest["video"]["frames"], 600);
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos);
    EXPECT_NE(entry.path().filename().string()[0], '.') << entry.path();
  }
}

TEST_F(Cli, RunWritesTheSixPaperFiguresBesideTheCsv) {
  const Result r = boomsim({"run", "--out", "p", "--only", "csv,figures"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "p" / "video.mp4")) << "--only leaves the video out";
  for (const char* name : {"fig1_theta2_tracking", "fig2_theta2_error", "fig3_platform_path",
                           "fig4_platform_x_error", "fig5_q11", "fig6_Q2"}) {
    EXPECT_GT(fs::file_size(dir / "p" / (std::string(name) + ".png")), 10000u) << name;
    EXPECT_GT(fs::file_size(dir / "p" / (std::string(name) + ".svg")), 10000u) << name;
  }
  EXPECT_TRUE(fs::exists(dir / "p" / "steps.csv"));
}

// Figures are drawn on a thread beside the video: a figure that cannot be written still fails
// the run, naming the figure, and the video is still finished and published.
// Names in a folder, sorted.
std::vector<std::string> names_in(const fs::path& folder) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(folder)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

constexpr const char* kSmallVideoJob =
    "name = \"small\"\n[simulation]\nduration = 0.3\n[video]\nwidth = 96\nheight = 64\n"
    "fps = 10\nstills = [0.0]\n";

// A smaller run into a folder holding an earlier one left the earlier video and stills there,
// listed by the new manifest as its own outputs.
TEST_F(Cli, ARunFolderHoldsExactlyThatRun) {
  write_job("small.toml", kSmallVideoJob);
  ASSERT_EQ(boomsim({"run", "small.toml", "--out", "out", "--only", "video,csv"}).exit_code, 0);
  ASSERT_TRUE(fs::exists(dir / "out" / "video.mp4"));
  const Result r = boomsim({"run", "small.toml", "--out", "out", "--only", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names_in(dir / "out"),
            (std::vector<std::string>{"job.resolved.toml", "manifest.json", "metrics.json",
                                      "steps.csv", "steps.csv-metadata.json", "trajectory.csv",
                                      "trajectory.csv-metadata.json"}));
  const auto manifest = nlohmann::json::parse(read(dir / "out" / "manifest.json"));
  std::vector<std::string> listed;
  for (const auto& f : manifest["outputs"]) listed.push_back(f["name"]);
  EXPECT_EQ(listed, (std::vector<std::string>{"job.resolved.toml", "metrics.json", "steps.csv",
                                              "steps.csv-metadata.json", "trajectory.csv",
                                              "trajectory.csv-metadata.json"}));
  // "out/" names the same folder; "." cannot be a run's folder (it cannot be replaced whole).
  ASSERT_EQ(boomsim({"run", "small.toml", "--out", "out/", "--only", "csv"}).exit_code, 0);
  const Result dot = boomsim({"run", "small.toml", "--out", ".", "--only", "csv"});
  EXPECT_EQ(dot.exit_code, 1);
  EXPECT_NE(dot.err.find("name the run's own folder"), std::string::npos) << dot.err;
  // Nothing is left beside it but the folder itself; what a killed run left is cleared.
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"out", "small.toml"}));
  fs::create_directories(dir / ".out.boomsim-Ab12Cd" / "half");
  fs::create_directories(dir / ".out.boomsim-mine");  // not a name mkdtemp makes: not touched
  ASSERT_EQ(boomsim({"run", "small.toml", "--out", "out", "--only", "csv"}).exit_code, 0);
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{".out.boomsim-mine", "out", "small.toml"}));
}

// A failed run (exit 3) left its job.resolved.toml beside the earlier run's manifest.
TEST_F(Cli, AFailedRunLeavesTheEarlierRunUntouched) {
  write_job("small.toml", kSmallVideoJob);
  ASSERT_EQ(boomsim({"run", "small.toml", "--out", "out", "--only", "csv"}).exit_code, 0);
  const std::string manifest = read(dir / "out" / "manifest.json"),
                    resolved = read(dir / "out" / "job.resolved.toml");
  write_job("short.toml", "name = \"short\"\n[simulation]\nmax_steps = 10\n");
  EXPECT_EQ(boomsim({"run", "short.toml", "--out", "out"}).exit_code, 3);
  EXPECT_EQ(read(dir / "out" / "manifest.json"), manifest);
  EXPECT_EQ(read(dir / "out" / "job.resolved.toml"), resolved);
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"out", "short.toml", "small.toml"}));
}

// A folder that is not a run, a file, or a link is never replaced without --force; a link is
// never followed, with --force it is the link that is replaced.
TEST_F(Cli, OnlyAnEarlierRunIsReplacedWithoutForceAndLinksAreNeverFollowed) {
  fs::create_directories(dir / "thesis");
  std::ofstream(dir / "thesis" / "chapter1.tex") << "precious";
  fs::create_directories(dir / "victim");
  std::ofstream(dir / "victim" / "keep.txt") << "keep";
  fs::create_directory_symlink(dir / "victim", dir / "link");
  for (const std::string target : {"thesis", "link"}) {
    const Result r = boomsim({"run", "--only", "csv", "--out", target});
    EXPECT_EQ(r.exit_code, 1) << target;
    EXPECT_NE(r.err.find("a run replaces only an earlier run"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  }
  EXPECT_EQ(read(dir / "thesis" / "chapter1.tex"), "precious");
  EXPECT_EQ(names_in(dir / "victim"), std::vector<std::string>{"keep.txt"});
  ASSERT_EQ(boomsim({"run", "--only", "csv", "--out", "link", "--force"}).exit_code, 0);
  EXPECT_FALSE(fs::is_symlink(dir / "link"));
  EXPECT_TRUE(fs::exists(dir / "link" / "manifest.json"));
  EXPECT_EQ(names_in(dir / "victim"), std::vector<std::string>{"keep.txt"});
  ASSERT_EQ(boomsim({"run", "--only", "csv", "--out", "thesis", "--force"}).exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "thesis" / "chapter1.tex"));
}

// The video's temp files were written through links planted in the output folder: a victim file
// was overwritten. Every file of a run is now written in a folder nobody else can write.
TEST_F(Cli, LinksPlantedInAnEarlierRunAreNotWrittenThrough) {
  write_job("small.toml", kSmallVideoJob);
  ASSERT_EQ(boomsim({"run", "small.toml", "--out", "out", "--only", "csv"}).exit_code, 0);
  std::ofstream(dir / "victim.txt") << "victim";
  for (const char* name :
       {".video.partial.mp4", "video.mp4", "trajectory.csv", "still_0.000.png", "manifest.json"}) {
    fs::remove(dir / "out" / name);
    fs::create_symlink(dir / "victim.txt", dir / "out" / name);
  }
  const Result r = boomsim({"run", "small.toml", "--out", "out", "--only", "csv,video"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read(dir / "victim.txt"), "victim");
  EXPECT_FALSE(fs::is_symlink(dir / "out" / "video.mp4"));
  EXPECT_GT(fs::file_size(dir / "out" / "video.mp4"), 1000u);
}

// On a full disk steps.csv was still written after trajectory.csv failed, and a still was left
// behind: after the first failure nothing more is written, and nothing partial stays.
TEST_F(Cli, AFullDiskFailsTheRunAndLeavesNothingPartial) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const fs::path disk = dir / "disk";
  const boomsim::testing::SmallDisk mounted(disk, "1m");
  ASSERT_EQ(mounted.error, "");
  write_job("small.toml", kSmallVideoJob);
  for (const std::string only : {"csv", "video,csv"}) {
    const Result r =
        boomsim({"run", "--only", only, "--out", (disk / "out").string()});  // 1.3 MB of CSV
    EXPECT_EQ(r.exit_code, 1) << only;
    EXPECT_NE(r.err.find("trajectory.csv"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    EXPECT_TRUE(names_in(disk).empty()) << only << ": " << names_in(disk).front();
  }
}

// Two runs started into the same folder both exited 0 and left a mix: the second is refused.
TEST_F(Cli, ASecondRunIntoAFolderInUseIsRefused) {
  write_job("long.toml",
            "name = \"long\"\noutputs = [\"video\"]\n[simulation]\nduration = 8\n[video]\n"
            "width = 320\nheight = 240\nfps = 30\nstills = []\n");
  boomsim::testing::ChildOptions in_dir;
  in_dir.dir = dir;
  const pid_t first =
      boomsim::testing::start_child(BOOMSIM_BINARY, {"run", "long.toml", "--out", "out"}, in_dir);
  // The first run holds the lock once its building folder is there.
  bool building = false;
  for (int i = 0; i < 500 && !building; ++i) {
    for (const std::string& name : names_in(dir)) building |= name.starts_with(".out.boomsim-");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(building);
  const Result second = boomsim({"run", "--only", "csv", "--out", "out"});
  const int first_code = boomsim::testing::wait_child(first);
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_NE(second.err.find("another boomsim run is writing out"), std::string::npos) << second.err;
  ASSERT_EQ(first_code, 0);
  EXPECT_TRUE(fs::exists(dir / "out" / "video.mp4"));
  EXPECT_FALSE(fs::exists(dir / "out" / "trajectory.csv"));
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"long.toml", "out"}));
}

TEST_F(Cli, FiguresRedrawsAndOverlaysFinishedRuns) {
  write_job("joints.toml",
            "name = \"joints\"\n[controller]\nactuation = \"joints\"\n"
            "[simulation]\nduration = 2\n");
  write_job("full.toml", "name = \"full\"\n[simulation]\nduration = 2\n");
  ASSERT_EQ(boomsim({"run", "joints.toml", "--out", "a", "--only", "csv"}).exit_code, 0);
  ASSERT_EQ(boomsim({"run", "full.toml", "--out", "b", "--only", "csv"}).exit_code, 0);
  const Result r =
      boomsim({"figures", "a", "b", "--out", "cmp", "--sets", "paper,solver", "--formats", "svg"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = read(dir / "cmp" / "fig1_theta2_tracking.svg");
  EXPECT_NE(svg.find("(joints)"), std::string::npos) << "the legend names each run";
  EXPECT_NE(svg.find("(full)"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "cmp" / "solver_step_size.svg"));
  EXPECT_FALSE(fs::exists(dir / "cmp" / "fig1_theta2_tracking.png"));

  EXPECT_EQ(boomsim({"figures", "a", "--out", "x", "--sets", "colour"}).exit_code, 1);
  EXPECT_EQ(boomsim({"figures", "nowhere", "--out", "x"}).exit_code, 2);
}

// figures --out and report --out are written as run --out is: a link planted at DIR is not
// followed (its target is left as it was), refused, or with --force replaced by a folder.
TEST_F(Cli, FiguresAndReportNeverWriteThroughALinkAtTheirOutputFolder) {
  write_job("short.toml", "name = \"short\"\n[simulation]\nduration = 0.5\n");
  ASSERT_EQ(boomsim({"run", "short.toml", "--out", "a", "--only", "csv"}).exit_code, 0);
  fs::create_directory(dir / "target");
  std::ofstream(dir / "target" / "keep.txt") << "someone else's";
  for (const std::string command : {"figures", "report"}) {
    fs::remove_all(dir / "out");
    fs::create_directory_symlink(dir / "target", dir / "out");
    std::vector<std::string> args = {command, "a", "--out", "out"};
    if (command == "figures") args.insert(args.end(), {"--formats", "svg"});
    const Result refused = boomsim(args);
    EXPECT_EQ(refused.exit_code, 1) << command;
    EXPECT_NE(refused.err.find("is a symbolic link"), std::string::npos) << refused.err;
    args.push_back("--force");
    const Result forced = boomsim(args);
    EXPECT_EQ(forced.exit_code, 0) << command << forced.err;
    EXPECT_FALSE(fs::is_symlink(dir / "out")) << command;
    EXPECT_TRUE(fs::is_directory(dir / "out")) << command;
    // The link's target holds what it held, and nothing was written into it.
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "target")) ++files;
    EXPECT_EQ(files, 1u) << command;
    EXPECT_EQ(read(dir / "target" / "keep.txt"), "someone else's");
  }
}

TEST_F(Cli, TheResolvedJobRunsAgainToTheSameTrajectory) {
  ASSERT_EQ(boomsim({"run", "--out", "a", "--only", "csv"}).exit_code, 0);
  const Result again = boomsim({"run", "a/job.resolved.toml", "--out", "b", "--only", "csv"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(read(dir / "a" / "trajectory.csv"), read(dir / "b" / "trajectory.csv"));
}

TEST_F(Cli, ValidateAcceptsTheShippedJobAndRejectsABadOneWithLineAndKey) {
  const Result good = boomsim({"validate", BOOMSIM_SOURCE_DIR "/assets/jobs/paper.toml"});
  EXPECT_EQ(good.exit_code, 0) << good.err;
  write_job("bad.toml", "name = \"bad\"\n[vehicle]\nl1 = -7.5\n");
  const Result bad = boomsim({"validate", "bad.toml"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.toml:3:6: vehicle.l1: got -7.5; accepted: a finite number > 0"),
            std::string::npos)
      << bad.err;
}

// 35,000 levels of dotted keys or headers overflowed the parser's stack (SIGSEGV) in every
// command that reads a job or an expectations file.
TEST_F(Cli, DeeplyNestedInputIsAnErrorWithLineAndKeyNeverACrash) {
  std::string dotted = "name = \"deep\"\nx", header = "[x";
  for (int i = 0; i < 35000; ++i) dotted += ".a", header += ".a";
  write_job("dotted.toml", dotted + " = 1\n");
  write_job("header.toml", header + "]\n");
  ASSERT_EQ(boomsim({"run", "--only", "csv", "--out", "good"}).exit_code, 0);
  for (const std::string file : {"dotted.toml", "header.toml"}) {
    // The key's position: line 2 column 1 for the dotted key, inside the brackets of the header.
    const std::string where = file + (file == "dotted.toml" ? ":2:1" : ":1:2") + ": x.a.a.a";
    for (const std::vector<std::string>& command : {std::vector<std::string>{"validate", file},
                                                    {"run", file, "--out", "out"},
                                                    {"submit", file, "--test-only"},
                                                    {"check", "good", "--expect", file}}) {
      const Result r = boomsim(command);
      EXPECT_EQ(r.exit_code, 2) << command[0] << " " << file << ": " << r.err.substr(0, 300);
      EXPECT_NE(r.err.find(where), std::string::npos) << command[0] << ": " << r.err.substr(0, 300);
      EXPECT_NE(r.err.find("levels deep; accepted: at most 32"), std::string::npos) << r.err;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// A run folder's job.resolved.toml is read back by `figures` and `report` through the same depth
// guard: a deeply nested one is an error at its line and key (exit 2), never a crash.
TEST_F(Cli, ADeeplyNestedResolvedJobReadBackIsAnErrorWithLineAndKey) {
  ASSERT_EQ(boomsim({"run", "--only", "csv", "--out", "good"}).exit_code, 0);
  std::string dotted = "x";
  for (int i = 0; i < 35000; ++i) dotted += ".a";
  {
    std::ofstream(dir / "good" / "job.resolved.toml") << "name = \"deep\"\n" << dotted << " = 1\n";
  }
  for (const std::vector<std::string>& command :
       {std::vector<std::string>{"figures", "good", "--out", "f"},
        {"report", "good", "--out", "r"}}) {
    const Result r = boomsim(command);
    EXPECT_EQ(r.exit_code, 2) << command[0] << ": " << r.err.substr(0, 300);
    EXPECT_NE(r.err.find("job.resolved.toml:2:1: x.a.a.a"), std::string::npos)
        << command[0] << ": " << r.err.substr(0, 300);
    EXPECT_NE(r.err.find("levels deep; accepted: at most 32"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "f"));
  EXPECT_FALSE(fs::exists(dir / "r"));
}

// A run folder's metrics.json or manifest.json that is JSON but not an object was a raw
// "[json.exception.type_error.307] cannot use erase() with array": it is named, as not an object.
TEST_F(Cli, ARunFoldersJsonThatIsNotAnObjectIsNamed) {
  ASSERT_EQ(boomsim({"run", "--only", "csv", "--out", "good"}).exit_code, 0);
  write_job("expect.toml", "\"settling_time.theta2\" = { below = 100 }\n");
  for (const char* file : {"metrics.json", "manifest.json"}) {
    fs::copy(dir / "good", dir / file, fs::copy_options::recursive);
    { std::ofstream(dir / file / file, std::ios::trunc) << "[[[1]]]\n"; }
    std::vector<std::vector<std::string>> commands = {{"report", file, "--out", "r"}};
    if (std::string(file) == "metrics.json")
      commands.push_back({"check", file, "--expect", "expect.toml"});
    for (const std::vector<std::string>& command : commands) {
      const Result r = boomsim(command);
      EXPECT_EQ(r.exit_code, 1) << command[0] << " " << file << ": " << r.err;
      EXPECT_NE(r.err.find(std::string(file) + "/" + file + ": not a JSON object"),
                std::string::npos)
          << command[0] << ": " << r.err;
      EXPECT_EQ(r.err.find("json.exception"), std::string::npos) << r.err;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "r"));
}

// A 3 GB job file took 39 s and 6.4 GB of memory to refuse: its size is checked before it is read
// (the message gives the size fstat saw; reading it would have hit the read's bound instead).
TEST_F(Cli, AnOversizedJobFileIsRefusedBeforeItIsRead) {
  { std::ofstream(dir / "huge.toml") << "name = \"huge\"\n"; }
  fs::resize_file(dir / "huge.toml", 3'000'000'000);  // sparse: no disk is used
  for (const std::vector<std::string>& command : {std::vector<std::string>{"validate", "huge.toml"},
                                                  {"run", "huge.toml", "--out", "out"},
                                                  {"submit", "huge.toml", "--test-only"}}) {
    const Result r = boomsim(command);
    EXPECT_EQ(r.exit_code, 2) << command[0] << ": " << r.err;
    EXPECT_NE(r.err.find("huge.toml:1:1: (file): it has 3000000000 bytes; accepted: at most "
                         "1048576 bytes"),
              std::string::npos)
        << r.err;
  }
}

TEST_F(Cli, AnInvalidJobRunsNothingAndWritesNothing) {
  write_job("bad.toml", "[simulation]\nduration = inf\n");
  const Result r = boomsim({"run", "bad.toml", "--out", "out"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_NE(r.err.find("simulation.duration"), std::string::npos) << r.err;
}

TEST_F(Cli, AMissingJobFileIsNamed) {
  const Result r = boomsim({"run", "nope.toml"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.toml"), std::string::npos) << r.err;
}

TEST_F(Cli, ASolverFailureExitsThreeWithTheTimeReachedAndNoCsv) {
  write_job("short.toml", "name = \"short\"\n[simulation]\nmax_steps = 10\n");
  const Result r = boomsim({"run", "short.toml"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("simulation failed at t = "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "boomsim-out" / "short" / "trajectory.csv"));
}

// Torque limits far below gravity: the booms fall. Stopped by the envelope (the default), the run
// exits 5 with every output written up to the first sample below the ground, and says where and
// when; told to warn, it runs to its end, exit 0, with the crossing listed.
TEST_F(Cli, AFallingJobStopsAtTheGroundWithExitFiveAndEveryOutputOrWarnsAndRunsOn) {
  const std::string fall =
      "name = \"fall\"\noutputs = [\"csv\", \"figures\", \"video\", \"report\"]\n"
      "[controller]\nactuation = \"joints\"\n[actuators]\ntorque_limit = [20000, 20000]\n"
      "[simulation]\nduration = 5\n[video]\nwidth = 320\nheight = 240\n";
  write_job("fall.toml", fall);
  const Result r = boomsim({"run", "fall.toml", "--out", "fall"});
  ASSERT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("fall.toml: envelope.ground: lowest point below envelope.ground = -2 m "
                       "from t = "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("the run left its envelope and was stopped at t = "), std::string::npos);
  for (const char* f : {"trajectory.csv", "video.mp4", "report.html", "metrics.json",
                        "manifest.json", "fig3_platform_path.png"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / "fall" / f)) << f;
  }
  const auto metrics = nlohmann::json::parse(read(dir / "fall" / "metrics.json"));
  const auto manifest = nlohmann::json::parse(read(dir / "fall" / "manifest.json"));
  EXPECT_EQ(metrics["ended"], "envelope");
  EXPECT_EQ(manifest["ended"], "envelope");
  ASSERT_EQ(manifest["envelope"]["violations"].size(), 1u);
  const double stopped_at = metrics["envelope"]["stopped_at"].get<double>();
  // The trajectory written ends at that sample: the platform (the lowest point as the booms fall
  // forward) below the ground there and not at the sample before.
  std::istringstream csv(read(dir / "fall" / "trajectory.csv"));
  std::string line, last, before;
  while (std::getline(csv, line)) {
    before = last;
    last = line;
  }
  auto column = [](const std::string& row, int k) {
    std::istringstream in(row);
    std::string cell;
    for (int i = 0; i <= k; ++i) std::getline(in, cell, ',');
    return std::stod(cell);
  };
  constexpr int kT = 0, kY = 28;  // t, ..., x, y
  EXPECT_EQ(column(last, kT), stopped_at);
  EXPECT_LT(column(last, kY), -2.0);
  EXPECT_GE(column(before, kY), -2.0);
  const std::string report = read(dir / "fall" / "report.html");
  EXPECT_NE(report.find("left its envelope"), std::string::npos);

  write_job("warn.toml", fall + "[envelope]\non_violation = \"warn\"\n");
  const Result w = boomsim({"run", "warn.toml", "--out", "warn", "--only", "csv"});
  EXPECT_EQ(w.exit_code, 0) << w.err;
  EXPECT_NE(w.err.find("warn.toml: envelope.ground: warning: lowest point below"),
            std::string::npos)
      << w.err;
  const auto warned = nlohmann::json::parse(read(dir / "warn" / "metrics.json"));
  EXPECT_EQ(warned["ended"], "end");
  EXPECT_EQ(warned["envelope"]["violations"][0]["first_time"].get<double>(), stopped_at);
}

// The shipped tipping example: a light chassis reaching out. The run stops (exit 5) at the first
// sample where the rear pad's reaction is below zero (R_rear, written beside the other columns),
// and metrics.json's stability names the front tipping line.
TEST_F(Cli, TheTippingExampleStopsWhenTheRearPadLifts) {
  const Result r = boomsim(
      {"run", BOOMSIM_SOURCE_DIR "/assets/jobs/tipping.toml", "--only", "csv", "--out", "tip"});
  ASSERT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("envelope.min_stability_margin: stability margin below "
                       "envelope.min_stability_margin = 0 from t = "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("the rear pad lifts: tipping over the front"), std::string::npos);
  std::istringstream csv(read(dir / "tip" / "trajectory.csv"));
  std::string header, line, last, before;
  std::getline(csv, header);
  EXPECT_EQ(header.substr(header.size() - 15), ",R_rear,R_front");
  while (std::getline(csv, line)) {
    before = last;
    last = line;
  }
  auto rear = [](const std::string& row) {  // the one before the last column
    const std::size_t end = row.rfind(','), start = row.rfind(',', end - 1);
    return std::stod(row.substr(start + 1, end - start - 1));
  };
  EXPECT_LT(rear(last), 0.0);
  EXPECT_GE(rear(before), 0.0);
  const auto metrics = nlohmann::json::parse(read(dir / "tip" / "metrics.json"));
  EXPECT_EQ(metrics["stability"]["tipping_line"], "front");
  EXPECT_LT(metrics["stability"]["min_margin"].get<double>(), 0.0);
}

// speed = "auto": the manifest records the time of every frame, monotone from 0 to the end, and
// the clock's range; a fixed speed records neither.
TEST_F(Cli, AnAutoSpeedVideoRecordsItsFrameTimes) {
  std::ofstream(dir / "auto.toml") << "name = \"auto\"\noutputs = [\"video\"]\n[simulation]\n"
                                      "duration = 1.0\n[video]\nwidth = 96\nheight = 64\n"
                                      "fps = 10\nstills = []\nspeed = \"auto\"\n";
  const Result r = boomsim({"run", "auto.toml", "--out", "auto"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto video = nlohmann::json::parse(read(dir / "auto" / "manifest.json"))["video"];
  ASSERT_EQ(video["speed"], "auto");
  const std::vector<double> times = video["frame_times"].get<std::vector<double>>();
  ASSERT_EQ(static_cast<long>(times.size()), video["frames"].get<long>());
  EXPECT_EQ(times.size(), 10u);  // as long as the run, at 10 fps
  EXPECT_EQ(times.front(), 0.0);
  for (std::size_t k = 0; k + 1 < times.size(); ++k) EXPECT_LT(times[k], times[k + 1]);
  EXPECT_LE(times.back(), 1.0);
  EXPECT_LT(video["slowest"].get<double>(), 1.0);  // the transient is slowed down
  EXPECT_GE(video["fastest"].get<double>(), video["slowest"].get<double>());
  std::ofstream(dir / "fixed.toml") << "name = \"fixed\"\noutputs = [\"video\"]\n[simulation]\n"
                                       "duration = 0.3\n[video]\nwidth = 96\nheight = 64\n"
                                       "fps = 10\nstills = []\n";
  ASSERT_EQ(boomsim({"run", "fixed.toml", "--out", "fixed"}).exit_code, 0);
  EXPECT_FALSE(nlohmann::json::parse(read(dir / "fixed" / "manifest.json"))["video"].contains(
      "frame_times"));
}

TEST_F(Cli, UsageErrorsExitOne) {
  EXPECT_EQ(boomsim({"run", "--only", "movie"}).exit_code, 1);
  EXPECT_EQ(boomsim({"figures", "--out", "x"}).exit_code, 1);
  EXPECT_EQ(boomsim({"fly"}).exit_code, 1);
  EXPECT_EQ(boomsim({"run", "--out"}).exit_code, 1);
  EXPECT_EQ(boomsim({"--version"}).exit_code, 0);
}

// validate's --max-* take what boomsimd's config takes (config_test holds the config to the same
// ends): a pixel limit below the smallest video frame (64 x 64) would refuse every video.
TEST_F(Cli, ValidateTakesTheServerLimitsABoomsimdConfigTakes) {
  const std::string job = BOOMSIM_SOURCE_DIR "/assets/jobs/paper.toml";
  EXPECT_EQ(boomsim({"validate", job, "--max-pixels", "4095"}).exit_code, 1);
  EXPECT_EQ(boomsim({"validate", job, "--max-pixels", "4096"}).exit_code, 2);  // the video's over
  EXPECT_EQ(boomsim({"validate", job, "--max-pixels", "921600"}).exit_code, 0);
  EXPECT_EQ(boomsim({"validate", job, "--max-duration", "0.0009"}).exit_code, 1);
  EXPECT_EQ(boomsim({"validate", job, "--max-duration", "1e6"}).exit_code, 0);
  EXPECT_EQ(boomsim({"validate", job, "--max-duration", "1.000001e6"}).exit_code, 1);
  EXPECT_EQ(boomsim({"validate", job, "--max-fps", "1001"}).exit_code, 1);
  EXPECT_EQ(boomsim({"validate", job, "--max-steps", "20000001"}).exit_code, 1);
  EXPECT_EQ(boomsim({"validate", job, "--max-steps", "20000000"}).exit_code, 0);
}

// --version and the manifest say the same: the project's version, a commit of this repository,
// and whether the tree had changes when it was built.
TEST_F(Cli, VersionNamesTheProjectVersionACommitOfThisRepositoryAndTheTreeState) {
  const Result v = boomsim({"--version"});
  ASSERT_EQ(v.exit_code, 0);
  std::smatch m;
  ASSERT_TRUE(std::regex_match(
      v.out, m, std::regex(R"(boomsim (\S+) \(([0-9a-f]{12}|unknown)(, modified)?\)\n)")))
      << v.out;
  EXPECT_EQ(m[1], BOOMSIM_PROJECT_VERSION);
  const std::string commit = m[2];
  if (commit != "unknown") {
    const int found = boomsim::testing::wait_child(boomsim::testing::start_child(
        "/usr/bin/git", {"-C", BOOMSIM_SOURCE_DIR, "cat-file", "-e", commit + "^{commit}"},
        {dir, dir / ".git-out", dir / ".git-err", {}}));
    EXPECT_EQ(found, 0) << commit << " is not a commit of " << BOOMSIM_SOURCE_DIR;
  }
  ASSERT_EQ(boomsim({"run", "--only", "csv", "--out", "run"}).exit_code, 0);
  const auto manifest = nlohmann::json::parse(read(dir / "run" / "manifest.json"))["boomsim"];
  EXPECT_EQ(manifest["version"], BOOMSIM_PROJECT_VERSION);
  EXPECT_EQ(manifest["commit"], commit);
  EXPECT_EQ(manifest["tree_clean"].get<bool>(), !m[3].matched);
}

}  // namespace

namespace {

// A job with every real-vehicle section: the feature columns, measured.csv (in the manifest),
// the vehicle figures, the report's sections, and `boomsim figures` redrawing from the CSV.
TEST_F(Cli, ARealVehicleRunWritesItsColumnsMeasurementsFiguresAndReportSections) {
  write_job("real.toml",
            // The chord pair: with torques at the pins and pin encoders this sampled loop
            // diverges at once (docs/VEHICLE.md); the test is of the outputs.
            "name = \"real\"\n[controller]\nactuation = \"joints\"\ntorque_map = \"chord\"\n"
            "c1 = 10\nc2 = 10\nsample_period = 0.002\ndelay = 0.001\n"
            "[actuators]\ntorque_limit = [1e9, 2e5]\nbandwidth = [300, 300]\n"
            "[sensors]\njoint_angle = \"chord\"\nsigma = { theta = 1e-5 }\n"
            "[disturbance]\nwind_speed = 12.5\nwind_start = 0.5\n"
            "payload_steps = [{ time = 1.0, load = 230 }]\n"
            "[simulation]\nduration = 1.5\n[figures]\nsets = [\"paper\", \"vehicle\"]\n"
            "formats = [\"png\"]\n");
  const Result r = boomsim({"run", "real.toml", "--out", "o", "--only", "csv,figures,report"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream csv(dir / "o" / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_TRUE(header.ends_with(",lyapunov,Q1_cmd,Q2_cmd,wind_Fx,wind_Fy,load")) << header;
  std::ifstream measured(dir / "o" / "measured.csv");
  std::string line;
  std::size_t rows = 0;
  std::getline(measured, line);
  EXPECT_EQ(line.rfind("t,theta1,theta2,", 0), 0u) << line;
  while (std::getline(measured, line)) ++rows;
  EXPECT_EQ(rows, 750u);  // 1.5 s at 2 ms, t = 0 included, the end not a tick
  const std::string manifest = read(dir / "o" / "manifest.json");
  EXPECT_NE(manifest.find("\"measured.csv\""), std::string::npos);
  EXPECT_NE(manifest.find("\"controller_ticks\": 750"), std::string::npos);
  for (const char* f : {"vehicle_joint_torques", "vehicle_wind_force", "vehicle_feedback_error"})
    EXPECT_GT(fs::file_size(dir / "o" / (std::string(f) + ".png")), 10000u) << f;
  const std::string report = read(dir / "o" / "report.html");
  for (const char* section :
       {"<h2>Drives</h2>", "<h2>Sampled control</h2>", "<h2>Sensors</h2>", "<h2>Disturbances</h2>"})
    EXPECT_NE(report.find(section), std::string::npos) << section;
  // Redrawn from the files: the columns read back.
  const Result again = boomsim({"figures", "o", "--out", "f", "--sets", "vehicle"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_GT(fs::file_size(dir / "f" / "vehicle_wind_force.png"), 10000u);
}

}  // namespace

namespace {

// A clamped-free run (the example's booms, one move of its path, ending at 11.0 s): the sway
// figures, the sway cards and the frequencies in the report and manifest, and `boomsim figures`
// redrawing the sway from trajectory.csv's sway_x, sway_y, tip1, tip2 (not the pinned-pinned
// "none").
constexpr const char* kClampedFreeJob =
    "name = \"clamped\"\n[vehicle]\nmodel = \"full\"\nmodes = \"clamped-free\"\n"
    "EI1 = 2.0e7\nEI2 = 5.0e6\nload = 200\ndamping = 0.02\n"
    "[initial]\nplatform = [4.0, 10.0]\n[reference]\nkind = \"platform-path\"\n"
    "waypoints = [[4.0, 10.0], [6.0, 11.0]]\nprofile = \"quintic\"\nstart_time = 0.5\n"
    "[controller]\nkind = \"pd\"\n[simulation]\nduration = 12\n"
    "[figures]\nsets = [\"sway\"]\nformats = [\"png\", \"svg\"]\n";

TEST_F(Cli, AClampedFreeRunDrawsAndRedrawsItsSway) {
  write_job("clamped.toml", kClampedFreeJob);
  const Result r = boomsim({"run", "clamped.toml", "--out", "o", "--only", "csv,figures,report"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"sway_platform", "sway_tip_deflection"}) {
    EXPECT_GT(fs::file_size(dir / "o" / (std::string(f) + ".png")), 10000u) << f;
    EXPECT_EQ(read(dir / "o" / (std::string(f) + ".svg")).find("pinned-pinned"), std::string::npos);
  }
  const nlohmann::json metrics = nlohmann::json::parse(read(dir / "o" / "metrics.json"));
  ASSERT_TRUE(metrics["platform_sway"]["applies"].get<bool>());
  const std::string report = read(dir / "o" / "report.html");
  EXPECT_NE(report.find("peak platform sway"), std::string::npos);
  EXPECT_NE(report.find("platform sway after the last move (segment 1 ends"), std::string::npos);
  EXPECT_NE(report.find("<h2>Frequencies</h2>"), std::string::npos);
  const nlohmann::json manifest = nlohmann::json::parse(read(dir / "o" / "manifest.json"));
  EXPECT_TRUE(manifest["frequencies"]["cantilever"]["applies"].get<bool>());
  const Result again = boomsim({"figures", "o", "--out", "f"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const char* f : {"sway_platform", "sway_tip_deflection"}) {
    EXPECT_GT(fs::file_size(dir / "f" / (std::string(f) + ".png")), 10000u) << f;
    // The same curves from the CSV: the sway columns read back, the modes known from the job.
    const std::string svg = read(dir / "f" / (std::string(f) + ".svg"));
    EXPECT_EQ(svg.find("pinned-pinned"), std::string::npos) << f;
    EXPECT_EQ(svg, read(dir / "o" / (std::string(f) + ".svg"))) << f;
  }
}

// The paper job's deflections are solver noise: its video draws the booms straight and says so
// (manifest, frame); a bowed initial state is still drawn bowed.
TEST_F(Cli, SolverNoiseIsDrawnStraightAndARealBowIsNot) {
  write_job("small.toml", kSmallVideoJob);
  ASSERT_EQ(boomsim({"run", "small.toml", "--out", "quiet", "--only", "video"}).exit_code, 0);
  const std::string quiet = read(dir / "quiet" / "manifest.json");
  EXPECT_NE(quiet.find("\"drawn_straight\": true"), std::string::npos) << quiet;
  EXPECT_NE(quiet.find("\"exaggeration\": 0.0"), std::string::npos) << quiet;
  write_job("bowed.toml", std::string(kSmallVideoJob) + "[initial]\nq11 = 0.02\n");
  ASSERT_EQ(boomsim({"run", "bowed.toml", "--out", "bowed", "--only", "video"}).exit_code, 0);
  const std::string bowed = read(dir / "bowed" / "manifest.json");
  EXPECT_NE(bowed.find("\"drawn_straight\": false"), std::string::npos) << bowed;
}

}  // namespace

namespace {

// `boomsim study validate` prints the variant count, `study list` every variant's values in
// index order; a bad study is exit 2 with its line and key.
TEST_F(Cli, StudyValidateAndListShowTheVariants) {
  write_job("gains.toml",
            "name = \"gains\"\n[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 10]\n"
            "[[grid]]\nkey = \"controller.c2\"\nrange = { from = 5, to = 40, count = 8 }\n");
  const Result v = boomsim({"study", "validate", "gains.toml"});
  ASSERT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE(v.out.find("16 variants (grid 2 x 8)"), std::string::npos) << v.out;
  const Result l = boomsim({"study", "list", "gains.toml"});
  ASSERT_EQ(l.exit_code, 0) << l.err;
  EXPECT_EQ(l.out.rfind("index,controller.c1,controller.c2\n0,5,5\n1,5,10\n", 0), 0u) << l.out;
  EXPECT_NE(l.out.find("\n15,10,40\n"), std::string::npos) << l.out;
  write_job("bad.toml", "name = \"bad\"\n[[grid]]\nkey = \"controller.c2\"\nvalues = [1, -5]\n");
  const Result bad = boomsim({"study", "validate", "bad.toml"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.toml:4:10: grid[0].values: variant 1 sets controller.c2 = -5; "
                         "accepted:"),
            std::string::npos)
      << bad.err;
  const Result unknown = boomsim({"study", "frobnicate", "gains.toml"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("accepted: validate, list, run, resume, status, collect"),
            std::string::npos)
      << unknown.err;
}

class LinearCli : public Cli {
 protected:
  // `boomsim linearize job.toml --at AT --out lin` of the job `text`: its linear.json (null when
  // it failed, with its output in `result`).
  nlohmann::json linearize(const std::string& text, const std::string& at) {
    write_job("job.toml", text);
    result = boomsim({"linearize", "job.toml", "--at", at, "--out", "lin"});
    if (result.exit_code != 0) return nullptr;
    return nlohmann::json::parse(read(dir / "lin" / "linear.json"));
  }
  Result result;
};

// linearize: linear.json (the models with their signals, the operating point, poles and modes)
// and the Bode figures of each output against each input, PNG and SVG.
TEST_F(LinearCli, WritesTheModelsAndTheirBodeFigures) {
  const auto model = linearize(
      "name = \"pd\"\n[controller]\nkind = \"pd\"\nactuation = \"joints\"\n"
      "[simulation]\nduration = 2\n[figures]\nwidth = 300\nheight = 200\n",
      "1");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("pd linearised at t = 1 s"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("wrote lin/linear.json and 8 Bode figures"), std::string::npos)
      << result.out;
  EXPECT_EQ(model["at"], 1.0);
  const auto& plant = model["plant"];
  EXPECT_EQ(plant["A"].size(), 12u);
  EXPECT_EQ(plant["B"][0].size(), 2u);
  EXPECT_EQ(plant["C"].size(), 4u);
  EXPECT_EQ(plant["inputs"][1]["name"], "U2");
  EXPECT_EQ(plant["inputs"][1]["unit"], "N m");
  EXPECT_EQ(plant["outputs"][2]["name"], "platform_x");
  EXPECT_EQ(plant["poles"].size(), 12u);
  const auto& loop = model["closed_loop"];
  ASSERT_EQ(loop["inputs"].size(), 2u) << "PD reads the joint angles' reference only";
  EXPECT_EQ(loop["inputs"][0]["name"], "r_theta1");
  for (const auto& m : loop["modes"]) EXPECT_GT(m["damping"].get<double>(), 0) << m;
  EXPECT_EQ(model["operating_point"]["state"].size(), 12u);
  for (const std::string system : {"plant_U1", "plant_U2", "loop_r_theta1", "loop_r_theta2"}) {
    for (const std::string part : {"_magnitude", "_phase"}) {
      EXPECT_EQ(read(dir / "lin" / ("bode_" + system + part + ".png")).substr(1, 3), "PNG");
      EXPECT_NE(read(dir / "lin" / ("bode_" + system + part + ".svg")).find("<svg"),
                std::string::npos);
    }
  }
}

TEST_F(LinearCli, GivesThePaperLoopsAnalyticPoles) {
  const auto model = linearize(
      "name = \"paper\"\n[figures]\nformats = [\"png\"]\nwidth = 300\nheight = 200\n", "3");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  ASSERT_EQ(model["closed_loop"]["poles"].size(), 12u);
  for (const auto& pole : model["closed_loop"]["poles"]) {  // −20 ± 1i, six-fold
    EXPECT_NEAR(pole[0].get<double>(), -20, 2e-5) << pole;
    EXPECT_NEAR(std::abs(pole[1].get<double>()), 1, 2e-5) << pole;
  }
  EXPECT_NE(result.out.find("-20           ± 1i"), std::string::npos) << result.out;
}

TEST_F(LinearCli, RefusesABadTimeABadJobAndALinkAtItsFolder) {
  write_job("short.toml", "name = \"short\"\n[simulation]\nduration = 2\n");
  for (const std::string at : {"30", "-1", "soon", "nan"}) {
    const Result r = boomsim({"linearize", "short.toml", "--at", at, "--out", "lin"});
    EXPECT_EQ(r.exit_code, 1) << at;
    EXPECT_NE(r.err.find("--at: expected a number from 0 to 2, got '" + at + "'"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("from 0 to its duration"), std::string::npos) << r.err;
  }
  write_job("bad.toml", "name = \"bad\"\n[vehicle]\nl1 = -7.5\n");
  const Result bad = boomsim({"linearize", "bad.toml", "--out", "lin"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.toml:3:"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "lin"));
  EXPECT_EQ(boomsim({"linearize", "short.toml", "other.toml"}).exit_code, 1);
  fs::create_directory(dir / "target");
  fs::create_directory_symlink(dir / "target", dir / "lin");
  const Result link = boomsim({"linearize", "short.toml", "--out", "lin"});
  EXPECT_EQ(link.exit_code, 1);
  EXPECT_NE(link.err.find("is a symbolic link"), std::string::npos) << link.err;
  EXPECT_TRUE(fs::is_empty(dir / "target"));
}

}  // namespace
