// The six paper figures (PNG and SVG, 1600x1000 at 200 dpi) as `boomsim run` and `boomsim
// figures` draw them, whole and by part:
//   load     the render module's first load in a fresh process (this program as its own child
//            with --load: dlopen of the module and its libraries' closure, their relocations),
//            then the PNG module's (OpenCV's image codecs)
//   draw     draw_figures through the module: PNG and SVG, PNG only, SVG only
//   png      PNG only at each zlib level: the time (the drawing is the same at every level, so
//            the differences are the encoding's) and the bytes
//   process  `boomsim figures RUN --sets paper --formats png,svg` whole: wall and CPU time, on
//            every core this process may use and on one, and the same six drawn by
//            tests/bench/paper_figures_matplotlib.py (pandas and matplotlib, the peer a user
//            would write, which draws on one core) from the same trajectory.csv, one after
//            another in each round, each twice in a row (cold: right after the other; warm)
// Usage: figures_bench [ROUNDS]   (medians of ROUNDS, default 7)
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "render/module.h"
#include "sim/simulate.h"
#include "tests/child_process.h"
#include "tests/one_core.h"

namespace {

using namespace boomsim;  // NOLINT(google-build-using-namespace): a benchmark's vocabulary
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

const render::RenderModule& module_or_exit() {
  render::add_render_module_folder(BOOMSIM_MODULE_DIR);
  auto module = render::load_render_module("figures_bench");
  if (!module) {
    std::fprintf(stderr, "%s\n", module.error().c_str());
    std::exit(1);
  }
  return **module;
}

// Draws the paper figures `rounds` times: the median time [ms] and the bytes of one drawing.
std::pair<double, std::size_t> draw(const render::RenderModule& module,
                                    const sim::Trajectory& trajectory,
                                    const render::FigureSpec& spec, int rounds) {
  const std::vector<render::FigureRun> runs = {{"paper", &trajectory, 20, 20}};
  std::size_t bytes = 0;
  const render::FigureSink sink =
      [&](const std::string&,
          std::span<const std::uint8_t> data) -> tl::expected<void, std::string> {
    bytes += data.size();
    return {};
  };
  std::vector<double> ms;
  for (int i = 0; i < rounds; ++i) {
    bytes = 0;
    const auto t0 = Clock::now();
    if (!module.draw_figures(runs, spec, sink, {})) std::exit(1);
    ms.push_back(ms_since(t0));
  }
  return {median(ms), bytes};
}

double cpu_ms(const rusage& u) {
  return 1e3 * (static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec));
}

// `boomsim ARGS` to its end: (wall, CPU) [ms]; exits where it fails.
std::pair<double, double> run_boomsim(std::vector<std::string> args) {
  const auto t0 = Clock::now();
  rusage usage{};
  const int code =
      testing::wait_child(testing::start_child(BOOMSIM_BINARY, std::move(args)), &usage);
  if (code != 0) {
    std::fprintf(stderr, "boomsim exited %d\n", code);
    std::exit(1);
  }
  return {ms_since(t0), cpu_ms(usage)};
}

