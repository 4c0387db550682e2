// Prints boomsimd's own overhead per job (claim, validate, spawn, reap, publish, status writes)
// for jobs whose worker does almost nothing (null_worker), the drain time of N queued jobs, and
// the daemon's peak memory after the first tenth and at the end (flat memory: the two agree).
//   daemon_bench [N=1000] [WORKERS=2]        target: overhead under 20 ms a job
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "server/spool/spool.h"
#include "tests/bench/daemon_process.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using boomsim::bench::status_kib;

namespace {

double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  std::getline(in, text);
  std::istringstream rest(text.substr(text.rfind(')') + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14 || i == 15) ticks += std::atof(field.c_str());
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 1000;
  const int workers = argc > 2 ? std::atoi(argv[2]) : 2;
  const fs::path root =
      fs::temp_directory_path() / ("boomsim-daemon-bench-" + std::to_string(getpid()));
  fs::remove_all(root);
  boomsim::server::Spool spool(root / "spool");

  // The null worker alone, for reference: fork + exec + wait.
  auto t = Clock::now();
  for (int i = 0; i < 200; ++i) {
    const std::string out = (root / ("ref" + std::to_string(i))).string();
    fs::create_directories(root);
    const pid_t p = fork();
    if (p == 0) {
      execl(NULL_WORKER, NULL_WORKER, "run", "job.toml", "--out", out.c_str(), nullptr);
      _exit(127);
    }
    waitpid(p, nullptr, 0);
  }
  const double worker_alone = since(t) / 200;

  t = Clock::now();
  const std::string job = "name = \"tiny\"\noutputs = [\"csv\"]\n[simulation]\nduration = 0.01\n";
  for (int i = 0; i < n; ++i) {
    if (!spool.submit(job)) return 1;
  }
  const double submit_each = since(t) / n;

  std::ofstream(root / "boomsimd.toml")
      << "workers = " << workers << "\nsettle_time = 0\nrescan_interval = 0.5\nworker = \""
      << NULL_WORKER << "\"\n";
  t = Clock::now();
  const pid_t daemon = boomsim::bench::start_daemon(spool.root(), root / "boomsimd.toml");
  long hwm_tenth = 0;
  int done = 0;
  while (done < n) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    done = 0;
    for (const auto& e : fs::directory_iterator(spool.jobs()))
      done += fs::exists(e.path() / "results");
    if (!hwm_tenth && done >= n / 10) hwm_tenth = status_kib(daemon, "VmHWM:");
    if (since(t) > 600) {
      std::fprintf(stderr, "daemon_bench: only %d of %d jobs done in 600 s\n", done, n);
      break;
    }
  }
  const double drain = since(t);
  const long hwm_end = status_kib(daemon, "VmHWM:");
  const double cpu = cpu_seconds(daemon);
  kill(daemon, SIGTERM);
  waitpid(daemon, nullptr, 0);
  int completed = 0;
  const auto listed = spool.list().value();
  for (const auto& s : listed) completed += s.state == boomsim::server::JobState::completed;

  const double per_job_slot = drain * workers / n;
  std::printf("%d jobs, %d workers: drained in %.2f s (%.0f jobs/s), %d COMPLETED\n", n, workers,
              drain, n / drain, completed);
  std::printf("submit: %.2f ms a job (write, fsync, rename)\n", 1e3 * submit_each);
  std::printf(
      "per job and worker slot: %.2f ms wall, of which the null worker alone takes %.2f ms "
      "(fork, exec, run)\n",
      1e3 * per_job_slot, 1e3 * worker_alone);
  std::printf("daemon overhead: %.2f ms wall a job (target < 20 ms), daemon CPU %.2f ms a job\n",
              1e3 * (per_job_slot - worker_alone), 1e3 * cpu / n);
  std::printf("daemon peak memory: %.1f MiB after %d jobs, %.1f MiB after %d (flat if equal)\n",
              hwm_tenth / 1024.0, n / 10, hwm_end / 1024.0, n);
  fs::remove_all(root);
  return completed == n ? 0 : 1;
}
