// Runs the real `boomsim study` commands: kill -9 at random moments and resume, refusals and
// messages as a user sees them.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/child_process.h"
#include "tests/study_folder.h"

namespace {

namespace fs = std::filesystem;
using boomsim::testing::read_text;
using boomsim::testing::started_times;
using nlohmann::json;

// Starts `boomsim ARGS` in `dir` with its output in dir/.out and dir/.err.
pid_t start(const fs::path& dir, std::vector<std::string> args) {
  return boomsim::testing::start_child(BOOMSIM_BINARY, std::move(args), {dir, ".out", ".err", {}});
}

int finish(pid_t pid) {
  return boomsim::testing::wait_child(pid);
}

// 400 variants of the paper job (20 s simulated): about 0.4 s on two threads.
const char* kStudy =
    "name = \"kill\"\n"
    "[[grid]]\nkey = \"controller.c1\"\nrange = { from = 8, to = 12, count = 20 }\n"
    "[[grid]]\nkey = \"controller.c2\"\nrange = { from = 8, to = 12, count = 20 }\n";

TEST(StudyCli, KillNineAtRandomMomentsThenResumeCompletesWithoutRunningAVariantTwice) {
  boomsim::testing::TempFolder tmp;
  std::ofstream(tmp.path / "kill.toml") << kStudy;
  const fs::path runs = tmp.path / "out" / "runs";
  std::mt19937 rng(20261216);
  std::map<std::size_t, std::string> seen;  // every completed variant's start time, once seen
  std::vector<std::size_t> done_after;
  // Published variant folders (a building folder's name starts with '.').
  auto published = [&] {
    std::size_t n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(runs, ec))
      n += e.path().filename().string()[0] != '.';
    return n;
  };
  for (int round = 0; round < 6; ++round) {
    const pid_t pid = start(tmp.path, {"study", "run", "kill.toml", "--out", "out", "--jobs", "2"});
    if (round == 0) {
      // Early: while the folder is made or the first variants run.
      std::this_thread::sleep_for(
          std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 30)(rng)));
    } else {
      // Inside the study whatever this build's speed: after 10 to 50 more variants, then 0 to 5 ms.
      const std::size_t target =
          std::min<std::size_t>(390, seen.size() + std::uniform_int_distribution<int>(10, 50)(rng));
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      int status = 0;
      while (published() < target && std::chrono::steady_clock::now() < deadline) {
        if (waitpid(pid, &status, WNOHANG) == pid) {
          ADD_FAILURE() << "the study exited (status " << status
                        << ") before the kill: " << read_text(tmp.path / ".err");
          return;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      std::this_thread::sleep_for(
          std::chrono::microseconds(std::uniform_int_distribution<int>(0, 5000)(rng)));
    }
    kill(pid, SIGKILL);
    EXPECT_EQ(finish(pid), 128 + SIGKILL) << "the study ended before the kill";
    for (const auto& [index, t] : started_times(runs)) {
      auto [it, fresh] = seen.emplace(index, t);
      EXPECT_EQ(it->second, t) << "variant " << index << " ran again after a kill";
    }
    done_after.push_back(seen.size());
  }
  // The kills fell inside the study, not only before its first variant.
  EXPECT_GT(seen.size(), 0u);
  EXPECT_LT(seen.size(), 400u);
  const pid_t pid = start(tmp.path, {"study", "resume", "out"});
  ASSERT_EQ(finish(pid), 0) << read_text(tmp.path / ".err");
  EXPECT_NE(read_text(tmp.path / ".err").find("400 variants: 400 completed, 0 failed, 0 missing"),
            std::string::npos)
      << read_text(tmp.path / ".err");
  const auto final_times = started_times(runs);
  EXPECT_EQ(final_times.size(), 400u);
  for (const auto& [index, t] : seen) EXPECT_EQ(final_times.at(index), t) << index;
  // Nothing of the killed runs is left: only the 400 variant folders.
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(runs)) {
    ++entries;
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
  }
  EXPECT_EQ(entries, 400u);
  const std::string summary = read_text(tmp.path / "out" / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 401);
  EXPECT_EQ(summary.find("MISSING"), std::string::npos);
  EXPECT_EQ(summary.find("FAILED"), std::string::npos);
  std::cout << "variants completed after each kill:";
  for (std::size_t n : done_after) std::cout << " " << n;
  std::cout << "\n";
}

