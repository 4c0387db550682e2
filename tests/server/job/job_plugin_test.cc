// Tests server/job/job_plugin.cc: a plug-in job's keys (the library relative to the job file,
// made absolute and hashed in the resolved job, which reads back to the same job and is refused
// once the library changed; parameters; create's refusal; a wrong ABI named), plugin_dirs, and
// the run of the examples' paper PD against the built-in PD law it reimplements.
#include "server/job/job_plugin.h"

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "server/job/job.h"
#include "sim/simulate.h"
#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {
namespace fs = std::filesystem;

const fs::path kPaperPd = BOOMSIM_PAPER_PD;

// The gains both laws use, as a built-in [controller] and as the plug-in's parameters.
constexpr const char* kBuiltinPd =
    "[controller]\nkind = \"pd\"\nkp = [2e7, 1e7]\nkd = [2e6, 1e6]\n";
constexpr const char* kPluginPd =
    "[controller]\nkind = \"plugin\"\nlibrary = \"paper_pd.so\"\nactuation = \"joints\"\n"
    "[controller.parameters]\nkp1 = 2e7\nkp2 = 1e7\nkd1 = 2e6\nkd2 = 1e6\n";

JobContext beside_paper_pd() {
  return {kPaperPd.parent_path(), std::nullopt};
}

std::string problems(const tl::expected<Job, JobError>& job) {
  return job ? std::string() : job.error().message();
}

TEST(JobPlugin, TheLibraryIsRelativeToTheJobAndTheResolvedJobRecordsItsPathAndHash) {
  auto job = parse_job(kPluginPd, "job.toml", beside_paper_pd());
  ASSERT_TRUE(job.has_value()) << problems(job);
  const sim::PluginSettings& p = job->scenario.controller.plugin;
  EXPECT_EQ(p.library, kPaperPd.string());
  ASSERT_EQ(p.sha256.size(), 64u);
  EXPECT_EQ((std::vector<std::pair<std::string, double>>{
                {"kd1", 2e6}, {"kd2", 1e6}, {"kp1", 2e7}, {"kp2", 1e7}}),
            p.parameters);
  const std::string resolved = resolved_job_toml(*job);
  EXPECT_NE(resolved.find("library = \"" + kPaperPd.string() + "\""), std::string::npos)
      << resolved;
  EXPECT_NE(resolved.find("sha256 = \"" + p.sha256 + "\""), std::string::npos);
  EXPECT_NE(resolved.find("[controller.parameters]"), std::string::npos);
  // Read back from anywhere, it is the same job.
  auto again = parse_job(resolved, "job.resolved.toml");
  ASSERT_TRUE(again.has_value()) << problems(again);
  EXPECT_EQ(*again, *job);
}

TEST(JobPlugin, AResolvedJobRefusesALibraryThatChangedSince) {
  testing::TempFolder dir;
  fs::copy_file(kPaperPd, dir.path / "paper_pd.so");
  auto job = parse_job(kPluginPd, "job.toml", {dir.path, std::nullopt});
  ASSERT_TRUE(job.has_value()) << problems(job);
  const std::string resolved = resolved_job_toml(*job);
  std::ofstream(dir.path / "paper_pd.so", std::ios::app) << "changed";
  auto changed = parse_job(resolved, "job.resolved.toml");
  ASSERT_FALSE(changed.has_value());
  const std::string p = changed.error().problems.at(0);
  EXPECT_NE(p.find("controller.library: controller plug-in " + (dir.path / "paper_pd.so").string() +
                   ": its SHA-256 is "),
            std::string::npos)
      << p;
  EXPECT_NE(p.find("the library changed since"), std::string::npos) << p;
}

