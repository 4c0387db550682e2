// What each real-vehicle feature costs against the plain paper job (20 s, bdf chosen by auto):
// sampled control at 1 kHz (the target: under 10x the continuous run), with a delay,
// sensor noise, wind, torque limits and lagged drives. Prints the best of several runs of
// sim::simulate alone (no files; the cases interleaved, so that a noisy machine slows them
// alike), with steps, restarts and each run's largest error in θ and in q against the same case
// integrated by erk at rtol 1e-13 (the accuracy that a cheaper setting would give up).
//   build/release/tests/bench/features_bench [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "sim/simulate.h"

namespace {

using boomsim::sim::Scenario;

struct Case {
  std::string name;
  std::function<void(Scenario&)> set;
};

Scenario paper() {
  Scenario s;
  s.controller.model = s.vehicle;
  return s;
}

// Sampled at 1 kHz with erk's `table` at `rtol` (atol two decades below).
std::function<void(Scenario&)> sampled_erk(boomsim::sim::ErkTable table, double rtol) {
  return [=](Scenario& s) {
    s.controller.timing = boomsim::sim::SampledTiming{1e-3};
    s.solver.method = boomsim::sim::IntegrationMethod::erk;
    s.solver.erk_table = table;
    s.solver.rtol = rtol;
    s.solver.atol = rtol * 1e-2;
  };
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  const std::vector<Case> cases = {
      {"paper job, continuous (baseline)", [](Scenario&) {}},
      {"sampled 1 kHz",
       [](Scenario& s) { s.controller.timing = boomsim::sim::SampledTiming{1e-3}; }},
      {"sampled 1 kHz, erk dormand-prince-7-4-5",
       [](Scenario& s) {
         s.controller.timing = boomsim::sim::SampledTiming{1e-3};
         s.solver.erk_table = boomsim::sim::ErkTable::dormand_prince_7_4_5;
       }},
      // What the order-8 table costs at one step a tick, tolerances six decades looser (its
      // floor), and Dormand-Prince at one step a tick: cheaper, and less accurate than the
      // continuous run in q.
      {"sampled 1 kHz, erk, rtol 1e-2 (one step a tick)",
       sampled_erk(boomsim::sim::ErkTable::fehlberg_13_7_8, 1e-2)},
      {"sampled 1 kHz, dormand-prince, rtol 1e-3",
       sampled_erk(boomsim::sim::ErkTable::dormand_prince_7_4_5, 1e-3)},
      {"sampled 1 kHz + 0.5 ms delay",
       [](Scenario& s) {
         s.controller.timing = boomsim::sim::SampledTiming{1e-3, 5e-4};
       }},
      {"sampled 1 kHz + noise + 20-bit encoder",
       [](Scenario& s) {
         s.controller.timing = boomsim::sim::SampledTiming{1e-3};
         s.sensors.sigma_theta = 2e-5;
         s.sensors.sigma_theta_dot = 2e-4;
         s.sensors.counts_per_rev = 1 << 20;
       }},
      {"wind 12.5 m/s + gusts (continuous)",
       [](Scenario& s) {
         s.disturbance.wind_speed = 12.5;
         s.disturbance.gust_amplitude = 3;
         s.disturbance.gust_period = 4;
         s.disturbance.boom_area_per_length = 0.35;
       }},
      {"torque limits (continuous, joints)",
       [](Scenario& s) {
         s.controller.actuation = boomsim::sim::Actuation::joints;
         s.actuators.torque_limit = {3e5, 1.5e5};
       }},
      {"joints-only, continuous (the limits' baseline)",
       [](Scenario& s) { s.controller.actuation = boomsim::sim::Actuation::joints; }},
      {"sampled 1 kHz, joints-only",
       [](Scenario& s) {
         s.controller.actuation = boomsim::sim::Actuation::joints;
         s.controller.timing = boomsim::sim::SampledTiming{1e-3};
       }},
      {"lagged, slew-limited drives at 1 kHz (joints, c = 10)",
       [](Scenario& s) {
         s.controller.actuation = boomsim::sim::Actuation::joints;
         s.controller.c1 = s.controller.c2 = 10;
         s.controller.timing = boomsim::sim::SampledTiming{1e-3};
         s.actuators.torque_limit = {3e5, 1.5e5};
         s.actuators.rate_limit = {2e6, 1e6};
         s.actuators.bandwidth = {60, 60};
       }},
  };
  std::printf("%-54s %9s %8s %8s %8s %9s %9s  %s\n", "case (20 s simulated)", "best ms", "x paper",
              "steps", "restarts", "err theta", "err q", "method");
  std::vector<double> best(cases.size(), 1e300);
  std::vector<boomsim::sim::Trajectory> last(cases.size());
  std::vector<std::string> failed(cases.size());
  for (int i = 0; i < repeats; ++i) {
    for (std::size_t c = 0; c < cases.size(); ++c) {
      if (!failed[c].empty()) continue;
      Scenario s = paper();
      cases[c].set(s);
      const auto start = std::chrono::steady_clock::now();
      auto t = boomsim::sim::simulate(s);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      if (!t) {
        failed[c] = t.error().message;
        continue;
      }
      best[c] = std::min(best[c], ms);
      if (i == 0) last[c] = std::move(*t);
    }
  }
  for (std::size_t c = 0; c < cases.size(); ++c) {
    if (!failed[c].empty()) {
      std::printf("%-54s failed: %s\n", cases[c].name.c_str(), failed[c].c_str());
      continue;
    }
    Scenario reference = paper();
    cases[c].set(reference);
    reference.solver.method = boomsim::sim::IntegrationMethod::erk;
    reference.solver.erk_table = boomsim::sim::ErkTable::fehlberg_13_7_8;
    reference.solver.rtol = 1e-13;
    reference.solver.atol = 1e-15;
    auto r = boomsim::sim::simulate(reference);
    double theta = -1, q = -1;
    if (r && r->samples.size() == last[c].samples.size()) {
      theta = q = 0;
      for (std::size_t k = 0; k < r->samples.size(); ++k) {
        const auto d = (last[c].samples[k].x1 - r->samples[k].x1).cwiseAbs();
        theta = std::max(theta, d.head<2>().maxCoeff());
        q = std::max(q, d.tail<4>().maxCoeff());
      }
    }
    const boomsim::sim::Trajectory& t = last[c];
    std::printf("%-54s %9.2f %8.1f %8ld %8ld %9.1e %9.1e  %s\n", cases[c].name.c_str(), best[c],
                best[c] / best[0], t.stats.steps, t.stats.restarts, theta, q,
                boomsim::sim::to_string(t.method.method));
  }
  return 0;
}