TEST(StudyCli, RunIntoAFolderOfAnotherStudyIsRefusedAndStatusCounts) {
  boomsim::testing::TempFolder tmp;
  std::ofstream(tmp.path / "a.toml") << "name = \"a\"\n[job.simulation]\nduration = 1.0\n"
                                        "[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 10]\n";
  std::ofstream(tmp.path / "b.toml") << "name = \"b\"\n[job.simulation]\nduration = 1.0\n"
                                        "[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 11]\n";
  ASSERT_EQ(finish(start(tmp.path, {"study", "run", "a.toml", "--out", "s"})), 0)
      << read_text(tmp.path / ".err");
  EXPECT_EQ(read_text(tmp.path / ".out"), "s\n");
  EXPECT_EQ(finish(start(tmp.path, {"study", "run", "b.toml", "--out", "s"})), 1);
  const std::string err = read_text(tmp.path / ".err");
  EXPECT_NE(err.find("boomsim: s holds another study ('a' from a.toml"), std::string::npos) << err;
  EXPECT_NE(err.find("not b.toml"), std::string::npos) << err;
  // The same study again runs nothing.
  ASSERT_EQ(finish(start(tmp.path, {"study", "run", "a.toml", "--out", "s"})), 0);
  EXPECT_NE(read_text(tmp.path / ".err").find("2 of 2 variants already have results"),
            std::string::npos);
  fs::remove_all(tmp.path / "s" / "runs" / "1");
  ASSERT_EQ(finish(start(tmp.path, {"study", "status", "s"})), 0);
  EXPECT_EQ(read_text(tmp.path / ".out"), "a: 2 variants: 1 completed, 0 failed, 1 missing\n");
  ASSERT_EQ(finish(start(tmp.path, {"study", "status", "s", "--json"})), 0);
  const json status = json::parse(read_text(tmp.path / ".out"));
  EXPECT_EQ(status["missing"], 1);
  // A file that is not a study folder.
  EXPECT_EQ(finish(start(tmp.path, {"study", "resume", "a.toml"})), 1);
  EXPECT_NE(read_text(tmp.path / ".err").find("a.toml is not a study folder"), std::string::npos);
  // A study.json that is JSON but not an object was a raw "[json.exception.type_error.306]".
  fs::copy(tmp.path / "s", tmp.path / "array", fs::copy_options::recursive);
  std::ofstream(tmp.path / "array" / "study.json", std::ios::trunc) << "[[1]]\n";
  EXPECT_EQ(finish(start(tmp.path, {"study", "status", "array"})), 1);
  EXPECT_NE(read_text(tmp.path / ".err").find("array/study.json: not a study folder"),
            std::string::npos)
      << read_text(tmp.path / ".err");
}

// A variant whose booms fall through the ground is neither ok nor FAILED: the study counts it
// as having left its envelope, the summary says ENVELOPE with what stopped it, and `check` can
// expect none.
TEST(StudyCli, AVariantThatLeavesItsEnvelopeIsCountedAsSuch) {
  boomsim::testing::TempFolder tmp;
  std::ofstream(tmp.path / "fall.toml")
      << "name = \"fall\"\n[job.controller]\nactuation = \"joints\"\n"
         "[job.simulation]\nduration = 5\n"
         "[[grid]]\nkey = \"actuators.torque_limit\"\nvalues = [1e6, 20000]\n";
  ASSERT_EQ(finish(start(tmp.path, {"study", "run", "fall.toml", "--out", "s"})), 0)
      << read_text(tmp.path / ".err");
  ASSERT_EQ(finish(start(tmp.path, {"study", "status", "s"})), 0);
  EXPECT_EQ(read_text(tmp.path / ".out"),
            "fall: 2 variants: 1 completed, 0 failed, 1 left the envelope, 0 missing\n");
  const json summary = json::parse(read_text(tmp.path / "s" / "summary.json"));
  EXPECT_EQ(summary["rows"][0]["status"], "ok");
  EXPECT_EQ(summary["rows"][1]["status"], "ENVELOPE");
  EXPECT_NE(summary["rows"][1]["message"].get<std::string>().find("envelope.ground"),
            std::string::npos);
  std::ofstream(tmp.path / "e.toml") << "[variants]\nenvelope = 0\nfailed = 0\n";
  EXPECT_EQ(finish(start(tmp.path, {"check", "s", "--expect", "e.toml"})), 4);
  const std::string out = read_text(tmp.path / ".out") + read_text(tmp.path / ".err");
  EXPECT_NE(out.find("FAIL  variants: 1 envelope of 2, expected at most 0 (1)"), std::string::npos)
      << out;
}

