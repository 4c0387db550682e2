// Runs the real `boomsim`: each warning printed as FILE:LINE:COL: KEY: warning: ... by validate
// and run with exit codes unchanged, --strict making each an error (exit 2, nothing written), the
// manifest and the report listing them, `study validate` with an axis that warns, and a clean
// job (the paper's, embedded) with none.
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

// A job for each warning, and the line it gives.
struct Case {
  std::string name;
  std::string text;
  std::string line;  // the start of the warning's line, after "job.toml:"
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"degrees", "[initial]\ntheta1 = 60\n", "2:10: initial.theta1: warning: 60 rad is beyond"},
      {"range-degrees", "[vehicle]\ntheta1_range = [0, 90]\n",
       "2:20: vehicle.theta1_range[1]: warning: 90 rad"},
      {"period-ms", "[controller]\nsample_period = 1\n",
       "2:17: controller.sample_period: warning: 1 s is 0.05 s or more"},
      {"delay-ms", "[controller]\nsample_period = 0.001\ndelay = 0.1\n",
       "3:9: controller.delay: warning: 0.1 s is 0.05 s or more"},
      {"torque-kNm", "[actuators]\ntorque_limit = [30, 40000]\n",
       "2:17: actuators.torque_limit[0]: warning: joint 1's limit 30 N·m"},
      {"off-path", "[reference]\nkind = \"platform-path\"\nwaypoints = [[4.0, 10.0], [5.0, 9.0]]\n",
       "3:14: reference.waypoints[0]: warning: the initial platform"},
      {"short-run", "[reference]\nkind = \"quintic\"\n[simulation]\nduration = 0.2\n",
       "4:12: simulation.duration: warning: the run ends at 0.2 s, before the move does at 10 s"},
  };
  return c;
}

class WarnCli : public ::testing::Test {
 protected:
  boomsim::testing::TempFolder folder;
  const fs::path& dir = folder.path;

  Result boomsim(std::vector<std::string> args) {
    return boomsim::testing::run_command(BOOMSIM_BINARY, dir, std::move(args));
  }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
  }
};

TEST_F(WarnCli, ValidatePrintsEachWarningAtItsPlaceAndStrictMakesItExitTwo) {
  for (const Case& c : cases()) {
    write("job.toml", c.text);
    const Result plain = boomsim({"validate", "job.toml"});
    EXPECT_EQ(plain.exit_code, 0) << c.name << "\n" << plain.err;
    EXPECT_NE(plain.err.find("job.toml:" + c.line), std::string::npos) << c.name << "\n"
                                                                       << plain.err;
    EXPECT_NE(plain.out.find("valid job"), std::string::npos) << c.name;
    const Result strict = boomsim({"validate", "job.toml", "--strict"});
    EXPECT_EQ(strict.exit_code, 2) << c.name << "\n" << strict.err;
    EXPECT_NE(strict.err.find("job.toml:" + c.line), std::string::npos) << c.name;
    EXPECT_NE(strict.err.find("boomsim: job.toml: invalid job under --strict (1 warning)"),
              std::string::npos)
        << c.name << "\n"
        << strict.err;
    // boomsimd's child prints only the name, unless the warnings are errors.
    const Result named = boomsim({"validate", "job.toml", "--print-name"});
    EXPECT_EQ(named.exit_code, 0) << c.name;
    EXPECT_EQ(named.out + named.err, "paper\n") << c.name;
    EXPECT_EQ(boomsim({"validate", "job.toml", "--print-name", "--strict"}).exit_code, 2);
  }
}

TEST_F(WarnCli, RunStrictRefusesEachWarningAndWritesNothing) {
  for (const Case& c : cases()) {
    write("job.toml", c.text);
    const Result r = boomsim({"run", "job.toml", "--strict", "--out", "out"});
    EXPECT_EQ(r.exit_code, 2) << c.name << "\n" << r.err;
    EXPECT_NE(r.err.find("job.toml:" + c.line), std::string::npos) << c.name << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.name;
    EXPECT_FALSE(fs::exists(dir / "boomsim-out")) << c.name;
  }
}

TEST_F(WarnCli, ARunWithAWarningExitsZeroAndListsItInManifestAndReport) {
  write("job.toml",
        "outputs = [\"csv\", \"report\"]\n[reference]\nkind = \"quintic\"\n[simulation]\nduration "
        "= 0.2\n");
  const Result r = boomsim({"run", "job.toml", "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("job.toml:5:12: simulation.duration: warning: "), std::string::npos)
      << r.err;
  const nlohmann::json m = nlohmann::json::parse(read_text(dir / "out" / "manifest.json"));
  ASSERT_EQ(m["warnings"].size(), 1u) << m["warnings"];
  EXPECT_EQ(m["warnings"][0]["file"], "job.toml");
  EXPECT_EQ(m["warnings"][0]["line"], 5);
  EXPECT_EQ(m["warnings"][0]["column"], 12);
  EXPECT_EQ(m["warnings"][0]["key"], "simulation.duration");
  const std::string html = read_text(dir / "out" / "report.html");
  const std::size_t list = html.find("1 warning: probably a mistake in the job");
  ASSERT_NE(list, std::string::npos);
  EXPECT_LT(list, html.find("<div class=cards>"));  // at the top, above the cards
  EXPECT_NE(html.find("<b>simulation.duration</b>: the run ends at 0.2 s"), std::string::npos);
  // `boomsim report` of the folder shows them too (from the manifest).
  const Result again = boomsim({"report", "out", "--out", "again"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(read_text(dir / "again" / "report.html").find("1 warning: probably"),
            std::string::npos);
}

TEST_F(WarnCli, ThePapersJobGivesNone) {
  write("job.toml", "name = \"paper\"\n");
  const std::string paper = fs::path(BOOMSIM_SOURCE_DIR) / "assets" / "jobs" / "paper.toml";
  for (const std::string& job : {std::string("job.toml"), paper}) {
    const Result r = boomsim({"validate", job, "--strict"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
  }
  write("short.toml", "outputs = [\"csv\"]\n[simulation]\nduration = 0.05\n");
  const Result r = boomsim({"run", "short.toml", "--strict", "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_EQ(nlohmann::json::parse(read_text(dir / "out" / "manifest.json"))["warnings"],
            nlohmann::json::array());
}

TEST_F(WarnCli, StudyValidateWarnsOfAnAxisWhoseEveryValueWarnsAndStrictRefusesIt) {
  write("study.toml",
        "name = \"periods\"\n[[grid]]\nkey = \"controller.sample_period\"\nvalues = [1, 2]\n");
  const Result plain = boomsim({"study", "validate", "study.toml"});
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_NE(plain.err.find("study.toml:4:10: grid[0].values: warning: every one of its 2 values "
                           "of controller.sample_period gives a warning"),
            std::string::npos)
      << plain.err;
  EXPECT_EQ(boomsim({"study", "validate", "study.toml", "--strict"}).exit_code, 2);
  write("fine.toml",
        "name = \"periods\"\n[[grid]]\nkey = \"controller.sample_period\"\n"
        "values = [0.001, 1]\n");
  const Result fine = boomsim({"study", "validate", "fine.toml", "--strict"});
  EXPECT_EQ(fine.exit_code, 0) << fine.err;
  EXPECT_EQ(fine.err, "");
}

}  // namespace
