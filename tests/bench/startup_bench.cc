// Prints what a boomsim process costs before it does its work: whole-process wall time (median
// of RUNS), peak RSS (from wait4) and shared objects loaded (LD_DEBUG=files) of the commands that
// draw nothing, and boomsimd's resident memory idle and while its workers run.
//   startup_bench [RUNS=9]
//   targets: --version, validate, status, list, wait (finished job), submit --test-only:
//            <= 20 ms, <= 15 MiB, <= 40 objects; run --only csv (paper job): <= 30 ms;
//            boomsimd: <= 20 MiB resident, idle and with workers running
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "server/spool/spool.h"
#include "tests/bench/daemon_process.h"
#include "tests/child_process.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using boomsim::bench::status_kib;

namespace {

struct Command {
  std::string label;
  std::vector<std::string> args;
  double wall_target_ms;
  double rss_target_mib;
  int objects_target;
};

struct Sample {
  double wall_ms = 0;
  double rss_mib = 0;
  bool ok = false;
};

// Runs boomsim with `args` once, its output discarded; `env` is added to the environment.
Sample run_once(const std::vector<std::string>& args, const std::string& env = {}) {
  const auto start = Clock::now();
  rusage usage{};
  boomsim::testing::ChildOptions options;
  options.env = env;
  const int code = boomsim::testing::wait_child(
      boomsim::testing::start_child(BOOMSIM_BINARY, args, options), &usage);
  Sample s;
  if (code < 0) return s;
  s.wall_ms = 1e3 * std::chrono::duration<double>(Clock::now() - start).count();
  s.rss_mib = usage.ru_maxrss / 1024.0;
  s.ok = code == 0;
  return s;
}

// Shared objects the dynamic loader mapped into one run (needed and dlopen'ed alike).
int objects_loaded(const std::vector<std::string>& args, const fs::path& scratch) {
  const fs::path log = scratch / "ld-debug";
  for (const auto& e : fs::directory_iterator(scratch)) {
    if (e.path().filename().string().rfind("ld-debug", 0) == 0) fs::remove(e.path());
  }
  // LD_DEBUG_OUTPUT names a file prefix: the loader appends ".PID".
  const std::string env = "LD_DEBUG=files";
  const std::string out = "LD_DEBUG_OUTPUT=" + log.string();
  putenv(const_cast<char*>(out.c_str()));
  run_once(args, env);
  unsetenv("LD_DEBUG_OUTPUT");
  int count = 0;
  for (const auto& e : fs::directory_iterator(scratch)) {
    if (e.path().filename().string().rfind("ld-debug", 0) != 0) continue;
    std::ifstream in(e.path());
    std::string line;
    while (std::getline(in, line)) count += line.find("generating link map") != std::string::npos;
  }
  return count;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

bool wait_for(const std::function<bool()>& done, double seconds) {
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

const char* verdict(bool met) {
  return met ? "ok" : "MISSED";
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 9;
  const fs::path root =
      fs::temp_directory_path() / ("boomsim-startup-bench-" + std::to_string(getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "scratch");
  const boomsim::server::Spool spool(root / "spool");
  if (auto c = spool.create(); !c) {
    std::fprintf(stderr, "startup_bench: %s\n", c.error().c_str());
    return 1;
  }
  const std::string paper_job = std::string(BOOMSIM_SOURCE_DIR) + "/assets/jobs/paper.toml";
  const std::string csv_job =
      "name = \"startup\"\noutputs = [\"csv\"]\n[simulation]\nduration = 20\n";

  // boomsimd: idle, then while workers run a few CSV-only jobs; one of them is the finished job
  // `wait` is timed on.
  std::ofstream(root / "boomsimd.toml")
      << "workers = 2\nsettle_time = 0\nrescan_interval = 0.2\nworker = \"" << BOOMSIM_BINARY
      << "\"\n";
  const pid_t daemon = boomsim::bench::start_daemon(spool.root(), root / "boomsimd.toml");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double daemon_idle_mib = status_kib(daemon, "VmRSS:") / 1024.0;
  std::vector<std::string> ids;
  for (int i = 0; i < 8; ++i) {
    auto id = spool.submit(csv_job);
    if (!id) {
      std::fprintf(stderr, "startup_bench: submit: %s\n", id.error().c_str());
      kill(daemon, SIGKILL);
      return 1;
    }
    ids.push_back(*id);
  }
  double daemon_busy_mib = 0;
  const bool drained = wait_for(
      [&] {
        daemon_busy_mib = std::max(daemon_busy_mib, status_kib(daemon, "VmRSS:") / 1024.0);
        for (const std::string& id : ids) {
          const auto s = spool.status(id);
          if (!s || !boomsim::server::is_final(s->state)) return false;
        }
        return true;
      },
      120);
  const double daemon_peak_mib = status_kib(daemon, "VmHWM:") / 1024.0;
  kill(daemon, SIGTERM);
  waitpid(daemon, nullptr, 0);
  const auto finished = spool.status(ids.front());
  if (!drained || !finished || finished->state != boomsim::server::JobState::completed) {
    std::fprintf(stderr, "startup_bench: the daemon did not complete its jobs\n");
    return 1;
  }

  const std::string spool_arg = spool.root().string();
  const std::string csv_out = (root / "run-csv").string();
  const std::vector<Command> commands = {
      {"--version", {"--version"}, 20, 15, 40},
      {"validate paper.toml", {"validate", paper_job}, 20, 15, 40},
      {"status (8 jobs)", {"status", "--spool", spool_arg}, 20, 15, 40},
      {"list (8 jobs)", {"list", "--spool", spool_arg}, 20, 15, 40},
      {"wait (finished job)", {"wait", ids.front(), "--spool", spool_arg}, 20, 15, 40},
      {"submit --test-only",
       {"submit", paper_job, "--test-only", "--spool", spool_arg},
       20,
       15,
       40},
      {"run --only csv (paper)", {"run", "--only", "csv", "--out", csv_out}, 30, 0, 0},
  };

  bool all_met = true;
  std::printf("%-24s %10s %10s %10s %8s  %s\n", "command", "wall [ms]", "RSS [MiB]", "objects",
              "runs", "targets");
  for (const Command& c : commands) {
    std::vector<double> wall, rss;
    for (int i = 0; i < runs; ++i) {
      const Sample s = run_once(c.args);
      if (!s.ok) {
        std::fprintf(stderr, "startup_bench: boomsim %s failed\n", c.label.c_str());
        return 1;
      }
      wall.push_back(s.wall_ms);
      rss.push_back(s.rss_mib);
    }
    const int objects = objects_loaded(c.args, root / "scratch");
    const double w = median(wall), r = median(rss);
    std::ostringstream targets;
    bool met = w <= c.wall_target_ms;
    targets << "<= " << c.wall_target_ms << " ms " << verdict(w <= c.wall_target_ms);
    if (c.rss_target_mib > 0) {
      met = met && r <= c.rss_target_mib && objects <= c.objects_target;
      targets << ", <= " << c.rss_target_mib << " MiB " << verdict(r <= c.rss_target_mib)
              << ", <= " << c.objects_target << " objects " << verdict(objects <= c.objects_target);
    }
    all_met = all_met && met;
    std::printf("%-24s %10.1f %10.1f %10d %8d  %s\n", c.label.c_str(), w, r, objects, runs,
                targets.str().c_str());
  }
  const bool daemon_met = daemon_idle_mib <= 20 && daemon_busy_mib <= 20;
  all_met = all_met && daemon_met;
  std::printf(
      "boomsimd resident memory: %.1f MiB idle, %.1f MiB at most while 2 workers ran 8 jobs "
      "(peak %.1f MiB over its life); target <= 20 MiB %s\n",
      daemon_idle_mib, daemon_busy_mib, daemon_peak_mib, verdict(daemon_met));
  std::printf("%s\n", all_met ? "every target met" : "some targets MISSED");
  fs::remove_all(root);
  return 0;
}