// 35,000 levels of dotted keys, where `x.a.a.a` stands (its first parts).
std::string deeply_nested_key() {
  std::string key = "x";
  for (int i = 0; i < 35000; ++i) key += ".a";
  return key;
}

// Every text a study command parses goes through the one depth guard: the study file (its
// [job] overrides too), its base job, and what resume, status and check read back from a study
// folder (study.resolved.toml, base.toml, an expectations file). Each is an error at its
// FILE:LINE:COL and key, never a crash (a base of 35,000 dotted keys segfaulted `study
// validate`, `list` and `run`).
TEST(StudyCli, DeeplyNestedStudyTextsAreErrorsWithLineAndKeyNeverACrash) {
  boomsim::testing::TempFolder tmp;
  const std::string deep = deeply_nested_key() + " = 1\n";
  std::ofstream(tmp.path / "overrides.toml") << "name = \"o\"\n[job.simulation]\n" << deep;
  std::ofstream(tmp.path / "deep-base.toml") << "name = \"b\"\n" << deep;
  std::ofstream(tmp.path / "with-base.toml") << "name = \"w\"\nbase = \"deep-base.toml\"\n";
  for (const auto& [file, where] : {std::pair{"overrides.toml", "overrides.toml:3:1: x.a.a.a"},
                                    {"with-base.toml", "deep-base.toml:2:1: x.a.a.a"}}) {
    for (const std::vector<std::string>& command :
         {std::vector<std::string>{"study", "validate", file},
          {"study", "list", file},
          {"study", "run", file, "--out", "never"}}) {
      EXPECT_EQ(finish(start(tmp.path, command)), 2) << command[1] << " " << file;
      const std::string err = read_text(tmp.path / ".err");
      EXPECT_NE(err.find(where), std::string::npos) << command[1] << ": " << err.substr(0, 300);
      EXPECT_NE(err.find("levels deep; accepted: at most 32"), std::string::npos) << err;
    }
  }
  EXPECT_FALSE(fs::exists(tmp.path / "never"));
  // A study folder's files read back.
  std::ofstream(tmp.path / "small.toml") << "name = \"small\"\n[job.simulation]\nduration = 0.5\n"
                                            "[[grid]]\nkey = \"controller.c1\"\nvalues = [5]\n";
  ASSERT_EQ(finish(start(tmp.path, {"study", "run", "small.toml", "--out", "s"})), 0)
      << read_text(tmp.path / ".err");
  std::ofstream(tmp.path / "expect.toml") << deep;
  EXPECT_EQ(finish(start(tmp.path, {"check", "s", "--expect", "expect.toml"})), 2);
  EXPECT_NE(read_text(tmp.path / ".err").find("expect.toml:1:1: x.a.a.a"), std::string::npos)
      << read_text(tmp.path / ".err").substr(0, 300);
  for (const char* file : {"study.resolved.toml", "base.toml"}) {
    const std::string copy = std::string("s-") + file;
    fs::copy(tmp.path / "s", tmp.path / copy, fs::copy_options::recursive);
    std::ofstream(tmp.path / copy / file, std::ios::trunc) << deep;
    for (const char* verb : {"resume", "status", "collect"}) {
      const int code = finish(start(tmp.path, {"study", verb, copy}));
      EXPECT_TRUE(code == 1 || code == 2) << verb << " " << copy << ": exit " << code;
      const std::string err = read_text(tmp.path / ".err");
      EXPECT_NE(err.find(copy + "/" + file + ":1:1: x.a.a.a"), std::string::npos)
          << verb << ": " << err.substr(0, 300);
      EXPECT_NE(err.find("levels deep; accepted: at most 32"), std::string::npos) << err;
    }
  }
}

