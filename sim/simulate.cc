// Integration of the closed loop with the job's method (or the one `auto` picks), sampled through
// the method's dense output so that the samples never influence the steps taken.
#include "sim/simulate.h"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "sim/integrators.h"
#include "sim/method_choice.h"
#include "sim/model.h"

namespace boomsim::sim {
namespace {

Sample make_sample(const ClosedLoop& data, double t, const Vector12& state) {
  const Scenario& s = *data.scenario;
  Sample out;
  out.t = t;
  out.x1 = state.head<6>();
  out.x2 = state.tail<6>();
  const ReferenceSample ref = evaluate(s.reference, t);
  out.r = ref.r;
  out.Q = data.controller.forces(out.x1, out.x2, ref);
  out.platform = platform_position(s.vehicle, out.x1[kTheta1], out.x1[kTheta2]);
  out.platform_ref = platform_position(s.vehicle, ref.r[kTheta1], ref.r[kTheta2]);
  out.energy = data.plant.kinetic_energy(out.x1, out.x2) + data.plant.potential_energy(out.x1);
  out.lyapunov = lyapunov_function(s.controller.c1, out.x1, out.x2, ref);
  return out;
}

}  // namespace

std::size_t sample_count(const SolverSettings& solver) {
  const double intervals = solver.duration / solver.sample_interval;
  auto n = static_cast<std::size_t>(std::floor(intervals + 1e-9));
  const bool ends_on_grid = std::abs(intervals - std::round(intervals)) < 1e-9;
  return n + 1 + (ends_on_grid ? 0 : 1);
}

tl::expected<Trajectory, SimulationError> simulate(const Scenario& scenario,
                                                   const ProgressFn& progress) {
  const auto started = std::chrono::steady_clock::now();
  const SolverSettings& cfg = scenario.solver;
  auto fail = [](std::string message, double t) {
    return tl::unexpected(SimulationError{std::move(message), t});
  };
  if (std::string why = check_parameters(scenario.vehicle); !why.empty()) {
    return fail("vehicle: " + why, 0);
  }
  if (std::string why = check_parameters(scenario.controller.model); !why.empty()) {
    return fail("controller.model: " + why, 0);
  }
  if (!(cfg.duration > 0) || !(cfg.sample_interval > 0) || !(cfg.rtol > 0) || !(cfg.atol > 0)) {
    return fail("solver settings must be positive", 0);
  }

  ClosedLoop loop(scenario);
  const Vector12 y0 = (Vector12() << scenario.initial.x1, scenario.initial.x2).finished();
  const MethodUsed method = resolve_method(scenario, loop);
  // Segments between the reference's breakpoints, each integrated as from a new initial state.
  std::vector<double> stops = breakpoints(scenario.reference, cfg.duration);
  stops.push_back(cfg.duration);
  std::size_t segment = 0;
  auto made = make_integrator(method, cfg, loop, y0, stops.front());
  if (!made) return fail(made.error(), 0);
  Integrator& integrator = **made;

  Trajectory out;
  out.vehicle = scenario.vehicle;
  const std::size_t n = sample_count(cfg);
  out.samples.reserve(n);
  // Room for a million steps up front: untouched pages cost nothing (the kernel maps them on
  // first write), and long undamped runs are spared copying their step record as it grows.
  out.steps.reserve(static_cast<std::size_t>(std::min<long>(cfg.max_steps, 1 << 20)));
  // Where the rate 1/Δ is a whole number, t = k / rate is the correctly rounded k·Δ, so that
  // runs at different rates share their sample times exactly (0.03 rather than
  // 0.030000000000000002).
  const double rate = 1.0 / cfg.sample_interval;
  const bool whole_rate = std::abs(rate - std::round(rate)) < 1e-9 * rate;
  auto sample_time = [&](std::size_t k) {
    if (k + 1 == n) return cfg.duration;
    return whole_rate ? static_cast<double>(k) / std::round(rate)
                      : static_cast<double>(k) * cfg.sample_interval;
  };
  out.method = method;
  out.samples.push_back(make_sample(loop, 0.0, y0));

  Vector12 dense_state;
  std::size_t next = 1;
  int reported_percent = -1;
  double t = 0;
  while (next < n) {
    auto step = integrator.step();
    if (!step) {
      integrator.statistics(out.stats);
      return fail(step.error(), t);
    }
    t = step->t;
    out.steps.push_back({step->t, step->h, step->order});
    if (static_cast<long>(out.steps.size()) >= cfg.max_steps && t < cfg.duration) {
      integrator.statistics(out.stats);
      return fail("more than simulation.max_steps = " + std::to_string(cfg.max_steps) +
                      " internal steps were needed",
                  t);
    }
    while (next < n && sample_time(next) <= t) {
      const double ts = sample_time(next);
      if (auto d = integrator.dense(ts, dense_state); !d) return fail(d.error(), t);
      out.samples.push_back(make_sample(loop, ts, dense_state));
      ++next;
    }
    if (t == stops[segment] && segment + 1 < stops.size()) {
      ++segment;
      ++out.stats.restarts;
      if (auto r = integrator.restart(stops[segment]); !r) return fail(r.error(), t);
    }
    const int percent = static_cast<int>(100 * t / cfg.duration);
    if (progress && percent != reported_percent) {
      reported_percent = percent;
      progress(t / cfg.duration);
    }
  }
  integrator.statistics(out.stats);
  out.stats.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace boomsim::sim
