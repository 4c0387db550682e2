// Runs the real `boomsim` with controller plug-ins: a law's error, NaN, timeout or impurity fails
// the run with exit 3 and its message, nothing published; a wrong ABI is exit 2 naming the
// library; a crash kills the run with its signal, saying which plug-in; a good run's resolved job,
// manifest and report name the library, its SHA-256 and parameters, and a changed library is
// refused when the resolved job is run again.
#include <csignal>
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

class PluginCli : public ::testing::Test {
 protected:
  boomsim::testing::TempFolder folder;
  const fs::path& dir = folder.path;

  Result boomsim(std::vector<std::string> args) {
    return boomsim::testing::run_command(BOOMSIM_BINARY, dir, std::move(args));
  }
  // A job using test_law_FAULT.so from the tests' plug-in folder (relative to the job).
  void write_job(const std::string& library, const std::string& more = "") {
    fs::copy_file(library, dir / fs::path(library).filename(),
                  fs::copy_options::overwrite_existing);
    std::ofstream(dir / "job.toml")
        << "name = \"law\"\noutputs = [\"csv\", \"report\"]\n[controller]\nkind = \"plugin\"\n"
        << "library = \"" << fs::path(library).filename().string() << "\"\n"
        << "actuation = \"joints\"\nstep_timeout = 0.2\n"
        << more << "[simulation]\nduration = 0.3\n";
  }
  static std::string test_law(const std::string& fault) {
    return std::string(BOOMSIM_TEST_PLUGINS) + "/test_law_" + fault + ".so";
  }
};

TEST_F(PluginCli, AnErrorNanTimeoutOrImpurityFailsTheRunWithExitThreeAndItsMessage) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"error", "its step returned 7 at t = 0.1"},
      {"nan", "its step wrote Q[1] = nan"},
      {"slow", "longer than controller.step_timeout = 0.2"},
      {"impure", "two steps with the same inputs"},
  };
  for (const auto& [fault, words] : cases) {
    write_job(test_law(fault));
    const Result r = boomsim({"run", "job.toml", "--out", "out"});
    EXPECT_EQ(r.exit_code, 3) << fault << "\n" << r.err;
    EXPECT_NE(r.err.find("controller plug-in " + (dir / ("test_law_" + fault + ".so")).string()),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(words), std::string::npos) << fault << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << fault;
  }
}

TEST_F(PluginCli, AWrongAbiOrAMissingSymbolIsAnInvalidJobNamingTheLibrary) {
  for (const std::string fault : {"abi", "no_destroy"}) {
    write_job(test_law(fault));
    const Result r = boomsim({"validate", "job.toml"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("job.toml:5:11: controller.library: controller plug-in " +
                         (dir / ("test_law_" + fault + ".so")).string()),
              std::string::npos)
        << r.err;
  }
}

TEST_F(PluginCli, ACrashKillsTheRunWithItsSignalAndSaysWhichPlugInCrashed) {
  // A bad pointer, and a stack overflow (the note is printed from a stack of its own).
  for (const std::string fault : {"crash", "overflow"}) {
    write_job(test_law(fault));
    const Result r = boomsim({"run", "job.toml", "--out", "out"});
    EXPECT_EQ(r.exit_code, 128 + SIGSEGV) << fault << "\n" << r.err;
    EXPECT_NE(r.err.find("boomsim: the controller plug-in " +
                         (dir / ("test_law_" + fault + ".so")).string() +
                         " crashed in boomsim_controller_step with SIGSEGV"),
              std::string::npos)
        << fault << "\n"
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
}

TEST_F(PluginCli, TheRunRecordsTheLibraryItsHashAndParametersAndRefusesItChanged) {
  write_job(BOOMSIM_PAPER_PD,
            "[controller.parameters]\nkp1 = 2e7\nkp2 = 1e7\nkd1 = 2e6\nkd2 = 1e6\n");
  const Result r = boomsim({"run", "job.toml", "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path library = dir / "paper_pd.so";
  const std::string resolved = read_text(dir / "out" / "job.resolved.toml");
  EXPECT_NE(resolved.find("library = \"" + library.string() + "\""), std::string::npos) << resolved;
  const auto manifest = nlohmann::json::parse(read_text(dir / "out" / "manifest.json"));
  const std::string sha = manifest["controller_plugin"]["sha256"];
  EXPECT_EQ(sha.size(), 64u);
  EXPECT_EQ(manifest["controller_plugin"]["parameters"]["kp1"], 2e7);
  const std::string report = read_text(dir / "out" / "report.html");
  EXPECT_NE(report.find("The law is the plug-in <b>" + library.string() + "</b> (SHA-256 " + sha),
            std::string::npos);
  EXPECT_NE(report.find("kd1 = 2e+06, kd2 = 1e+06, kp1 = 2e+07, kp2 = 1e+07"), std::string::npos)
      << report.substr(report.find("The law is"), 300);
  // The resolved job runs again from elsewhere; once the library changes it is refused.
  fs::copy_file(dir / "out" / "job.resolved.toml", dir / "again.toml");
  EXPECT_EQ(boomsim({"validate", "again.toml"}).exit_code, 0);
  std::ofstream(library, std::ios::app) << "x";
  const Result changed = boomsim({"run", "again.toml", "--out", "out2"});
  EXPECT_EQ(changed.exit_code, 2) << changed.err;
  EXPECT_NE(changed.err.find("the library changed since"), std::string::npos) << changed.err;
}

}  // namespace

namespace {

TEST_F(PluginCli, AStudyRunsPlugInVariantsInProcessesOfTheirOwnSoACrashFailsOnlyItsVariant) {
  write_job(test_law("crash"));
  std::ofstream(dir / "study.toml")
      << "name = \"crashes\"\nbase = \"job.toml\"\n"
      << "[[grid]]\nkey = \"controller.parameters.crash\"\nvalues = [0, 1, 0]\n";
  const Result r = boomsim({"study", "run", "study.toml", "--out", "study", "--jobs", "2"});
  EXPECT_EQ(r.exit_code, 0) << r.err;  // every variant has a result, a failure included
  for (const char* ok : {"0", "2"}) {
    const fs::path run = dir / "study" / "runs" / ok;
    EXPECT_TRUE(fs::exists(run / "manifest.json"))
        << r.err << (fs::exists(run / "failure.json") ? read_text(run / "failure.json") : "");
  }
  const std::string failure = read_text(dir / "study" / "runs" / "1" / "failure.json");
  // Under AddressSanitizer the SEGV is caught by its own handler, which reports it and then
  // exits or aborts: the variant still fails alone, but not with the signal's name.
  bool sanitized = false;
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
  sanitized = true;
#endif
#endif
  if (sanitized) {
    EXPECT_NE(failure.find("\"status\": \"failed\""), std::string::npos) << failure;
    EXPECT_NE(failure.find("its process"), std::string::npos) << failure;
    return;
  }
  EXPECT_NE(failure.find("its process died of signal 11 (SIGSEGV) while the controller plug-in " +
                         (dir / "test_law_crash.so").string()),
            std::string::npos)
      << failure << r.err;
  EXPECT_NE(failure.find("\"exit_code\": 3"), std::string::npos) << failure;
}

}  // namespace