// After a study stopped on a full disk: none of its variants FAILED, some are missing, and once
// the disk has room `resume` completes it (its last line says `counts`).
void expect_missing_then_resumed(const fs::path& dir, const boomsim::testing::SmallDisk& disk,
                                 const std::string& out, const std::string& counts) {
  ASSERT_EQ(finish(start(dir, {"study", "status", out, "--json"})), 0);
  const json status = json::parse(read_text(dir / ".out"));
  EXPECT_EQ(status["failed"], 0) << status.dump();
  EXPECT_GT(status["missing"], 0) << status.dump();
  ASSERT_TRUE(disk.resize("64m"));
  ASSERT_EQ(finish(start(dir, {"study", "resume", out})), 0) << read_text(dir / ".err");
  EXPECT_NE(read_text(dir / ".err").find(counts), std::string::npos) << read_text(dir / ".err");
}

// On a 2 MB disk, variants were recorded FAILED ("No space left on device"): the machine's
// failure counted as the model's. A variant whose files cannot be written stays missing, the run
// stops with the cause, and `resume` completes the study once there is room.
TEST(StudyCli, AFullDiskStopsTheStudyAndLeavesTheVariantMissingForResume) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  boomsim::testing::TempFolder tmp;
  const boomsim::testing::SmallDisk disk(tmp.path / "disk", "2m");
  ASSERT_EQ(disk.error, "");
  // About 0.6 MB of trajectory.csv per variant: the disk is full within the first few.
  std::ofstream(tmp.path / "full.toml")
      << "name = \"full\"\noutputs = [\"csv\"]\n[job.simulation]\nduration = 10\n"
         "[[grid]]\nkey = \"controller.c1\"\nrange = { from = 8, to = 12, count = 12 }\n";
  const std::string out = (disk.at / "s").string();
  EXPECT_EQ(finish(start(tmp.path, {"study", "run", "full.toml", "--out", out, "--jobs", "2"})), 1);
  const std::string err = read_text(tmp.path / ".err");
  EXPECT_NE(err.find("boomsim: study full stopped: the files of variant "), std::string::npos)
      << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  EXPECT_NE(err.find("it is left missing, not counted as failed"), std::string::npos) << err;
  std::size_t failures = 0;
  for (const auto& e : fs::directory_iterator(disk.at / "s" / "runs"))
    failures += fs::exists(e.path() / "failure.json");
  EXPECT_EQ(failures, 0u);
  expect_missing_then_resumed(tmp.path, disk, out,
                              "12 variants: 12 completed, 0 failed, 0 missing");
}

// The video encoder reports no failed write: a video that filled the disk was a FAILED variant
// ("Invalid data found when processing input"). It is the machine's failure too.
TEST(StudyCli, AFullDiskWhileAVideoIsEncodedLeavesTheVariantMissing) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  boomsim::testing::TempFolder tmp;
  const boomsim::testing::SmallDisk disk(tmp.path / "disk", "200k");
  ASSERT_EQ(disk.error, "");
  // About 90 kB of video per variant.
  std::ofstream(tmp.path / "video.toml")
      << "name = \"video\"\noutputs = [\"video\"]\n[job.simulation]\nduration = 5\n"
         "[job.video]\nwidth = 640\nheight = 480\nfps = 30\nstills = []\n"
         "[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 6, 7]\n";
  const std::string out = (disk.at / "s").string();
  EXPECT_EQ(finish(start(tmp.path, {"study", "run", "video.toml", "--out", out, "--jobs", "1"})),
            1);
  const std::string err = read_text(tmp.path / ".err");
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  EXPECT_NE(err.find("it is left missing, not counted as failed"), std::string::npos) << err;
  expect_missing_then_resumed(tmp.path, disk, out, "3 variants: 3 completed, 0 failed, 0 missing");
}

}  // namespace

