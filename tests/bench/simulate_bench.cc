// Prints the simulation figures of the issue: wall time of the paper job and of the joints-only
// job (its modes stay undamped: the hard case), the right-hand side's cost, steps taken.
// "integration only" samples just t = 0 and the end: CVODE's work without the derived columns
// (Q, platform, energy, V2) of the 2001 samples. Peer: tests/bench/scipy_peer.py.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "sim/model.h"
#include "sim/simulate.h"

namespace {

using namespace boomsim::sim;
using Clock = std::chrono::steady_clock;

struct Figures {
  double median_ms;
  double best_ms;
  SolverStatistics stats;
};

Figures time_runs(const Scenario& s, int runs) {
  std::vector<double> ms;
  SolverStatistics stats;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = Clock::now();
    auto traj = simulate(s);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    if (!traj) {
      std::fprintf(stderr, "simulation failed: %s\n", traj.error().message.c_str());
      std::exit(1);
    }
    stats = traj->stats;
  }
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms.front(), stats};
}

void print(const char* name, const Figures& f) {
  std::printf(
      "%-34s median %9.3f ms  best %9.3f ms  steps %7ld  rhs %8ld (+%ld jac)  "
      "err-test fails %ld\n",
      name, f.median_ms, f.best_ms, f.stats.steps, f.stats.rhs_evals, f.stats.jacobian_rhs_evals,
      f.stats.error_test_fails);
}

double rhs_nanoseconds() {
  const Scenario s;
  const BoomModel plant(s.vehicle);
  const BacksteppingController controller(s.controller);
  Vector6 x1 = s.initial.x1, x2 = Vector6::Constant(0.01);
  const int n = 2'000'000;
  double sink = 0;
  const auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) {
    x1[0] += 1e-9;  // keep the compiler from hoisting the work
    const Vector6 Q = controller.forces(x1, x2, evaluate(s.reference, i * 1e-6));
    sink += plant.accelerations(x1, x2, Q)[1];
  }
  const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / n;
  if (sink == 42.0) std::puts("");
  return ns;
}

}  // namespace

int main() {
  std::printf(
      "boomsim simulation benchmark (20 s simulated, rtol 1e-8, atol 1e-10, 2001 samples)\n");
  std::printf("right-hand side (controller + model + 6x6 solve): %.0f ns per evaluation\n",
              rhs_nanoseconds());

  Scenario paper;
  print("paper job (BDF)", time_runs(paper, 51));
  Scenario integration_only;
  integration_only.solver.sample_interval = integration_only.solver.duration;
  print("paper job, integration only (BDF)", time_runs(integration_only, 51));
  for (ModelVariant m : {ModelVariant::consistent, ModelVariant::full}) {
    Scenario s;
    s.vehicle.model = m;
    s.controller.model = s.vehicle;
    print(m == ModelVariant::full ? "paper job, full model (BDF)" : "paper job, consistent (BDF)",
          time_runs(s, 21));
  }
  Scenario joints;
  joints.controller.actuation = Actuation::joints;
  print("joints-only job (BDF)", time_runs(joints, 3));
  joints.solver.method = IntegrationMethod::adams;
  print("joints-only job (Adams)", time_runs(joints, 3));
  return 0;
}
