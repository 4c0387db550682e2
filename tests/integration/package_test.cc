// The Debian package, made and installed for real: cpack builds it from this very build tree,
// lintian finds no error and no warning but those listed below, dpkg installs it and
// systemd-analyze (where there is one) finds its unit sound, the installed boomsim runs the paper
// job, the installed boomsimd serves the installed spool and config as its unit would, a member of
// the boomsim group submits a job and fetches its video, and dpkg purges it: once while the boomsim
// user still owns a file (user and group stay, as Debian keeps them) and, after a second
// installation, once when it owns none (they go). Root only; skipped where dpkg, lintian or setpriv
// is missing, or where the machine already has boomsim installed, a boomsim user or group, or
// /var/spool/boomsim or /etc/boomsim. TearDown leaves the machine as it was, also when an assertion
// fails midway.
#include <grp.h>
#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/child_process.h"
#include "tests/shared_spool.h"
#include "tests/temp_folder.h"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using boomsim::testing::read_text;

// The member of the boomsim group the test makes (put in it as the README says: adduser USER
// boomsim) and deletes.
const std::string kMember = "boomsim-pkgtest";
const fs::path kSpool = "/var/spool/boomsim", kConfigDir = "/etc/boomsim";
const fs::path kUnit = "/lib/systemd/system/boomsimd.service";
// What deb-systemd-helper writes when it enables the unit, and removes when it purges it.
const fs::path kWants = "/etc/systemd/system/multi-user.target.wants/boomsimd.service";
const fs::path kHelperState = "/var/lib/systemd/deb-systemd-helper-enabled";

// lintian's warnings on the package, each with why it stays (packaging/README.md lists them
// too). Any other warning fails the test, and so does any error.
const std::set<std::string> kAcceptedWarnings = {};  // none: lintian has no warning left

// A short job whose outputs include the video: rendered with the installed module and meshes.
const char* kVideoJob =
    "name = \"packaged\"\noutputs = [\"csv\", \"video\"]\n[simulation]\nduration = 0.3\n"
    "[video]\nwidth = 96\nheight = 64\nfps = 10\nstills = [0.0]\n";

struct Shell {
  int code;
  std::string out, err;
  std::string all() const { return out + err; }
};

bool user_exists(const std::string& name) {
  return getpwnam(name.c_str()) != nullptr;
}
bool group_exists(const std::string& name) {
  return getgrnam(name.c_str()) != nullptr;
}

// The value of the unit's line `key=value` ("" when it has none).
std::string unit_value(const std::string& unit, const std::string& key) {
  std::istringstream in(unit);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  }
  return "";
}

std::vector<std::string> words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> all;
  for (std::string w; in >> w;) all.push_back(w);
  return all;
}

// What an installation leaves on the machine and a purge removes (besides the package's files).
std::vector<fs::path> purged_paths() {
  return {kSpool,
          kConfigDir,
          kUnit,
          kWants,
          kHelperState / "boomsimd.service.dsh-also",
          kHelperState / "multi-user.target.wants" / "boomsimd.service"};
}

// Whether a process runs /usr/bin/boomsimd (the installed one; a build tree's is not).
bool installed_daemon_runs() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    std::error_code unreadable;
    if (fs::read_symlink(e.path() / "exe", unreadable) == "/usr/bin/boomsimd") return true;
  }
  return false;
}