namespace {

// The report of a two-axis grid: a heatmap per metric (PNG and SVG), best and worst linked to
// the variants the summary says, and video_for's video in the worst variant's folder.
TEST(StudyCli, TheReportShowsHeatmapsBestAndWorstAndTheWorstVariantsVideo) {
  boomsim::testing::TempFolder tmp;
  std::ofstream(tmp.path / "g.toml")
      << "name = \"g\"\nmetrics = [\"settling_time.theta2\", \"peak_joint_torque.Q2\"]\n"
         "video_for = [\"worst:settling_time.theta2\"]\n"
         "[job.simulation]\nduration = 2.0\n"
         "[job.video]\nwidth = 96\nheight = 64\nfps = 10\nstills = [0.0]\n"
         "[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 20]\n"
         "[[grid]]\nkey = \"controller.c2\"\nvalues = [5, 10, 40]\n";
  ASSERT_EQ(finish(start(tmp.path, {"study", "run", "g.toml", "--out", "s"})), 0)
      << read_text(tmp.path / ".err");
  const fs::path s = tmp.path / "s";
  for (const char* m : {"settling_time-theta2", "peak_joint_torque-Q2"})
    for (const char* ext : {".png", ".svg"})
      EXPECT_TRUE(fs::exists(s / "figures" / (std::string("study_") + m + "_heatmap" + ext)))
          << m << ext;
  // The worst settling time, from summary.csv.
  std::istringstream csv(read_text(s / "summary.csv"));
  std::string line;
  std::getline(csv, line);
  double worst = -1;
  std::string worst_index, best_index;
  double best = 1e300;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    const double v = std::stod(f[4]);
    if (v > worst) worst = v, worst_index = f[0];
    if (v < best) best = v, best_index = f[0];
  }
  const std::string report = read_text(s / "report.html");
  EXPECT_NE(report.find("<td>settling_time.theta2</td><td class=num>6</td><td><a href=\"runs/" +
                        best_index + "/\">variant " + best_index + "</a>"),
            std::string::npos)
      << report.substr(0, 3000);
  EXPECT_NE(report.find("<a href=\"runs/" + worst_index + "/\">variant " + worst_index + "</a>: "),
            std::string::npos);
  EXPECT_NE(report.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(report.find("src=\"runs/" + worst_index + "/video.mp4\""), std::string::npos);
  EXPECT_NE(report.find("Rank correlations (Spearman)"), std::string::npos);
  EXPECT_GT(fs::file_size(s / "runs" / worst_index / "video.mp4"), 1000u);
  EXPECT_NE(read_text(s / "runs" / worst_index / "manifest.json").find("\"video.mp4\""),
            std::string::npos);
  // Only that variant has a video; the summary did not change.
  std::size_t videos = 0;
  for (const auto& e : fs::directory_iterator(s / "runs"))
    videos += fs::exists(e.path() / "video.mp4");
  EXPECT_EQ(videos, 1u);
  const std::string summary = read_text(s / "summary.csv");
  ASSERT_EQ(finish(start(tmp.path, {"study", "collect", "s"})), 0) << read_text(tmp.path / ".err");
  EXPECT_EQ(read_text(s / "summary.csv"), summary);
}

// A three-axis grid on a path job in wind: 2 x 2 x 2 variants, short.
const char* kThreeAxes =
    "name = \"three\"\n"
    "metrics = [\"platform_path.cross_track.max_abs_after_first_second\"]\n"
    "[job.initial]\nplatform = [4.0, 10.0]\n"
    "[job.reference]\nkind = \"platform-path\"\nwaypoints = [[4.0, 10.0], [4.3, 10.15]]\n"
    "profile = \"quintic\"\nstart_time = 0.2\n"
    "[job.disturbance]\nwind_speed = 12.5\nbasket_area = 2.0\n"
    "[job.simulation]\nduration = 2.5\n"
    "[[grid]]\nkey = \"controller.c1\"\nvalues = [5, 20]\n"
    "[[grid]]\nkey = \"controller.c2\"\nvalues = [5, 40]\n"
    "[[grid]]\nkey = \"vehicle.load\"\nvalues = [0, 300]\n";

TEST(StudyCli, ThreeAxesGiveWorstAndBestHeatmapsAndCheckAndTheReportNameTheCellsThatPass) {
  boomsim::testing::TempFolder tmp;
  std::ofstream(tmp.path / "t.toml") << kThreeAxes;
  ASSERT_EQ(finish(start(tmp.path, {"study", "run", "t.toml", "--out", "s"})), 0)
      << read_text(tmp.path / ".err");
  const fs::path s = tmp.path / "s";
  const std::string metric = "platform_path.cross_track.max_abs_after_first_second";
  for (const char* pair :
       {"controller-c1_controller-c2", "controller-c1_vehicle-load", "controller-c2_vehicle-load"})
    for (const char* end : {"_max.png", "_max.svg", "_min.png", "_min.svg"})
      EXPECT_TRUE(fs::exists(s / "figures" /
                             ("heatmap_platform_path-cross_track-max_abs_after_first_second_" +
                              std::string(pair) + end)))
          << pair << end;
  // From summary.csv: per (c1, c2) the worst over the loads; the bound between the median
  // and the next of those maxima, so that some cells pass and some do not.
  std::istringstream csv(read_text(s / "summary.csv"));
  std::string line;
  std::getline(csv, line);
  std::map<std::pair<double, double>, double> worst;  // by (c1, c2), in numeric order
  std::map<std::pair<double, double>, std::string> written;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    const std::pair<double, double> cell{std::stod(f[2]), std::stod(f[3])};
    double& w = worst.try_emplace(cell, 0.0).first->second;
    w = std::max(w, std::stod(f[5]));
    written[cell] = "(" + f[2] + ", " + f[3] + ")";
  }
  ASSERT_EQ(worst.size(), 4u);
  std::vector<double> maxima;
  for (const auto& [cell, w] : worst) maxima.push_back(w);
  std::sort(maxima.begin(), maxima.end());
  const double bound = 0.5 * (maxima[1] + maxima[2]);
  std::vector<std::pair<double, double>> cells;  // in the order the check lists them
  std::string listed;
  for (const auto& [cell, w] : worst) {
    if (w >= bound) continue;
    cells.push_back(cell);
    listed += (listed.empty() ? "" : ", ") + written[cell];
  }
  std::ostringstream expect;
  expect.precision(17);
  expect << "\"" << metric << "\" = { all_below = " << bound << " }\n";
  std::ofstream(tmp.path / "e.toml") << expect.str();
  EXPECT_EQ(finish(start(tmp.path, {"check", "s", "--expect", "e.toml", "--json"})), 4);
  const json j = json::parse(read_text(tmp.path / ".out"));
  const json& pairs = j["expectations"][0]["pairs"];
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0]["keys"], json({"controller.c1", "controller.c2"}));
  EXPECT_EQ(pairs[0]["for_every"], "vehicle.load");
  using Cells = std::vector<std::pair<double, double>>;
  EXPECT_EQ(pairs[0]["holds_at"].get<Cells>(), cells);
  EXPECT_EQ(j["expectations"][0]["pass_count"].get<std::size_t>() +
                j["expectations"][0]["fail_count"].get<std::size_t>(),
            8u);
  // The text says the same, and the report made afterwards lists those cells.
  EXPECT_EQ(finish(start(tmp.path, {"check", "s", "--expect", "e.toml"})), 4);
  EXPECT_NE(read_text(tmp.path / ".out")
                .find("(controller.c1, controller.c2) for every vehicle.load: " + listed + "\n"),
            std::string::npos)
      << read_text(tmp.path / ".out");
  ASSERT_EQ(finish(start(tmp.path, {"study", "report", "s", "--expect", "e.toml"})), 0)
      << read_text(tmp.path / ".err");
  const std::string report = read_text(s / "report.html");
  EXPECT_NE(report.find("<b>(controller.c1, controller.c2) for every vehicle.load</b>: " + listed +
                        "</p>"),
            std::string::npos);
  EXPECT_NE(report.find("Expectations: who passes"), std::string::npos);
  // The figures name the keys by their rows and draw the bound: the SVGs' descriptions.
  const std::string strip =
      read_text(s / "figures" /
                ("study_" + std::string("platform_path-cross_track-max_abs_after_first_second") +
                 "_vs_vehicle-load.svg"));
  EXPECT_NE(strip.find("x: vehicle.load: platform and load at the tip [kg]"), std::string::npos)
      << strip.substr(0, 400);
  EXPECT_NE(strip.find("curve: expected bound"), std::string::npos) << strip.substr(0, 400);
  const std::string map = read_text(s / "figures" /
                                    "heatmap_platform_path-cross_track-max_abs_after_first_second_"
                                    "controller-c1_controller-c2_max.svg");
  EXPECT_NE(map.find("<title>platform path cross-track, max |·| after the first second: worst "
                     "(largest) over vehicle.load</title>"),
            std::string::npos)
      << map.substr(0, 400);
  // A metric path with a typo gets the path it probably meant.
  std::ofstream(tmp.path / "typo.toml")
      << "\"platform_path.cross_track.max_abs_after_first_secnd\" = { all_below = 1 }\n";
  EXPECT_EQ(finish(start(tmp.path, {"check", "s", "--expect", "typo.toml"})), 2);
  EXPECT_NE(read_text(tmp.path / ".err").find("(did you mean '" + metric + "'?)"),
            std::string::npos)
      << read_text(tmp.path / ".err");
}