TEST(JobPlugin, AWrongAbiMissingLibraryBadParametersAndCreatesRefusalAreProblemsByKey) {
  const JobContext tests{BOOMSIM_TEST_PLUGINS, std::nullopt};
  auto abi = parse_job("[controller]\nkind = \"plugin\"\nlibrary = \"test_law_abi.so\"\n",
                       "job.toml", tests);
  ASSERT_FALSE(abi.has_value());
  EXPECT_EQ(abi.error().problems.at(0).rfind("job.toml:3:11: controller.library: controller "
                                             "plug-in " +
                                                 std::string(BOOMSIM_TEST_PLUGINS) +
                                                 "/test_law_abi.so: its boomsim_controller_abi() "
                                                 "is 2",
                                             0),
            0u)
      << abi.error().message();
  auto none = parse_job("[controller]\nkind = \"plugin\"\n", "job.toml", tests);
  ASSERT_FALSE(none.has_value());
  EXPECT_NE(none.error().message().find("controller.library: is missing"), std::string::npos);
  auto text = parse_job(std::string(kPluginPd) + "kq = \"x\"\n", "job.toml", beside_paper_pd());
  ASSERT_FALSE(text.has_value());
  EXPECT_NE(text.error().message().find("job.toml:10:6: controller.parameters.kq: got a string; "
                                        "accepted: a finite number"),
            std::string::npos)
      << text.error().message();
  auto refused = parse_job(std::string(kPluginPd) + "kq = 1\n", "job.toml", beside_paper_pd());
  ASSERT_FALSE(refused.has_value());
  EXPECT_NE(refused.error().message().find("controller.parameters: controller plug-in " +
                                           kPaperPd.string() +
                                           ": its create refused: unknown parameter kq"),
            std::string::npos)
      << refused.error().message();
}

TEST(JobPlugin, AServerLoadsOnlyFromItsPluginDirsOwnedAndNotWritableByOthers) {
  testing::TempFolder dir;
  const fs::path lib = dir.path / "paper_pd.so";
  fs::copy_file(kPaperPd, lib);
  chmod(dir.path.c_str(), 0755);
  EXPECT_EQ(plugin_dirs_refusal(lib, {dir.path}), "");
  EXPECT_NE(plugin_dirs_refusal(lib, {}).find("is in none of this server's plugin_dirs (none"),
            std::string::npos);
  EXPECT_NE(plugin_dirs_refusal(lib, {kPaperPd.parent_path()}).find("is in none of"),
            std::string::npos);
  chmod(dir.path.c_str(), 0757);
  EXPECT_EQ(plugin_dirs_refusal(lib, {dir.path}),
            "plugin_dirs: " + fs::canonical(dir.path).string() + " is writable by others");
  chmod(dir.path.c_str(), 0755);
  chmod(lib.c_str(), 0646);
  EXPECT_NE(plugin_dirs_refusal(lib, {dir.path}).find("paper_pd.so is writable by others"),
            std::string::npos);
  // Through the job: the problem is the library's, with the reason.
  auto job = parse_job(kPluginPd, "job.toml", {dir.path, std::vector<fs::path>{}});
  ASSERT_FALSE(job.has_value());
  EXPECT_NE(job.error().message().find("controller.library: not loaded: "), std::string::npos)
      << job.error().message();
}

// The independent reference: the built-in PD law (sim/controller.cc) on the same vehicle and
// gains. Both compute the same expressions in the same order, so the runs agree to rounding:
// the tolerance, 1e-9 rad and 1e-9 m, is far above it and far below any real difference (a gain
// 1 % off moves θ by ~1e-4 rad here).
TEST(JobPlugin, ThePaperPdPlugInRunsAsTheBuiltInPdLaw) {
  const std::string tail = "[simulation]\nduration = 10\n";
  auto builtin = parse_job(std::string(kBuiltinPd) + tail, "builtin.toml");
  auto plugin = parse_job(std::string(kPluginPd) + tail, "plugin.toml", beside_paper_pd());
  ASSERT_TRUE(builtin.has_value()) << problems(builtin);
  ASSERT_TRUE(plugin.has_value()) << problems(plugin);
  auto a = sim::simulate(builtin->scenario);
  auto b = sim::simulate(plugin->scenario);
  ASSERT_TRUE(a.has_value()) << a.error().message;
  ASSERT_TRUE(b.has_value()) << b.error().message;
  ASSERT_EQ(a->samples.size(), b->samples.size());
  double worst_angle = 0, worst_platform = 0, moved = 0;
  for (std::size_t i = 0; i < a->samples.size(); ++i) {
    const sim::Sample &x = a->samples[i], &y = b->samples[i];
    worst_angle = std::max(worst_angle, (x.x1.head<2>() - y.x1.head<2>()).cwiseAbs().maxCoeff());
    worst_platform = std::max(worst_platform, (x.platform - y.platform).norm());
    moved =
        std::max(moved, (x.x1.head<2>() - a->samples.front().x1.head<2>()).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 0.1) << moved;  // the reference moves the booms: the comparison means something
  EXPECT_LT(worst_angle, 1e-9) << worst_angle;
  EXPECT_LT(worst_platform, 1e-9) << worst_platform;
}

}  // namespace
}  // namespace boomsim::server