// `boomsim figures` of the paper figures on every core this process may use and on one (its
// drawing and storing threads follow the affinity), and the matplotlib script that draws the same
// six from the same trajectory.csv, one after another in each round, so that a change in the
// machine's speed falls on all alike. Each program runs twice in a row: the first run comes right
// after the other program ("cold": this virtual machine hands freed memory back to its host, and
// the next program to take it pays for that, about 100 ms for boomsim), the second after a run of
// its own ("warm"). Medians, and the medians of each round's ratios, warm to warm and cold to
// cold.
void whole_processes(const fs::path& folder, int rounds) {
  const std::vector<std::string> figures = {"figures",   (folder / "run").string(),
                                            "--out",     (folder / "figures").string(),
                                            "--sets",    "paper",
                                            "--formats", "png,svg",
                                            "--force"};
  const std::string script =
      std::string(BOOMSIM_SOURCE_DIR) + "/tests/bench/paper_figures_matplotlib.py";
  const auto peer = [&]() -> std::optional<std::pair<double, double>> {
    const auto t0 = Clock::now();
    rusage usage{};
    const int code = testing::wait_child(
        testing::start_child("/usr/bin/python3",
                             {script, (folder / "run").string(), (folder / "matplotlib").string()},
                             {{}, "/dev/null", "/dev/null", "MPLBACKEND=Agg"}),
        &usage);
    if (code != 0) {
      std::printf("  (the matplotlib script exited %d: is python3-matplotlib installed?)\n", code);
      return std::nullopt;
    }
    return std::pair{ms_since(t0), cpu_ms(usage)};
  };
  // Rows: boomsim cold, warm, warm on one core; matplotlib cold, warm.
  enum { kCold, kWarm, kOneCore, kPeerCold, kPeerWarm, kRows };
  std::vector<double> wall[kRows], cpu[kRows], wall_ratio[3], cpu_ratio[3];
  for (int i = 0; i < rounds; ++i) {
    const auto cold = run_boomsim(figures);
    const auto warm = run_boomsim(figures);
    const auto one = [&] {
      const testing::OneCore one_core;  // the child inherits it
      return run_boomsim(figures);
    }();
    const auto peer_cold = peer();
    const auto peer_warm = peer_cold ? peer() : std::nullopt;
    if (!peer_warm) return;
    const std::pair<double, double> row[kRows] = {cold, warm, one, *peer_cold, *peer_warm};
    for (int k = 0; k < kRows; ++k) {
      wall[k].push_back(row[k].first);
      cpu[k].push_back(row[k].second);
    }
    // matplotlib over boomsim: warm over warm, warm over warm on one core, cold over cold.
    const std::pair<int, int> ratios[3] = {
        {kPeerWarm, kWarm}, {kPeerWarm, kOneCore}, {kPeerCold, kCold}};
    for (int r = 0; r < 3; ++r) {
      wall_ratio[r].push_back(row[ratios[r].first].first / row[ratios[r].second].first);
      cpu_ratio[r].push_back(row[ratios[r].first].second / row[ratios[r].second].second);
    }
  }
  const char* names[kRows] = {"boomsim figures RUN --sets paper --formats png,svg, cold",
                              "the same, warm", "the same, warm, on one core",
                              "python3 paper_figures_matplotlib.py (one core), cold",
                              "the same, warm"};
  std::printf("  whole processes, one after another in each round (medians):\n");
  for (int k = 0; k < kRows; ++k) {
    std::printf("    %-54s %5.0f ms wall, %5.0f ms CPU\n", names[k], median(wall[k]),
                median(cpu[k]));
  }
  std::printf(
      "  boomsim faster than matplotlib (medians of the rounds' ratios), warm: %.1fx in wall "
      "time, %.1fx in CPU time; warm on one core: %.1fx, %.1fx; cold: %.1fx, %.1fx\n",
      median(wall_ratio[0]), median(cpu_ratio[0]), median(wall_ratio[1]), median(cpu_ratio[1]),
      median(wall_ratio[2]), median(cpu_ratio[2]));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--load") == 0) {
    auto t0 = Clock::now();
    const render::RenderModule& module = module_or_exit();
    std::printf("%.3f\n", ms_since(t0));
    t0 = Clock::now();
    if (auto png = module.load_png_encoder(); !png) {
      std::fprintf(stderr, "%s\n", png.error().c_str());
      return 1;
    }
    std::printf("%.3f\n", ms_since(t0));
    return 0;
  }
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;

  // load: this program again, for a process that has loaded nothing of the module.
  std::vector<double> loads, png_loads;
  const fs::path folder = fs::temp_directory_path() / ("figures_bench." + std::to_string(getpid()));
  fs::create_directories(folder);
  for (int i = 0; i < rounds; ++i) {
    testing::wait_child(
        testing::start_child("/proc/self/exe", {"--load"}, {{}, folder / "load", "/dev/null", {}}));
    std::FILE* f = std::fopen((folder / "load").c_str(), "r");
    double ms = 0, png_ms = 0;
    if (!f || std::fscanf(f, "%lf %lf", &ms, &png_ms) != 2) return 1;
    std::fclose(f);
    loads.push_back(ms);
    png_loads.push_back(png_ms);
  }
  std::printf("the six paper figures, 1600x1000 at 200 dpi, medians of %d:\n", rounds);
  std::printf("  load the render module (fresh process)   %7.1f ms\n", median(loads));
  std::printf("  then the PNG module                      %7.1f ms\n", median(png_loads));

  const render::RenderModule& module = module_or_exit();
  const sim::Trajectory trajectory = *sim::simulate(sim::Scenario{});
  using F = render::FigureFormat;
  for (const auto& [name, formats] : std::vector<std::pair<const char*, std::vector<F>>>{
           {"png + svg", {F::png, F::svg}}, {"png only", {F::png}}, {"svg only", {F::svg}}}) {
    render::FigureSpec spec;
    spec.formats = formats;
    const auto [ms, bytes] = draw(module, trajectory, spec, rounds);
    std::printf("  draw, %-9s (default level %d)        %7.1f ms  %6zu kB\n", name,
                spec.canvas.png_compression, ms, bytes / 1024);
  }
  std::printf("  png only by zlib level:\n");
  for (int level : {0, 1, 2, 3, 6, 9}) {
    render::FigureSpec spec;
    spec.formats = {F::png};
    spec.canvas.png_compression = level;
    const auto [ms, bytes] = draw(module, trajectory, spec, rounds);
    std::printf("    level %d                                %7.1f ms  %6zu kB\n", level, ms,
                bytes / 1024);
  }

  run_boomsim({"run", "--out", (folder / "run").string(), "--only", "csv", "--force"});
  whole_processes(folder, rounds);
  fs::remove_all(folder);
  return 0;
}