// The report prints numbers as "%.4g" (server/outputs/report.h, format_metric).
std::string four_digits(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

// A study of clamped-free booms (two loads, a short platform path under joints-only PD, the booms
// starting straight: the platform sags, swings and moves) and one of the paper's pinned-pinned
// booms. The report's sway section gives each clamped-free variant's peak and RMS sway, its peak
// tip deflection and boom 2's first cantilever frequency as that variant's metrics.json and
// manifest.json have them (the heavier load: a lower frequency, a larger sag); of pinned-pinned
// booms it says that the sway does not apply and why, and gives no number.
TEST(StudyCli, TheReportShowsEachClampedFreeVariantsSwayAndNoneForPinnedPinnedBooms) {
  boomsim::testing::TempFolder tmp;
  std::ofstream(tmp.path / "sway.toml")
      << "name = \"sway\"\n[job.vehicle]\nmodel = \"full\"\nmodes = \"clamped-free\"\n"
         "EI1 = 2.0e7\nEI2 = 5.0e6\ndamping = 0.02\n[job.initial]\nplatform = [4.0, 10.0]\n"
         "[job.reference]\nkind = \"platform-path\"\nwaypoints = [[4.0, 10.0], [4.3, 10.15]]\n"
         "start_time = 0.2\n[job.controller]\nkind = \"pd\"\n[job.simulation]\nduration = 2.5\n"
         "[[grid]]\nkey = \"vehicle.load\"\nvalues = [100, 300]\n";
  ASSERT_EQ(finish(start(tmp.path, {"study", "run", "sway.toml", "--out", "s"})), 0)
      << read_text(tmp.path / ".err");
  const std::string report = read_text(tmp.path / "s" / "report.html");
  const std::size_t section = report.find("<h2>Platform sway and frequencies</h2>");
  ASSERT_NE(section, std::string::npos) << report.substr(0, 3000);
  double f2[2] = {0, 0}, tip2[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    const fs::path run = tmp.path / "s" / "runs" / std::to_string(i);
    const json sway = json::parse(read_text(run / "metrics.json"))["platform_sway"];
    const json boom2 =
        json::parse(read_text(run / "manifest.json"))["frequencies"]["cantilever"]["boom2"];
    ASSERT_TRUE(sway["applies"].get<bool>());
    f2[i] = boom2["f1_hz"].get<double>();
    tip2[i] = sway["peak_tip_deflection"]["boom2"].get<double>();
    const std::string head =
        "<tr><td><a href=\"runs/" + std::to_string(i) + "/\">" + std::to_string(i) + "</a></td>";
    const std::size_t row = report.find(head, section);
    ASSERT_NE(row, std::string::npos) << report.substr(section, 3000);
    const std::string cells = report.substr(row, report.find("</tr>", row) - row);
    for (const double v : {sway["peak"].get<double>(), sway["rms"].get<double>(), tip2[i], f2[i]})
      EXPECT_NE(cells.find("<td class=num>" + four_digits(v) + "</td>"), std::string::npos)
          << v << ": " << cells;
    EXPECT_EQ(cells.find("does not apply"), std::string::npos) << cells;
  }
  EXPECT_GT(f2[0], f2[1]) << "the heavier load lowers boom 2's frequency";
  EXPECT_LT(tip2[0], tip2[1]) << "and sags it further";

  std::ofstream(tmp.path / "pinned.toml")
      << "name = \"pinned\"\n[job.simulation]\nduration = 0.5\n"
         "[[grid]]\nkey = \"controller.c1\"\nvalues = [10, 20]\n";
  ASSERT_EQ(finish(start(tmp.path, {"study", "run", "pinned.toml", "--out", "p"})), 0)
      << read_text(tmp.path / ".err");
  const std::string pinned = read_text(tmp.path / "p" / "report.html");
  const std::size_t at = pinned.find("<h2>Platform sway and frequencies</h2>");
  ASSERT_NE(at, std::string::npos);
  const std::string text = pinned.substr(at, pinned.find("<h2>", at + 4) - at);
  EXPECT_NE(text.find("The platform's sway does not apply to these variants: pinned-pinned "
                      "modes vanish at both ends of each boom"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("<td class=num>"), std::string::npos) << text;
}

}  // namespace
