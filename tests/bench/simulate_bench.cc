// Prints the simulation figures of the integrator issue: the right-hand side's cost; the paper
// job and the joints-only job (its four modes ring undamped: the hard case) with every method
// and with auto; and the work-precision diagram of both jobs (error against a reference of
// rtol 1e-13 versus wall time, rtol 1e-5 to 1e-11), drawn as PNG and SVG.
//   simulate_bench [--quick] [--diagram DIR]   (DIR: where the diagrams go; default docs/)
// --quick: the tables only, no diagram. Peer: tests/bench/scipy_peer.py.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "render/plot.h"
#include "sim/model.h"
#include "sim/simulate.h"

namespace {

using namespace boomsim::sim;
using boomsim::to_string;
using Clock = std::chrono::steady_clock;

struct Figures {
  double median_ms = 0;
  double best_ms = 0;
  SolverStatistics stats;
  MethodUsed method;
  Trajectory trajectory;
  bool ok = false;
  std::string error;
};

Figures time_runs(const Scenario& s, int runs) {
  std::vector<double> ms;
  Figures f;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = Clock::now();
    auto traj = simulate(s);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    if (!traj) {
      f.error = traj.error().message;
      return f;
    }
    if (i + 1 == runs) f.trajectory = std::move(*traj);
  }
  std::sort(ms.begin(), ms.end());
  f.median_ms = ms[ms.size() / 2];
  f.best_ms = ms.front();
  f.stats = f.trajectory.stats;
  f.method = f.trajectory.method;
  f.ok = true;
  return f;
}

std::string method_name(const MethodUsed& m) {
  if (m.method == IntegrationMethod::erk) return std::string("erk ") + to_string(m.erk_table);
  return std::string(to_string(m.method)) + " (order <= " + std::to_string(m.max_order) + ")";
}

void print(const char* name, const Figures& f) {
  if (!f.ok) {
    std::printf("%-44s failed: %s\n", name, f.error.c_str());
    return;
  }
  std::printf("%-44s %-26s median %9.3f ms  best %9.3f ms  steps %7ld  rhs %8ld (+%ld jac)\n", name,
              method_name(f.method).c_str(), f.median_ms, f.best_ms, f.stats.steps,
              f.stats.rhs_evals, f.stats.jacobian_rhs_evals);
}

