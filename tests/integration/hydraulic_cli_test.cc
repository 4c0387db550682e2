// Runs the real `boomsim` on the hydraulic example (shortened): every output (the CSV with the
// cylinders' columns, the hydraulics figures, the video and its still, the report with a card per
// cylinder); `boomsim figures --sets hydraulics` from the run's folder redraws the same PNGs byte
// for byte from trajectory.csv; a job without cylinders gets the figures saying so and no card.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/child_process.h"
#include "tests/temp_folder.h"

namespace {

namespace fs = std::filesystem;

using Result = boomsim::testing::CommandResult;
using boomsim::testing::read_text;

class HydraulicCli : public ::testing::Test {
 protected:
  boomsim::testing::TempFolder folder;
  const fs::path& dir = folder.path;

  Result boomsim(std::vector<std::string> args) {
    return boomsim::testing::run_command(BOOMSIM_BINARY, dir, std::move(args));
  }
};

// `text` with `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

const char* const kFigures[] = {"hydraulics_pressures", "hydraulics_spools", "hydraulics_speeds",
                                "hydraulics_lengths"};
const char* const kVideo = "[video]\nwidth = 320\nheight = 192\nfps = 10\nstills = [2.0]\n";

// The linear model of the cylinders is not built: linearize says so by the key, before it runs
// anything, and writes nothing.
TEST_F(HydraulicCli, LinearizeRefusesAHydraulicJobByItsKey) {
  fs::copy_file(BOOMSIM_SOURCE_DIR "/assets/jobs/hydraulic.toml", dir / "hyd.toml");
  const Result r = boomsim({"linearize", "hyd.toml", "--out", "lin"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(
      r.err.find("hyd.toml: actuators.kind: \"hydraulic\": the linear model of the cylinders"),
      std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("accepted: \"torque\""), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("failed at"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "lin"));
}

TEST_F(HydraulicCli, TheExampleRunsThroughEveryOutputAndItsFiguresRedrawFromTheCsv) {
  std::string job = read_text(BOOMSIM_SOURCE_DIR "/assets/jobs/hydraulic.toml");
  job = replaced(job, "duration = 30.0", "duration = 2.5");
  job = replaced(job, "wind_start = 20.0", "wind_start = 1.5");
  // The example asks for every output and the hydraulics figures; here small and short.
  ASSERT_NE(job.find("outputs = [\"csv\", \"figures\", \"video\", \"report\"]"), std::string::npos);
  job = replaced(job, "sets = [\"paper\", \"modes\", \"vehicle\", \"sway\", \"hydraulics\"]",
                 "sets = [\"hydraulics\"]\nwidth = 800\nheight = 500");
  std::ofstream(dir / "hyd.toml") << job << kVideo;
  const Result r = boomsim({"run", "hyd.toml", "--out", "run"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path run = dir / "run";
  const std::string csv = read_text(run / "trajectory.csv");
  EXPECT_NE(csv.find(",L1,L2,L1_dot,L2_dot,p1A,p1B,p2A,p2B,u1,u2,F1,F2\n"), std::string::npos);
  for (const char* file : {"video.mp4", "still_2.000.png", "report.html", "metrics.json"})
    EXPECT_GT(fs::file_size(run / file), 1000u) << file;
  const std::string report = read_text(run / "report.html");
  EXPECT_NE(report.find("cylinder 1 (turntable to boom 1): chamber pressure against the relief"),
            std::string::npos);
  EXPECT_NE(report.find("cylinder 2 (boom 1 to boom 2): chamber pressure against the relief"),
            std::string::npos);
  const Result again = boomsim({"figures", "run", "--out", "redrawn", "--sets", "hydraulics"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const char* name : kFigures) {
    EXPECT_NE(report.find(name), std::string::npos) << name << " not in the report";
    const std::string png = std::string(name) + ".png";
    ASSERT_TRUE(fs::exists(run / png)) << png;
    EXPECT_EQ(read_text(run / png), read_text(dir / "redrawn" / png)) << png;
    EXPECT_TRUE(fs::exists(dir / "redrawn" / (std::string(name) + ".svg"))) << name;
  }
}

TEST_F(HydraulicCli, AJobWithoutCylindersSaysSoInTheFiguresAndHasNoCard) {
  std::ofstream(dir / "torque.toml")
      << "[simulation]\nduration = 0.5\n[figures]\nsets = [\"hydraulics\"]\nformats = [\"svg\"]\n"
         "width = 400\nheight = 300\n";
  const Result r = boomsim({"run", "torque.toml", "--out", "t", "--only", "csv,figures,report"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : kFigures) {
    EXPECT_NE(read_text(dir / "t" / (std::string(name) + ".svg")).find("no cylinders in this run"),
              std::string::npos)
        << name;
  }
  EXPECT_EQ(read_text(dir / "t" / "report.html").find("chamber pressure against the relief"),
            std::string::npos);
}

}  // namespace