class Package : public ::testing::Test {
 protected:
  boomsim::testing::TempFolder folder;
  fs::path marker_dir;  // holds a file the boomsim user owns while the first purge runs
  pid_t daemon = 0;

  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "installs a package and adds users: root only";
    for (const char* tool : {"/usr/bin/dpkg", "/usr/bin/dpkg-deb", "/usr/bin/dpkg-shlibdeps",
                             "/usr/bin/lintian", "/usr/bin/setpriv", "/usr/sbin/adduser"}) {
      if (access(tool, X_OK) != 0) GTEST_SKIP() << tool << " is missing";
    }
    if (!package_state().empty()) GTEST_SKIP() << "boomsim is known to dpkg on this machine";
    if (user_exists("boomsim") || group_exists("boomsim") || user_exists(kMember) ||
        group_exists(kMember) || fs::exists(kSpool) || fs::exists(kConfigDir) ||
        fs::exists(kWants)) {
      GTEST_SKIP() << "the machine has a boomsim user, group or folder the test would remove";
    }
    // The member reads the job and writes the video below this folder.
    fs::permissions(folder.path, fs::perms::owner_all | fs::perms::group_read |
                                     fs::perms::group_exec | fs::perms::others_read |
                                     fs::perms::others_exec);
  }

  // Whatever failed, the machine as it was: no daemon, no package, no user or folder of ours.
  void TearDown() override {
    if (geteuid() != 0 || IsSkipped()) return;
    stop_daemon(SIGKILL);
    if (user_exists(kMember)) sh("deluser --system --quiet " + kMember);
    if (group_exists(kMember)) sh("delgroup --quiet " + kMember);
    if (!marker_dir.empty()) fs::remove_all(marker_dir);
    if (!package_state().empty() && sh("dpkg --purge boomsim").code != 0) {
      sh("dpkg --purge --force-all boomsim");
    }
    if (user_exists("boomsim")) sh("userdel boomsim");
    if (group_exists("boomsim")) sh("groupdel boomsim");
    for (const fs::path& p : purged_paths()) fs::remove_all(p);
  }

  // `command` by /bin/sh in the test's folder.
  Shell sh(const std::string& command) const {
    const fs::path out = folder.path / "shell.out", err = folder.path / "shell.err";
    const pid_t pid = boomsim::testing::start_child("/bin/sh", {"-c", command},
                                                    {.dir = folder.path, .out = out, .err = err});
    const int code = boomsim::testing::wait_child(pid);
    return {code, read_text(out), read_text(err)};
  }
  // `command` as the member, with its groups, in a bare environment.
  Shell as_member(const std::string& command) const {
    return sh("setpriv --reuid " + kMember + " --regid " + kMember +
              " --init-groups env -i PATH=/usr/bin:/bin HOME=/nonexistent " + command);
  }

  // dpkg's status of boomsim ("" when dpkg knows no such package, or only that it is gone).
  std::string package_state() const {
    const Shell s = sh("dpkg-query -W -f='${db:Status-Status}' boomsim 2>/dev/null");
    return s.code != 0 || s.out == "not-installed" ? "" : s.out;
  }

  fs::path build_package() {
    const fs::path out = folder.path / "package";
    const Shell cpack = sh(std::string(CPACK_COMMAND) +
                           " --config " BOOMSIM_BUILD_DIR "/CPackConfig.cmake -B " + out.string());
    EXPECT_EQ(cpack.code, 0) << cpack.all();
    const fs::path deb = out / (std::string("boomsim_") + BOOMSIM_PACKAGE_VERSION + "_amd64.deb");
    EXPECT_TRUE(fs::exists(deb)) << cpack.all();
    return deb;
  }

  void check_contents(const fs::path& deb) {
    const Shell files = sh("dpkg-deb --contents " + deb.string());
    ASSERT_EQ(files.code, 0) << files.all();
    for (const char* path :
         {"./usr/bin/boomsim", "./usr/bin/boomsimd", "./usr/lib/boomsim/boomsim-render.so",
          "./usr/lib/boomsim/boomsim-png.so", "./usr/lib/boomsim/boomsim-video.so",
          "./usr/share/boomsim/assets/meshes/truck.obj",
          "./usr/share/boomsim/assets/jobs/paper.toml", "./usr/share/man/man1/boomsim.1.gz",
          "./usr/share/man/man8/boomsimd.8.gz", "./usr/share/doc/boomsim/copyright",
          "./usr/share/doc/boomsim/changelog.gz", "./lib/systemd/system/boomsimd.service",
          "./etc/boomsim/boomsimd.toml", "./usr/include/boomsim/controller_plugin.h"}) {
      EXPECT_NE(files.out.find(std::string(path) + "\n"), std::string::npos) << path;
    }
    const Shell conffiles = sh("dpkg-deb --info " + deb.string() + " conffiles");
    EXPECT_EQ(conffiles.out, "/etc/boomsim/boomsimd.toml\n");
    // Depends: the runtime libraries (never a -dev package) and adduser.
    const Shell depends = sh("dpkg-deb --field " + deb.string() + " Depends");
    EXPECT_NE(depends.out.find("adduser"), std::string::npos) << depends.all();
    EXPECT_NE(depends.out.find("libc6"), std::string::npos) << depends.all();
    EXPECT_EQ(depends.out.find("-dev"), std::string::npos) << depends.all();
    EXPECT_EQ(sh("dpkg-deb --field " + deb.string() + " Version").out,
              std::string(BOOMSIM_PACKAGE_VERSION) + "\n");
  }

  // lintian runs as root here (it says it is not recommended: it unpacks what it checks, and
  // this package is our own).
  void check_lintian(const fs::path& deb) {
    const Shell lintian = sh("lintian --tag-display-limit 0 " + deb.string());
    std::istringstream in(lintian.out);
    std::set<std::string> warnings;
    for (std::string line; std::getline(in, line);) {
      EXPECT_NE(line.rfind("E: ", 0), 0u) << line;
      if (line.rfind("W: boomsim: ", 0) == 0) {
        const std::string tag = words(line.substr(12)).at(0);
        EXPECT_TRUE(kAcceptedWarnings.contains(tag)) << line;
        warnings.insert(tag);
      }
    }
    for (const std::string& tag : kAcceptedWarnings) {
      EXPECT_TRUE(warnings.contains(tag)) << tag << " is listed but lintian no longer warns of it";
    }
    EXPECT_EQ(lintian.code, 0) << lintian.all();
  }

  void install(const fs::path& deb) {
    const Shell dpkg = sh("dpkg -i " + deb.string());
    ASSERT_EQ(dpkg.code, 0) << dpkg.all();
    ASSERT_EQ(package_state(), "installed");
    const passwd* user = getpwnam("boomsim");
    const group* grp = getgrnam("boomsim");
    ASSERT_TRUE(user && grp) << "no boomsim user and group";
    EXPECT_LT(user->pw_uid, 1000u) << "not a system user";
    EXPECT_EQ(user->pw_gid, grp->gr_gid);
    struct stat st {};
    ASSERT_EQ(lstat(kSpool.c_str(), &st), 0);
    EXPECT_EQ(st.st_uid, user->pw_uid);
    EXPECT_EQ(st.st_gid, grp->gr_gid);
    EXPECT_EQ(st.st_mode & 07777, 02750u);
    EXPECT_NE(read_text(kConfigDir / "boomsimd.toml").find("\ngroup = \"boomsim\"\n"),
              std::string::npos);
    // systemd (where it is installed) finds nothing wrong with the unit and its binary.
    if (access("/usr/bin/systemd-analyze", X_OK) == 0) {
      const Shell verify = sh("systemd-analyze verify --man=no " + kUnit.string());
      EXPECT_EQ(verify.code, 0) << verify.all();
      EXPECT_EQ(verify.all(), "");
    }
    // Enabled (deb-systemd-helper's link), not started: no process runs the installed boomsimd.
    std::error_code ec;
    EXPECT_EQ(fs::read_symlink(kWants, ec), kUnit) << ec.message();
    EXPECT_FALSE(installed_daemon_runs()) << "the package started boomsimd";
  }

  void run_paper_job() {
    const Shell run = sh("/usr/bin/boomsim run --only csv,figures --out paper");
    ASSERT_EQ(run.code, 0) << run.all();
    for (const char* file : {"trajectory.csv", "fig1_theta2_tracking.png", "fig6_Q2.svg",
                             "metrics.json", "manifest.json"}) {
      EXPECT_TRUE(fs::exists(folder.path / "paper" / file)) << file;
    }
  }

  // boomsimd as the installed unit starts it: its ExecStart as its User and Group (setpriv, as
  // systemd is not PID 1 here), with its UMask, a session of its own and a bare environment.
  void start_daemon_as_the_unit_would() {
    const std::string unit = read_text(kUnit);
    const std::vector<std::string> exec = words(unit_value(unit, "ExecStart"));
    const std::string user = unit_value(unit, "User"), group = unit_value(unit, "Group");
    ASSERT_EQ(exec.size(), 5u) << unit;
    ASSERT_EQ(exec[0], "/usr/bin/boomsimd");
    ASSERT_EQ(exec[2], kSpool.string());
    EXPECT_TRUE(fs::exists(exec[4])) << "the unit's config " << exec[4];
    ASSERT_EQ(user, "boomsim");
    ASSERT_EQ(group, "boomsim");
    const mode_t mask = static_cast<mode_t>(std::stoul(unit_value(unit, "UMask"), nullptr, 8));
    std::vector<std::string> argv = {"setpriv", "--reuid",       user, "--regid",
                                     group,     "--init-groups", "--"};
    argv.insert(argv.end(), exec.begin(), exec.end());
    const fs::path log = folder.path / "boomsimd.log";
    daemon = fork();
    if (daemon == 0) {
      umask(mask);
      setsid();
      if (!std::freopen(log.c_str(), "w", stderr)) _exit(126);
      std::vector<char*> args, env;
      for (std::string& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      std::string path = "PATH=/usr/bin:/bin", home = "HOME=/nonexistent";
      env = {path.data(), home.data(), nullptr};
      execve("/usr/bin/setpriv", args.data(), env.data());
      _exit(127);
    }
    ASSERT_GT(daemon, 0);
    // Ready once the lock file names it.
    for (int i = 0; i < 300; ++i) {
      if (read_text(kSpool / "boomsimd.lock") == std::to_string(daemon) + "\n") break;
      ASSERT_EQ(waitpid(daemon, nullptr, WNOHANG), 0) << "boomsimd exited: " << read_text(log);
      std::this_thread::sleep_for(100ms);
    }
    ASSERT_EQ(read_text(kSpool / "boomsimd.lock"), std::to_string(daemon) + "\n") << read_text(log);
    // It made the shared spool's folders as the README's table says.
    ASSERT_NO_FATAL_FAILURE(
        boomsim::testing::expect_shared_spool_folders(kSpool, getgrnam("boomsim")->gr_gid));
  }

  // SIGTERM (the unit's stop) or `sig`; bounded in time, then SIGKILL. Its exit status.
  int stop_daemon(int sig = SIGTERM) {
    if (daemon <= 0) return -1;
    kill(daemon, sig);
    int status = 0;
    pid_t done = 0;
    for (int i = 0; i < 300 && done == 0; ++i) {
      done = waitpid(daemon, &status, WNOHANG);
      if (done == 0) std::this_thread::sleep_for(100ms);
    }
    if (done == 0) {
      kill(daemon, SIGKILL);
      waitpid(daemon, &status, 0);
      ADD_FAILURE() << "boomsimd did not stop within 30 s of signal " << sig;
    }
    daemon = 0;
    return status;
  }

  // A member of the group submits a job, waits for it and fetches its video.
  void submit_and_fetch() {
    // A system user: a normal one is given subordinate ids, whose removal leaves /etc/subuid-.
    Shell s = sh("adduser --system --quiet --group --no-create-home --home /nonexistent " +
                 kMember + " && adduser --quiet " + kMember + " boomsim");
    ASSERT_EQ(s.code, 0) << s.all();
    const fs::path job = folder.path / "packaged.toml", out = folder.path / "fetched";
    std::ofstream(job) << kVideoJob;
    fs::create_directory(out);
    ASSERT_EQ(chown(out.c_str(), getpwnam(kMember.c_str())->pw_uid, 0), 0);
    s = as_member("/usr/bin/boomsim submit " + job.string() + " --spool " + kSpool.string() +
                  " --parsable");
    ASSERT_EQ(s.code, 0) << s.all();
    EXPECT_EQ(s.err, "") << "no warning: the daemon holds the spool";
    const std::string id = s.out.substr(0, s.out.find('\n'));
    s = as_member("/usr/bin/boomsim wait " + id + " --timeout 120 --spool " + kSpool.string());
    ASSERT_EQ(s.code, 0) << s.all() << read_text(folder.path / "boomsimd.log");
    s = as_member("/usr/bin/boomsim fetch " + id + " video --out " + out.string() + " --spool " +
                  kSpool.string());
    ASSERT_EQ(s.code, 0) << s.all();
    const std::string video = read_text(out / "video.mp4");
    ASSERT_GT(video.size(), 8u);
    EXPECT_EQ(video.substr(4, 4), "ftyp") << "not an MP4";
    const Shell status = sh("/usr/bin/boomsim status " + id + " --json --spool " + kSpool.string());
    EXPECT_NE(status.out.find("\"owner\": " + std::to_string(getpwnam(kMember.c_str())->pw_uid)),
              std::string::npos)
        << status.all();
    s = sh("deluser --system --quiet " + kMember);
    EXPECT_EQ(s.code, 0) << s.all();
    EXPECT_FALSE(user_exists(kMember));
    EXPECT_FALSE(group_exists(kMember));
  }

  // dpkg --purge: no package, spool, config or unit state left; the user and group stay only
  // while the user owns a file.
  void purge(bool user_owns_a_file) {
    const Shell dpkg = sh("dpkg --purge boomsim");
    ASSERT_EQ(dpkg.code, 0) << dpkg.all();
    EXPECT_EQ(package_state(), "");
    for (const fs::path& p : purged_paths()) {
      EXPECT_FALSE(fs::exists(fs::symlink_status(p))) << p;
    }
    EXPECT_EQ(user_exists("boomsim"), user_owns_a_file);
    EXPECT_EQ(group_exists("boomsim"), user_owns_a_file);
  }
};

