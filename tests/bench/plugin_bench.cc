// The cost of a controller plug-in per tick against the built-in law it reimplements: the
// examples' paper PD (a C shared object through include/boomsim/controller_plugin.h) and the
// built-in kind = "pd" with the same gains, called as a sampled controller's tick calls them
// (Controller::forces), and as a continuous law (where one call in 256 is made twice to check
// that the law is pure). Then whole runs of the paper's vehicle with each, sampled at 1 kHz.
// Usage: plugin_bench [CALLS]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sim/controller.h"
#include "sim/simulate.h"

namespace {

using namespace boomsim::sim;  // NOLINT(google-build-using-namespace): a benchmark's vocabulary
using Clock = std::chrono::steady_clock;

ControllerSettings pd_settings(bool plugin, bool sampled) {
  ControllerSettings c;
  c.actuation = Actuation::joints;
  if (sampled) c.timing = SampledTiming{0.001};
  if (!plugin) {
    c.kind = ControllerKind::pd;
    c.kp = {2e7, 1e7};
    c.kd = {2e6, 1e6};
    return c;
  }
  c.kind = ControllerKind::plugin;
  auto opened = open_plugin(BOOMSIM_PAPER_PD);
  if (!opened) {
    std::fprintf(stderr, "%s\n", opened.error().c_str());
    std::exit(1);
  }
  c.plugin.opened = *opened;
  c.plugin.library = BOOMSIM_PAPER_PD;
  c.plugin.parameters = {{"kd1", 2e6}, {"kd2", 1e6}, {"kp1", 2e7}, {"kp2", 1e7}};
  return c;
}

// The median over 5 rounds of the time of one forces() call [ns].
double ns_per_call(const ControllerSettings& settings, long calls) {
  const Controller controller(settings);
  const Scenario s;
  Vector6 x1 = s.initial.x1, x2 = Vector6::Constant(0.01);
  const ReferenceSample ref = evaluate(s.reference, 1.0);
  std::vector<double> rounds;
  double sink = 0;
  for (int round = 0; round < 5; ++round) {
    const auto t0 = Clock::now();
    for (long i = 0; i < calls; ++i) {
      x1[0] += 1e-12;  // keep the compiler from hoisting the work
      sink += controller.forces(x1, x2, ref, 1e-6 * static_cast<double>(i))[0];
    }
    rounds.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() /
                     static_cast<double>(calls));
  }
  if (sink == 42.0) std::puts("");
  std::sort(rounds.begin(), rounds.end());
  return rounds[2];
}

// The best of 3 runs of the paper's vehicle for 10 s with the law sampled at 1 kHz [ms].
double run_ms(const ControllerSettings& settings) {
  Scenario s;
  s.controller = settings;
  s.solver.duration = 10;
  double best = 1e300;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = Clock::now();
    auto run = simulate(s);
    if (!run) {
      std::fprintf(stderr, "run failed: %s\n", run.error().message.c_str());
      std::exit(1);
    }
    best = std::min(best, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const long calls = argc > 1 ? std::atol(argv[1]) : 2'000'000;
  const double builtin = ns_per_call(pd_settings(false, true), calls);
  const double plugin = ns_per_call(pd_settings(true, true), calls);
  const double continuous = ns_per_call(pd_settings(true, false), calls);
  std::printf("per tick, median of 5 x %ld calls:\n", calls);
  std::printf("  built-in pd                 %8.1f ns\n", builtin);
  std::printf("  plug-in paper_pd.so         %8.1f ns  (+%.1f ns)\n", plugin, plugin - builtin);
  std::printf("  plug-in, continuous law     %8.1f ns  (1 call in 256 checked twice)\n",
              continuous);
  const double run_builtin = run_ms(pd_settings(false, true));
  const double run_plugin = run_ms(pd_settings(true, true));
  std::printf("10 s run sampled at 1 kHz (10000 ticks), best of 3:\n");
  std::printf("  built-in pd                 %8.1f ms\n", run_builtin);
  std::printf("  plug-in paper_pd.so         %8.1f ms\n", run_plugin);
  return 0;
}
