// Prints the time to draw and encode the six paper figures in both formats (PNG and SVG) from
// the paper job's trajectory, the way `boomsim run` does; target under 1 s.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "render/figures.h"
#include "sim/simulate.h"

int main() {
  using namespace boomsim;
  using Clock = std::chrono::steady_clock;
  const sim::Trajectory traj = *sim::simulate(sim::Scenario{});
  const std::vector<render::FigureRun> runs = {{"paper", &traj, 20, 20}};
  std::size_t bytes = 0;
  auto sink = [&](const std::string&,
                  std::span<const std::uint8_t> data) -> tl::expected<void, std::string> {
    bytes += data.size();
    return {};
  };
  for (const auto& [name, formats] :
       std::vector<std::pair<const char*, std::vector<render::FigureFormat>>>{
           {"png + svg", {render::FigureFormat::png, render::FigureFormat::svg}},
           {"png only", {render::FigureFormat::png}},
           {"svg only", {render::FigureFormat::svg}}}) {
    render::FigureSpec spec;
    spec.formats = formats;
    std::vector<double> ms;
    for (int i = 0; i < 5; ++i) {
      bytes = 0;
      const auto t0 = Clock::now();
      if (!render::draw_figures(runs, spec, sink)) return 1;
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    std::printf(
        "six paper figures, 1600x1000 at 200 dpi, %-9s: median %6.0f ms, best %6.0f ms "
        "(%zu kB written)\n",
        name, ms[2], ms[0], bytes / 1024);
  }
  return 0;
}
