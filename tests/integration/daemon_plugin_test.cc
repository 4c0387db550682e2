// Runs a real boomsimd with controller plug-ins: without plugin_dirs a plug-in job is REJECTED
// with the reason; from a listed folder (owned by the daemon's user, not writable by others) it
// runs, and a plug-in that crashes leaves its job FAILED with the signal and the plug-in named;
// a listed folder writable by others is refused.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/spool/spool.h"
#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class DaemonPlugins : public ::testing::Test {
 protected:
  testing::TempFolder folder;
  fs::path spool_dir = folder.path / "spool";
  fs::path laws = folder.path / "laws";
  pid_t daemon = 0;

  void SetUp() override {
    fs::create_directory(laws);
    chmod(laws.c_str(), 0755);
    fs::copy_file(BOOMSIM_PAPER_PD, laws / "paper_pd.so");
    fs::copy_file(std::string(BOOMSIM_TEST_PLUGINS) + "/test_law_crash.so",
                  laws / "test_law_crash.so");
  }
  void TearDown() override {
    if (daemon) {
      kill(daemon, SIGKILL);
      waitpid(daemon, nullptr, 0);
    }
  }

  void run_daemon(const std::string& extra) {
    const fs::path config = folder.path / "boomsimd.toml";
    std::ofstream(config) << "workers = 2\nrescan_interval = 0.2\nsettle_time = 0.3\n"
                          << "memory_mib = 0\n"
                          << extra;
    daemon = fork();
    if (daemon == 0) {
      const int fd = open((folder.path / "boomsimd.log").c_str(), O_WRONLY | O_CREAT, 0600);
      dup2(fd, STDERR_FILENO);
      execl(BOOMSIMD_BINARY, BOOMSIMD_BINARY, "--spool", spool_dir.c_str(), "--config",
            config.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 300 && !fs::exists(spool_dir / "boomsimd.lock"); ++i)
      std::this_thread::sleep_for(10ms);
    std::this_thread::sleep_for(100ms);
  }

  JobStatus run_job(const fs::path& library, const std::string& more = "") {
    auto id = Spool(spool_dir).submit(
        "name = \"law\"\noutputs = [\"csv\"]\n[controller]\nkind = \"plugin\"\n"
        "library = \"" +
        library.string() + "\"\nactuation = \"joints\"\n" + more +
        "[simulation]\nduration = 0.3\n");
    EXPECT_TRUE(id) << id.error();
    if (!id) return {};
    const auto until = std::chrono::steady_clock::now() + 60s;
    while (std::chrono::steady_clock::now() < until) {
      if (auto s = Spool(spool_dir).status(*id); s && is_final(s->state)) return *s;
      std::this_thread::sleep_for(50ms);
    }
    ADD_FAILURE() << *id << " did not finish";
    return {};
  }
};

constexpr const char* kGains =
    "[controller.parameters]\nkp1 = 2e7\nkp2 = 1e7\nkd1 = 2e6\nkd2 = 1e6\n";

TEST_F(DaemonPlugins, WithoutPluginDirsAPlugInJobIsRejectedWithTheReason) {
  run_daemon("");
  const JobStatus s = run_job(laws / "paper_pd.so", kGains);
  EXPECT_EQ(s.state, JobState::rejected) << s.message;
  EXPECT_NE(s.message.find(
                "controller.library: not loaded: " + fs::canonical(laws / "paper_pd.so").string() +
                " is in none of this server's plugin_dirs (none: it loads no plug-ins)"),
            std::string::npos)
      << s.message;
}

TEST_F(DaemonPlugins, FromItsPluginDirsALawRunsAndACrashIsFailedWithTheSignal) {
  run_daemon("plugin_dirs = [\"" + laws.string() + "\"]\n");
  const JobStatus good = run_job(laws / "paper_pd.so", kGains);
  EXPECT_EQ(good.state, JobState::completed) << good.message;
  const JobStatus crashed = run_job(laws / "test_law_crash.so");
  EXPECT_EQ(crashed.state, JobState::failed) << crashed.message;
  ASSERT_TRUE(crashed.signal);
  EXPECT_EQ(*crashed.signal, SIGSEGV);
  EXPECT_EQ(crashed.attempts, 1);  // not requeued: it would crash again
  EXPECT_NE(crashed.message.find("worker crashed with signal 11 (SIGSEGV): boomsim: the "
                                 "controller plug-in " +
                                 (laws / "test_law_crash.so").string() + " crashed"),
            std::string::npos)
      << crashed.message;
}

TEST_F(DaemonPlugins, AListedFolderWritableByOthersIsRefused) {
  chmod(laws.c_str(), 0757);
  run_daemon("plugin_dirs = [\"" + laws.string() + "\"]\n");
  const JobStatus s = run_job(laws / "paper_pd.so", kGains);
  EXPECT_EQ(s.state, JobState::rejected) << s.message;
  EXPECT_NE(s.message.find("is writable by others"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace boomsim::server
