// Tests server/daemon/config.cc: every key of a daemon config lands in its own setting and is
// bounded, the defaults that depend on the cores, what a reload keeps of the command line, and
// the config the Debian package installs.
#include "server/daemon/config.h"

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "server/base/number_format.h"
#include "server/job/job_keys.h"

namespace boomsim::server::boomsimd {
namespace {

TEST(DaemonConfig, AnEmptyFileIsTheDefaults) {
  auto config = parse_daemon_config("", "c.toml");
  ASSERT_TRUE(config) << config.error();
  EXPECT_EQ(*config, DaemonConfig{});
}

TEST(DaemonConfig, EveryKeyLandsInItsOwnSetting) {
  auto c = parse_daemon_config(
      "workers = 5\nmax_attempts = 6\nmax_lost = 7\nllvmpipe_threads = 8\nmax_fps = 9\n"
      "max_pixels = 10000\nmax_frames = 11\nmax_steps = 12\nwall_time = 13\ncpu_time = 14\n"
      "memory_mib = 15\noutput_mib = 16\nrescan_interval = 17\nsettle_time = 18\n"
      "grace_period = 19\ncancel_grace = 20\nvalidate_time = 21\nmax_duration = 22\n"
      "requeue_on_signal = false\nshare_results = true\nworker = \"/opt/boomsim\"\n"
      "strict = true\nplugin_dirs = [\"/opt/laws\", \"/srv/laws\"]\n",
      "c.toml");
  ASSERT_TRUE(c) << c.error();
  EXPECT_EQ(c->workers, 5);
  EXPECT_EQ(c->max_attempts, 6);
  EXPECT_EQ(c->max_lost, 7);
  EXPECT_EQ(c->llvmpipe_threads, 8);
  EXPECT_EQ(c->limits.max_fps, 9);
  EXPECT_EQ(c->limits.max_pixels, 10000);
  EXPECT_EQ(c->limits.max_frames, 11);
  EXPECT_EQ(c->limits.max_steps, 12);
  EXPECT_EQ(c->wall_time, 13);
  EXPECT_EQ(c->cpu_time, 14);
  EXPECT_EQ(c->memory_mib, 15);
  EXPECT_EQ(c->output_mib, 16);
  EXPECT_EQ(c->rescan_interval, 17);
  EXPECT_EQ(c->settle_time, 18);
  EXPECT_EQ(c->grace_period, 19);
  EXPECT_EQ(c->cancel_grace, 20);
  EXPECT_EQ(c->validate_time, 21);
  EXPECT_EQ(c->limits.max_duration, 22);
  EXPECT_FALSE(c->requeue_on_signal);
  EXPECT_TRUE(c->access.share_results);
  EXPECT_EQ(c->worker, "/opt/boomsim");
  EXPECT_TRUE(c->strict);
  EXPECT_EQ(c->plugin_dirs, (std::vector<std::filesystem::path>{"/opt/laws", "/srv/laws"}));
  EXPECT_EQ(plugin_dirs_argument(*c), "/opt/laws:/srv/laws");
}

// plugin_dirs: absolute folders; none by default, and then the workers load no plug-in.
TEST(DaemonConfig, PluginDirsAreAbsoluteFoldersAndNoneByDefault) {
  EXPECT_EQ(plugin_dirs_argument(DaemonConfig{}), "");
  auto relative = parse_daemon_config("plugin_dirs = [\"/opt/laws\", \"laws\"]\n", "c.toml");
  ASSERT_FALSE(relative);
  EXPECT_NE(relative.error().find("c.toml:1:29: plugin_dirs[1]: got \"laws\"; accepted: an array "
                                  "of absolute folder paths"),
            std::string::npos)
      << relative.error();
  EXPECT_FALSE(parse_daemon_config("plugin_dirs = \"/opt/laws\"\n", "c.toml"));
}

// The limits on a job's keys end where the keys' own bounds do (server/job/job_keys.h).
TEST(DaemonConfig, TheLimitsOnAJobsKeysEndAtTheKeysOwnBounds) {
  const IntegerBound steps = *job_key("simulation", "max_steps").integers;
  auto over = parse_daemon_config("max_steps = " + std::to_string(steps.hi + 1) + "\n", "c.toml");
  ASSERT_FALSE(over);
  EXPECT_NE(over.error().find("max_steps: got " + std::to_string(steps.hi + 1) +
                              "; accepted: " + steps.describe()),
            std::string::npos)
      << over.error();
  const double longest = job_key("simulation", "duration").bound->hi;
  auto too_long =
      parse_daemon_config("max_duration = " + format_number(2 * longest) + "\n", "c.toml");
  ASSERT_FALSE(too_long);
  EXPECT_NE(too_long.error().find("and <= " + format_number(longest)), std::string::npos)
      << too_long.error();
  auto limits = parse_daemon_config("max_steps = " + std::to_string(steps.hi) +
                                        "\nmax_duration = " + format_number(longest) + "\n",
                                    "c.toml");
  ASSERT_TRUE(limits) << limits.error();
}

// packaging/boomsimd.toml, the Debian package's conffile, names the group boomsim, and its
// commented keys (`#key = value`) uncommented are a valid config of the defaults.
TEST(DaemonConfig, ThePackagedConfigShowsTheDefaults) {
  std::ifstream in(std::string(BOOMSIM_SOURCE_DIR) + "/packaging/boomsimd.toml");
  ASSERT_TRUE(in);
  std::string text;
  bool group = false;
  for (std::string line; std::getline(in, line);) {
    if (line == "group = \"boomsim\"") {
      group = true;  // left out: the group need not exist where the test runs
      continue;
    }
    if (line.size() > 1 && line[0] == '#' && line[1] != ' ') line.erase(0, 1);
    text += line + "\n";
  }
  EXPECT_TRUE(group);
  auto c = parse_daemon_config(text, "boomsimd.toml");
  ASSERT_TRUE(c) << c.error();
  DaemonConfig defaults;
  defaults.worker = "/usr/bin/boomsim";  // what the package installs beside boomsimd
  EXPECT_EQ(*c, defaults);
}

TEST(DaemonConfig, ValuesOutOfTheirBoundsAreRefusedByKey) {
  for (const char* text :
       {"max_attempts = 0", "workers = 257", "max_lost = -1", "rescan_interval = 0.01",
        "validate_time = 0.05", "wall_time = 0", "max_pixels = 4095", "output_mib = 0"}) {
    const std::string line = text;
    auto config = parse_daemon_config(line + "\n", "c.toml");
    ASSERT_FALSE(config) << line;
    const std::string key = line.substr(0, line.find(' '));
    EXPECT_NE(config.error().find("c.toml:1:"), std::string::npos) << config.error();
    EXPECT_NE(config.error().find(key + ": got"), std::string::npos) << config.error();
  }
}

TEST(DaemonConfig, DefaultsGiveAWorkerTwoCoresAndItsVideoOneOfThem) {
  DaemonConfig c = with_defaults(DaemonConfig{}, 8);
  EXPECT_EQ(c.workers, 4);
  EXPECT_EQ(c.llvmpipe_threads, 1);  // 8 / 4 - 1
  c = with_defaults(DaemonConfig{}, 1);
  EXPECT_EQ(c.workers, 1);
  EXPECT_EQ(c.llvmpipe_threads, 1);  // at least one
  DaemonConfig set;
  set.workers = 2;
  c = with_defaults(set, 16);
  EXPECT_EQ(c.workers, 2);
  EXPECT_EQ(c.llvmpipe_threads, 7);
  set.llvmpipe_threads = 3;
  EXPECT_EQ(with_defaults(set, 16).llvmpipe_threads, 3);
}

TEST(DaemonConfig, AReloadKeepsTheWorkerBinaryAndWorkersOfTheCommandLine) {
  DaemonConfig running = with_defaults(DaemonConfig{}, 8);
  running.worker = "/usr/bin/boomsim";
  DaemonConfig file;
  file.workers = 3;
  file.wall_time = 60;
  DaemonConfig reloaded = reloaded_config(file, running, /*workers_option=*/-1, 8);
  EXPECT_EQ(reloaded.worker, "/usr/bin/boomsim");
  EXPECT_EQ(reloaded.workers, 3);
  EXPECT_EQ(reloaded.wall_time, 60);
  EXPECT_EQ(reloaded.llvmpipe_threads, 1);  // the defaults again: 8 / 3 - 1
  reloaded = reloaded_config(file, running, /*workers_option=*/2, 8);
  EXPECT_EQ(reloaded.workers, 2);  // --workers wins over the file
  EXPECT_EQ(reloaded.llvmpipe_threads, 3);
  file.worker = "/opt/boomsim";
  EXPECT_EQ(reloaded_config(file, running, -1, 8).worker, "/opt/boomsim");
}

}  // namespace
}  // namespace boomsim::server::boomsimd
