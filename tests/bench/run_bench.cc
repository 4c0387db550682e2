// Prints the wall and CPU time of the whole `boomsim run` of the paper job (embedded default:
// simulation, csv, six figures in PNG and SVG, the 600-frame 720p video with stills, report,
// manifest) over RUNS runs, and how many times faster the median is than the 33 s that a
// matplotlib animation of the same job (2D lines only) takes on this machine.
//   run_bench [RUNS=5]        target: at least 5x faster than 33 s, i.e. at most 6.6 s
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>
#include "tests/child_process.h"

namespace fs = std::filesystem;

namespace {

constexpr double kMatplotlibSeconds = 33;

struct Timing {
  double wall = 0, cpu = 0;
  long peak_kib = 0;
};

// One `boomsim run --out folder` in a child process, its output discarded.
bool run_once(const fs::path& folder, Timing& timing) {
  fs::remove_all(folder);
  const auto start = std::chrono::steady_clock::now();
  rusage usage{};
  const int code = boomsim::testing::wait_child(
      boomsim::testing::start_child(BOOMSIM_BINARY, {"run", "--out", folder.string()}), &usage);
  if (code < 0) return false;
  timing.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  timing.cpu = usage.ru_utime.tv_sec + usage.ru_utime.tv_usec * 1e-6 + usage.ru_stime.tv_sec +
               usage.ru_stime.tv_usec * 1e-6;
  timing.peak_kib = usage.ru_maxrss;
  return code == 0 && fs::exists(folder / "video.mp4") && fs::exists(folder / "report.html");
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc >= 2 ? std::max(1, std::atoi(argv[1])) : 5;
  const fs::path folder = fs::temp_directory_path() / "boomsim-run-bench";
  std::vector<Timing> timings;
  for (int i = 0; i < runs; ++i) {
    Timing t;
    if (!run_once(folder, t)) {
      std::fprintf(stderr, "run_bench: boomsim run failed (run %d)\n", i + 1);
      return 1;
    }
    std::printf("run %d: %.2f s wall, %.2f s CPU, peak memory %.0f MiB\n", i + 1, t.wall, t.cpu,
                t.peak_kib / 1024.0);
    timings.push_back(t);
  }
  fs::remove_all(folder);
  std::sort(timings.begin(), timings.end(),
            [](const Timing& a, const Timing& b) { return a.wall < b.wall; });
  const Timing& median = timings[timings.size() / 2];
  std::printf(
      "boomsim run (paper job, all outputs), %d runs: median %.2f s wall (best %.2f, worst %.2f), "
      "%.2f s CPU\n",
      runs, median.wall, timings.front().wall, timings.back().wall, median.cpu);
  std::printf("%.1fx faster than the %.0f s matplotlib animation (target >= 5x: <= %.1f s)\n",
              kMatplotlibSeconds / median.wall, kMatplotlibSeconds, kMatplotlibSeconds / 5);
  return 0;
}
