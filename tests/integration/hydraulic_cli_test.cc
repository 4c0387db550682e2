// Runs the real `boomsim` on the hydraulic example (shortened): every output (the CSV with the
// cylinders' columns, the hydraulics figures, the video and its still, the report with a card per
// cylinder); `boomsim figures --sets hydraulics` from the run's folder redraws the same PNGs byte
// for byte from trajectory.csv; a job without cylinders gets the figures saying so and no card.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

// linearize: both models with the cylinders' six states after the booms' twelve (the pressures in
// Pa, the spools), the inputs the joint commands the inner force loop is given, the notes saying
// what the plant is and where a spool sits at its centre.
TEST_F(HydraulicCli, LinearizeGivesTheModelsWithTheCylindersStates) {
  std::string job = read_text(BOOMSIM_SOURCE_DIR "/assets/jobs/hydraulic.toml");
  job = replaced(job, "sets = [\"paper\", \"modes\", \"vehicle\", \"sway\", \"hydraulics\"]",
                 "sets = [\"paper\"]\nformats = [\"png\"]\nwidth = 400\nheight = 300");
  std::ofstream(dir / "hyd.toml") << job;
  const Result r = boomsim({"linearize", "hyd.toml", "--out", "lin"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto model = nlohmann::json::parse(read_text(dir / "lin" / "linear.json"));
  for (const char* system : {"plant", "closed_loop"}) {
    const auto& m = model[system];
    EXPECT_EQ(m["A"].size(), 18u) << system;
    EXPECT_EQ(m["poles"].size(), 18u) << system;
    EXPECT_EQ(m["states"][12]["name"], "p1A") << system;
    EXPECT_EQ(m["states"][12]["unit"], "Pa") << system;
    EXPECT_EQ(m["states"][17]["name"], "u2") << system;
  }
  EXPECT_EQ(model["plant"]["inputs"][0]["name"], "U1");
  EXPECT_EQ(model["operating_point"]["state"].size(), 18u);
  const std::string notes = model["notes"].dump();
  EXPECT_NE(notes.find("the plant is the booms with the cylinders, the valves and the inner force"),
            std::string::npos)
      << notes;
  EXPECT_NE(r.out.find("hydraulic linearised at t = 0 s"), std::string::npos) << r.out;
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
  // The manifest lists the loop's lowest lightly damped modes beside each cylinder's ω_h.
  const auto manifest = nlohmann::json::parse(read_text(run / "manifest.json"));
  const auto& frequencies = manifest["frequencies"];
  EXPECT_TRUE(frequencies["hydraulic"]["applies"].get<bool>());
  EXPECT_TRUE(frequencies["loop_modes"]["valid"].get<bool>()) << frequencies["loop_modes"];
  EXPECT_FALSE(frequencies["loop_modes"].contains("why"));
  EXPECT_FALSE(frequencies["loop_modes"]["lowest"].empty());
  const std::string report = read_text(run / "report.html");
  EXPECT_NE(report.find("Beside them, the closed loop's lowest modes (its 18 states"),
            std::string::npos);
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