TEST_F(Package, BuildsChecksInstallsServesAndPurgesCleanly) {
  const fs::path deb = build_package();
  ASSERT_TRUE(fs::exists(deb));
  ASSERT_NO_FATAL_FAILURE(check_contents(deb));
  ASSERT_NO_FATAL_FAILURE(check_lintian(deb));
  ASSERT_NO_FATAL_FAILURE(install(deb));
  ASSERT_NO_FATAL_FAILURE(run_paper_job());
  ASSERT_NO_FATAL_FAILURE(start_daemon_as_the_unit_would());
  ASSERT_NO_FATAL_FAILURE(submit_and_fetch());
  const int status = stop_daemon();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;

  // A file the boomsim user owns outside the spool keeps it (and its group) through the purge.
  std::string dir = "/var/tmp/boomsim-package-test-XXXXXX";
  ASSERT_NE(mkdtemp(dir.data()), nullptr);
  marker_dir = dir;
  std::ofstream(marker_dir / "owned") << "kept\n";
  ASSERT_EQ(chown((marker_dir / "owned").c_str(), getpwnam("boomsim")->pw_uid,
                  getgrnam("boomsim")->gr_gid),
            0);
  ASSERT_NO_FATAL_FAILURE(purge(true));

  // Installed again over the user that stayed, and purged when it owns nothing: it goes.
  ASSERT_NO_FATAL_FAILURE(install(deb));
  fs::remove_all(marker_dir);
  marker_dir.clear();
  ASSERT_NO_FATAL_FAILURE(purge(false));
}

}  // namespace