double rhs_nanoseconds() {
  const Scenario s;
  const BoomModel plant(s.vehicle);
  const Controller controller(s.controller);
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

Scenario with(Scenario s, IntegrationMethod m, ErkTable table = ErkTable::fehlberg_13_7_8,
              int max_order = 0) {
  s.solver.method = m;
  s.solver.erk_table = table;
  s.solver.max_order = max_order;
  return s;
}

// The largest deviation of any coordinate (angles [rad], deflections [m]) over the samples.
double worst_error(const Trajectory& t, const Trajectory& reference) {
  double w = 0;
  for (std::size_t k = 0; k < t.samples.size() && k < reference.samples.size(); ++k) {
    w = std::max(w, (t.samples[k].x1 - reference.samples[k].x1).cwiseAbs().maxCoeff());
  }
  return w;
}

struct Method {
  const char* label;
  IntegrationMethod method;
  ErkTable table;
};
const Method kMethods[] = {
    {"bdf", IntegrationMethod::bdf, ErkTable::fehlberg_13_7_8},
    {"adams", IntegrationMethod::adams, ErkTable::fehlberg_13_7_8},
    {"erk dormand-prince-7-4-5", IntegrationMethod::erk, ErkTable::dormand_prince_7_4_5},
    {"erk verner-8-5-6", IntegrationMethod::erk, ErkTable::verner_8_5_6},
    {"erk fehlberg-13-7-8", IntegrationMethod::erk, ErkTable::fehlberg_13_7_8},
};

bool work_precision(const char* job, const Scenario& base, const std::filesystem::path& dir) {
  Scenario ref_job = with(base, IntegrationMethod::adams);
  ref_job.solver.rtol = 1e-13;
  ref_job.solver.atol = 1e-15;
  ref_job.solver.max_steps = 20'000'000;
  Scenario check_job = with(ref_job, IntegrationMethod::erk);
  const Figures ref = time_runs(ref_job, 1), check = time_runs(check_job, 1);
  if (!ref.ok || !check.ok) {
    std::printf("reference failed: %s%s\n", ref.error.c_str(), check.error.c_str());
    return false;
  }
  std::printf(
      "\nwork-precision, %s: reference adams at rtol 1e-13 (%.0f ms); erk at rtol 1e-13 "
      "differs from it by %.2e\n",
      job, ref.best_ms, worst_error(check.trajectory, ref.trajectory));
  boomsim::render::PlotSpec plot;
  plot.title = std::string("Work-precision, ") + job + " (rtol 10^{-5} to 10^{-11})";
  plot.x = {"wall time [ms]", true};
  plot.y = {"largest error of \\theta_j [rad], q_{ji} [m]", true};
  std::size_t colour = 0;
  for (const Method& m : kMethods) {
    boomsim::render::Curve curve;
    curve.label = m.label;
    curve.color = boomsim::render::palette()[colour++ % boomsim::render::palette().size()];
    curve.marker = 'o';
    for (int e = 5; e <= 11; ++e) {
      Scenario s = with(base, m.method, m.table);
      s.solver.rtol = std::pow(10.0, -e);
      s.solver.atol = s.solver.rtol * 1e-2;
      s.solver.max_steps = 20'000'000;
      Figures first = time_runs(s, 1);
      if (first.ok && first.best_ms < 200) first = time_runs(s, 5);
      if (!first.ok) {
        std::printf("  %-26s rtol 1e-%02d  failed: %s\n", m.label, e, first.error.c_str());
        continue;
      }
      const double err = worst_error(first.trajectory, ref.trajectory);
      std::printf("  %-26s rtol 1e-%02d  %10.3f ms  steps %8ld  error %.2e\n", m.label, e,
                  first.best_ms, first.stats.steps, err);
      curve.x.push_back(first.best_ms);
      curve.y.push_back(std::max(err, 1e-16));
    }
    plot.curves.push_back(curve);
  }
  boomsim::render::Plotter plotter(boomsim::render::Canvas{1600, 1000, 200});
  plotter.draw(plot);
  const std::string stem = std::string("work-precision-") + job;
  auto png = plotter.png();
  auto svg = plotter.svg(plot);
  if (!png || !svg) {
    std::printf("could not draw %s\n", stem.c_str());
    return false;
  }
  std::filesystem::create_directories(dir);
  std::ofstream(dir / (stem + ".png"), std::ios::binary)
      .write(reinterpret_cast<const char*>(png->data()), static_cast<std::streamsize>(png->size()));
  std::ofstream(dir / (stem + ".svg")) << *svg;
  std::printf("  drawn: %s.png, %s.svg\n", (dir / stem).c_str(), (dir / stem).c_str());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::filesystem::path dir = "docs";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else if (!std::strcmp(argv[i], "--diagram") && i + 1 < argc) {
      dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: simulate_bench [--quick] [--diagram DIR]\n");
      return 2;
    }
  }
  std::printf(
      "boomsim simulation benchmark (20 s simulated, rtol 1e-8, atol 1e-10, 2001 samples)\n");
  std::printf("right-hand side (controller + model + 6x6 solve): %.0f ns per evaluation\n\n",
              rhs_nanoseconds());

  const Scenario paper;
  print("paper job, auto", time_runs(paper, 51));
  print("paper job, bdf (the method before auto)",
        time_runs(with(paper, IntegrationMethod::bdf), 51));
  for (const Method& m : kMethods) {
    print((std::string("paper job, ") + m.label).c_str(),
          time_runs(with(paper, m.method, m.table), 21));
  }
  Scenario integration_only;
  integration_only.solver.sample_interval = integration_only.solver.duration;
  print("paper job, auto, integration only", time_runs(integration_only, 51));
  for (ModelVariant v : {ModelVariant::consistent, ModelVariant::full}) {
    Scenario s;
    s.vehicle.model = v;
    s.controller.model = s.vehicle;
    print((std::string("paper job, ") + to_string(v) + " model, auto").c_str(), time_runs(s, 21));
  }

  Scenario joints;
  joints.controller.actuation = Actuation::joints;
  std::printf("\n");
  print("joints-only job, auto", time_runs(joints, 5));
  for (const Method& m : kMethods) {
    print((std::string("joints-only job, ") + m.label).c_str(),
          time_runs(with(joints, m.method, m.table), m.method == IntegrationMethod::erk ? 5 : 3));
  }
  for (int order : {3, 4}) {
    print(("joints-only job, bdf max_order " + std::to_string(order)).c_str(),
          time_runs(with(joints, IntegrationMethod::bdf, ErkTable::fehlberg_13_7_8, order), 1));
  }
  Scenario damped = joints;
  damped.vehicle.damping = {0.05, 0.05};
  damped.controller.model = damped.vehicle;
  print("joints-only job, 5 % modal damping, auto", time_runs(damped, 5));
  print("joints-only job, 5 % modal damping, bdf",
        time_runs(with(damped, IntegrationMethod::bdf), 5));
  print("joints-only job, 5 % modal damping, erk",
        time_runs(with(damped, IntegrationMethod::erk), 5));
  if (quick) return 0;
  const bool drawn = work_precision("paper", paper, dir) && work_precision("joints", joints, dir);
  return drawn ? 0 : 1;
}
