// A real one-node Slurm on localhost for tests and benchmarks (root only): munged (unless one
// already answers), slurmctld and slurmd, each started here in its own session with its pid
// kept, configured in a fresh folder (ports 16817/16818, no accounting, no cgroups) that
// $SLURM_CONF names for every client. The destructor stops exactly the daemons it started (TERM,
// then KILL after 5 s) and removes the folder. `skip` says why there can be no cluster here (not
// root, Slurm not installed), for GTEST_SKIP; `error` why one that could did not start (a test
// failure, with the daemons' logs).
#pragma once

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "server/study/slurm.h"

namespace boomsim::testing {

class LocalSlurm {
 public:
  std::string skip;   // no cluster can run here
  std::string error;  // it could, and did not start
  bool up() const { return skip.empty() && error.empty(); }
  std::filesystem::path root;

  // `max_array_size`: the cluster's MaxArraySize (array indices 0 to it - 1).
  explicit LocalSlurm(long max_array_size = 1001) {
    namespace fs = std::filesystem;
    if (geteuid() != 0) {
      skip = "needs root (it starts munged, slurmctld and slurmd)";
      return;
    }
    for (const char* b : {"/usr/sbin/slurmctld", "/usr/sbin/slurmd", "/usr/sbin/munged",
                          "/usr/bin/sbatch", "/usr/bin/squeue"}) {
      if (!fs::exists(b)) {
        skip = std::string(b) +
               " is not installed (apt-get install slurmctld slurmd "
               "slurm-client munge)";
        return;
      }
    }
    // getpwnam's result is overwritten by the next call: copied.
    const passwd* found = getpwnam("slurm");
    if (!found) {
      skip = "no slurm user";
      return;
    }
    const passwd slurm = *found;
    found = getpwnam("munge");
    if (!found) {
      skip = "no munge user";
      return;
    }
    const passwd munge = *found;
    std::string tmpl = (fs::temp_directory_path() / "boomsim-slurm-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) {
      error = "cannot make a folder";
      return;
    }
    root = tmpl;
    chmod(root.c_str(), 0755);  // slurmctld runs as slurm and must reach its state folder
    fs::create_directories(root / "state");
    fs::create_directories(root / "spool");
    chown((root / "state").c_str(), slurm.pw_uid, slurm.pw_gid);
    // slurmctld refuses a state folder others may write (whatever the umask made it).
    chmod((root / "state").c_str(), 0755);
    chmod((root / "spool").c_str(), 0755);
    if (!munge_answers()) {
      if (!start_munged(munge)) return;
    }
    const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    const std::string r = root.string();
    std::ofstream(root / "slurm.conf")
        << "ClusterName=boomsimtest\nSlurmctldHost=localhost\nSlurmUser=slurm\n"
           "AuthType=auth/munge\nSlurmctldPort=16817\nSlurmdPort=16818\n"
           "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
           "SelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n"
           "AccountingStorageType=accounting_storage/none\n"
           "JobAcctGatherType=jobacct_gather/none\nSchedulerParameters=batch_sched_delay=0\n"
           "ReturnToService=2\nMpiDefault=none\n"
        << "MaxArraySize=" << max_array_size << "\nStateSaveLocation=" << r
        << "/state\nSlurmdSpoolDir=" << r << "/spool\n"
        << "SlurmctldPidFile=" << r << "/state/slurmctld.pid\nSlurmdPidFile=" << r
        << "/spool/slurmd.pid\nSlurmctldLogFile=" << r
        << "/state/slurmctld.log\nSlurmdLogFile=" << r << "/spool/slurmd.log\n"
        << "NodeName=localhost CPUs=" << cpus << " RealMemory=1000 State=UNKNOWN\n"
        << "PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP\n";
    setenv("SLURM_CONF", (root / "slurm.conf").c_str(), 1);
    const std::string conf = (root / "slurm.conf").string();
    if (!start({"/usr/sbin/slurmctld", "-D", "-i", "-f", conf}, "slurmctld")) return;
    if (!start({"/usr/sbin/slurmd", "-D", "-N", "localhost", "-f", conf}, "slurmd")) return;
    // Up when the node is idle (about a second).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(40);
    while (std::chrono::steady_clock::now() < deadline) {
      for (pid_t p : pids_)
        if (waitpid(p, nullptr, WNOHANG) == p) {
          error = "a Slurm daemon exited at start: " + logs();
          return;
        }
      const auto s = server::run_command({"sinfo", "-h", "-N", "-o", "%t"}, 15);
      if (s.out.find("idle") != std::string::npos) {
        up_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    error = "the node did not become idle within 40 s: " + logs();
  }

  // The daemons' logs, for a message.
  std::string logs() const {
    std::string out;
    for (const char* f : {"state/slurmctld.log", "spool/slurmd.log"}) {
      std::ifstream in(root / f);
      std::stringstream s;
      s << in.rdbuf();
      out += std::string("\n--- ") + f + "\n" + s.str();
    }
    return out;
  }

  ~LocalSlurm() {
    // Reverse order: slurmd, slurmctld, munged; each by its pid.
    for (auto it = pids_.rbegin(); it != pids_.rend(); ++it) {
      kill(*it, SIGTERM);
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      bool gone = false;
      while (!gone && std::chrono::steady_clock::now() < deadline) {
        gone = waitpid(*it, nullptr, WNOHANG) == *it;
        if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (!gone) {
        kill(*it, SIGKILL);
        waitpid(*it, nullptr, 0);
      }
    }
    unsetenv("SLURM_CONF");
    std::error_code ec;
    if (!root.empty()) std::filesystem::remove_all(root, ec);
  }
  LocalSlurm(const LocalSlurm&) = delete;
  LocalSlurm& operator=(const LocalSlurm&) = delete;

  double up_seconds = 0;  // from the constructor's start to an idle node

  // Waits until squeue lists none of `ids` (or `timeout_s` passes); false on timeout.
  static bool wait_gone(const std::vector<std::string>& ids, double timeout_s) {
    std::string list;
    for (const std::string& id : ids) list += (list.empty() ? "" : ",") + id;
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      const auto r = server::run_command({"squeue", "-h", "-j", list, "-o", "%i"}, 15);
      if ((r.exit_code == 0 && r.out.empty()) || r.err.find("Invalid job id") != std::string::npos)
        return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

 private:
  std::vector<pid_t> pids_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();

  static bool munge_answers() {
    return server::run_command({"sh", "-c", "munge -n | unmunge"}, 10).exit_code == 0;
  }

  bool start(std::vector<std::string> argv, const char* what, const passwd* as = nullptr) {
    const pid_t pid = fork();
    if (pid == 0) {
      setsid();
      const int null = ::open("/dev/null", O_RDWR);
      dup2(null, 0);
      dup2(null, 1);
      dup2(null, 2);
      if (as && (setgroups(0, nullptr) != 0 || setgid(as->pw_gid) != 0 || setuid(as->pw_uid) != 0))
        _exit(126);
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    if (pid < 0) {
      error = std::string("cannot start ") + what;
      return false;
    }
    pids_.push_back(pid);
    return true;
  }

  bool start_munged(const passwd& munge) {
    namespace fs = std::filesystem;
    if (!fs::exists("/etc/munge/munge.key")) {
      server::run_command({"mungekey", "--create"}, 30);
      chown("/etc/munge/munge.key", munge.pw_uid, munge.pw_gid);
      chmod("/etc/munge/munge.key", 0400);
    }
    for (const char* d : {"/run/munge", "/var/lib/munge", "/var/log/munge"}) {
      fs::create_directories(d);
      chown(d, munge.pw_uid, munge.pw_gid);
    }
    chmod("/run/munge", 0755);
    if (!start({"/usr/sbin/munged", "-F"}, "munged", &munge)) return false;
    for (int i = 0; i < 50; ++i) {
      if (munge_answers()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    error = "munged did not answer";
    return false;
  }
};

}  // namespace boomsim::testing
