// Runs the real `boomsim stability`: the shipped tipping example tips in its worst case (exit 5)
// with stability.json, stability.csv and the figure written, each pose's reactions summing to the
// case's weight (the vertical balance of a vehicle at rest) and the worst pose the CSV's smallest
// margin; a vehicle that holds exits 0; a job without a chassis, a step giving too many poses and
// a link at --out are refused. And `run`'s stability figure set draws the reactions.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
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

class StabilityCli : public ::testing::Test {
 protected:
  boomsim::testing::TempFolder folder;
  const fs::path& dir = folder.path;

  Result boomsim(std::vector<std::string> args) {
    return boomsim::testing::run_command(BOOMSIM_BINARY, dir, std::move(args));
  }
  static std::string job(const char* name) {
    return std::string(BOOMSIM_SOURCE_DIR "/assets/jobs/") + name;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) out.push_back(field);
  return out;
}

TEST_F(StabilityCli, TheTippingExampleTipsInItsWorstCaseAndSaysWhereAndWhen) {
  const Result r = boomsim({"stability", job("tipping.toml"), "--out", "st"});
  ASSERT_EQ(r.exit_code, 5) << r.out << r.err;
  EXPECT_NE(r.out.find("worst: overload+front, margin -"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the vehicle tips in this case (a pad lifts)"), std::string::npos) << r.out;
  for (const char* file :
       {"stability.json", "stability.csv", "stability_margin.png", "stability_margin.svg"})
    EXPECT_GT(fs::file_size(dir / "st" / file), 100u) << file;
  const auto json = nlohmann::json::parse(read_text(dir / "st" / "stability.json"));
  EXPECT_EQ(json["worst"], "overload+front");
  EXPECT_FALSE(json["holds"].get<bool>());
  ASSERT_EQ(json["cases"].size(), 6u);
  EXPECT_EQ(json["poses"], 401);  // 40 s every 0.1 s

  // The job: 1200 kg chassis, 650 + 550 kg booms, 200 kg rated load; g = 9.8.
  std::istringstream csv(read_text(dir / "st" / "stability.csv"));
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> header = split(line);
  ASSERT_EQ(header.size(), 1u + 6 * 5);
  // Its CSVW metadata names every column in order, with its unit.
  const auto meta = nlohmann::json::parse(read_text(dir / "st" / "stability.csv-metadata.json"));
  ASSERT_EQ(meta["tableSchema"]["columns"].size(), header.size());
  for (std::size_t i = 0; i < header.size(); ++i)
    EXPECT_EQ(meta["tableSchema"]["columns"][i]["titles"], header[i]);
  EXPECT_EQ(meta["tableSchema"]["columns"][3]["schema:unitText"], "N");
  EXPECT_EQ(meta["tableSchema"]["columns"][5]["schema:unitText"], "1");
  std::vector<double> smallest(6, INFINITY);
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> row = split(line);
    ASSERT_EQ(row.size(), header.size());
    for (std::size_t k = 0; k < 6; ++k) {
      const double load = json["cases"][k]["load"].get<double>();
      const double weight = (1200 + 650 + 550 + load) * 9.8;
      const double rear = std::stod(row[1 + 5 * k + 2]), front = std::stod(row[1 + 5 * k + 3]);
      EXPECT_NEAR(rear + front, weight, 1e-6 * weight) << header[1 + 5 * k] << " " << row[0];
      EXPECT_NEAR(std::stod(row[1 + 5 * k + 4]), std::min(rear, front) / weight, 1e-6);
      smallest[k] = std::min(smallest[k], std::stod(row[1 + 5 * k + 4]));
    }
    ++rows;
  }
  EXPECT_EQ(rows, 401u);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(header[1 + 5 * k + 4], json["cases"][k]["name"].get<std::string>() + ".margin");
    EXPECT_NEAR(json["cases"][k]["min_margin"].get<double>(), smallest[k], 1e-9);
  }
}

TEST_F(StabilityCli, AVehicleThatHoldsExitsZero) {
  const Result r = boomsim({"stability", job("vehicle-clamped.toml"), "--out", "st"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("the vehicle stays on its outriggers in every case"), std::string::npos);
  const auto json = nlohmann::json::parse(read_text(dir / "st" / "stability.json"));
  EXPECT_TRUE(json["holds"].get<bool>());
  EXPECT_GT(json["cases"][0]["min_margin"].get<double>(), 0.0);
}

TEST_F(StabilityCli, WhatCannotBeEvaluatedIsRefused) {
  const Result none = boomsim({"stability", "--out", "st"});  // the paper's job: no chassis
  EXPECT_EQ(none.exit_code, 2) << none.err;
  EXPECT_NE(none.err.find("vehicle.chassis: the stability cases need the chassis"),
            std::string::npos)
      << none.err;
  EXPECT_FALSE(fs::exists(dir / "st"));

  std::string text = read_text(job("tipping.toml"));
  text.replace(text.find("[envelope]\n"), 11, "[envelope]\nstability_step = 1e-4\n");
  std::ofstream(dir / "fine.toml") << text;
  const Result fine = boomsim({"stability", "fine.toml", "--out", "st"});
  EXPECT_EQ(fine.exit_code, 2) << fine.err;
  EXPECT_NE(fine.err.find("fine.toml: envelope.stability_step: got 1e-04 s: 400001 poses"),
            std::string::npos)
      << fine.err;
  EXPECT_FALSE(fs::exists(dir / "st"));

  fs::create_directory(dir / "elsewhere");
  fs::create_directory_symlink(dir / "elsewhere", dir / "st");
  const Result link = boomsim({"stability", job("tipping.toml"), "--out", "st"});
  EXPECT_EQ(link.exit_code, 1) << link.err;
  EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));
  EXPECT_EQ(boomsim({"stability", job("tipping.toml"), "--out", "st", "--force"}).exit_code, 5);
  EXPECT_FALSE(fs::is_symlink(dir / "st"));
  EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));
}

TEST_F(StabilityCli, TheRunsStabilitySetDrawsTheReactions) {
  std::ofstream(dir / "job.toml") << read_text(job("tipping.toml"))
                                  << "[figures]\nsets = [\"stability\"]\nformats = [\"svg\"]\n";
  const Result r = boomsim({"run", "job.toml", "--only", "figures", "--out", "run"});
  ASSERT_EQ(r.exit_code, 5) << r.err;  // it tips
  const std::string svg = read_text(dir / "run" / "stability_reactions.svg");
  EXPECT_NE(svg.find("Support reactions of the outrigger pads"), std::string::npos);
  std::ofstream(dir / "paper.toml") << "[figures]\nsets = [\"stability\"]\nformats = [\"svg\"]\n"
                                    << "[simulation]\nduration = 0.5\n";
  const Result paper = boomsim({"run", "paper.toml", "--only", "figures", "--out", "paper"});
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_NE(read_text(dir / "paper" / "stability_reactions.svg")
                .find("Support reactions: no [vehicle.chassis] in the job"),
            std::string::npos);
}

}  // namespace
