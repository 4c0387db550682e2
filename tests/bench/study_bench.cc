// Studies: `boomsim study run` of N variants of the paper job (20 s simulated each, metrics only)
// on 2 worker threads: wall time and the process's peak memory, for N = 1000 and 10000; then, as
// root with Slurm installed, the overhead of one array task (submission to its first variant)
// and of the collect job (the last variant's end to the summary) on a one-node localhost Slurm.
//
// usage: study_bench [--quick]   (--quick: 1000 variants once, no 10000, no Slurm)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/child_process.h"
#include "tests/slurm_cluster.h"
#include "tests/temp_folder.h"

namespace {

namespace fs = std::filesystem;

struct Measured {
  double seconds;
  long peak_kib;
  int exit_code;
};

// boomsim ARGS in `dir`, its output discarded; wall time and peak RSS (wait4).
Measured run_boomsim(const fs::path& dir, std::vector<std::string> args) {
  const auto start = std::chrono::steady_clock::now();
  rusage usage{};
  boomsim::testing::ChildOptions options;
  options.dir = dir;
  const int code = boomsim::testing::wait_child(
      boomsim::testing::start_child(BOOMSIM_BINARY, std::move(args), options), &usage);
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
          usage.ru_maxrss, code};
}

void write_study(const fs::path& file, long n) {
  std::ofstream(file) << "name = \"bench\"\noutputs = [\"metrics\"]\n[[grid]]\n"
                         "key = \"controller.c1\"\nrange = { from = 8, to = 12, count = "
                      << n << " }\n";
}

// "2026-12-16T17:00:15.760Z" as seconds since the epoch.
double iso_seconds(const std::string& t) {
  std::tm tm{};
  int ms = 0;
  std::sscanf(t.c_str(), "%d-%d-%dT%d:%d:%d.%dZ", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour,
              &tm.tm_min, &tm.tm_sec, &ms);
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm)) + ms / 1000.0;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void slurm_overhead() {
  boomsim::testing::LocalSlurm cluster;
  if (!cluster.up()) {
    std::printf("Slurm overhead: not measured (%s)\n",
                (cluster.skip + cluster.error).substr(0, 200).c_str());
    return;
  }
  std::printf("one-node Slurm idle after %.2f s\n", cluster.up_seconds);
  boomsim::testing::TempFolder tmp;
  write_study(tmp.path / "s.toml", 4);
  for (int round = 0; round < 3; ++round) {
    const fs::path out = tmp.path / ("s" + std::to_string(round));
    const double submitted = now_seconds();
    const auto sub = boomsim::server::run_command(
        {BOOMSIM_BINARY, "study", "submit", (tmp.path / "s.toml").string(), "--slurm", "--out",
         out.string(), "--tasks", "1", "--allow-local", "--parsable"},
        60);
    const std::size_t semi = sub.out.find(';');
    if (sub.exit_code != 0 || semi == std::string::npos) {
      std::printf("submit failed: %s\n", sub.err.c_str());
      return;
    }
    std::string collect = sub.out.substr(semi + 1);
    collect.pop_back();
    if (!cluster.wait_gone({sub.out.substr(0, semi), collect}, 120)) {
      std::printf("the jobs did not finish within 120 s\n");
      return;
    }
    double first = 1e300, last = 0;
    for (int i = 0; i < 4; ++i) {
      const auto m = nlohmann::json::parse(
          boomsim::testing::read_text(out / "runs" / std::to_string(i) / "manifest.json"));
      first = std::min(first, iso_seconds(m["started"]));
      last = std::max(last, iso_seconds(m["finished"]));
    }
    const auto collected = fs::last_write_time(out / "slurm" / "1" / "collected.json");
    const double collected_at =
        std::chrono::duration<double>(std::chrono::file_clock::to_sys(collected).time_since_epoch())
            .count();
    std::printf(
        "Slurm round %d: submission to the array task's first variant %.2f s; last "
        "variant's end to the collect job's summary %.2f s\n",
        round, first - submitted, collected_at - last);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  boomsim::testing::TempFolder tmp;
  std::printf("boomsim study run, paper job (20 s simulated), metrics only, --jobs 2\n");
  for (long n : quick ? std::vector<long>{1000} : std::vector<long>{1000, 10000}) {
    write_study(tmp.path / "s.toml", n);
    double best = 1e300;
    long peak = 0;
    for (int k = 0; k < (n <= 1000 && !quick ? 3 : 1); ++k) {
      fs::remove_all(tmp.path / "out");
      const Measured m =
          run_boomsim(tmp.path, {"study", "run", "s.toml", "--out", "out", "--jobs", "2"});
      if (m.exit_code != 0) {
        std::printf("study run failed (exit %d)\n", m.exit_code);
        return 1;
      }
      best = std::min(best, m.seconds);
      peak = std::max(peak, m.peak_kib);
    }
    std::printf("%6ld variants: %.2f s wall (best), %.1f ms a variant, peak RSS %.1f MiB\n", n,
                best, 1e3 * best / n, peak / 1024.0);
  }
  if (!quick) slurm_overhead();
  return 0;
}
