// What each real-vehicle feature costs against the plain paper job (20 s, bdf chosen by auto):
// sampled control at 1 kHz (the target: under 10x the continuous run), with a delay,
// sensor noise, wind, torque limits and lagged drives. Prints the best of several runs of
// sim::simulate alone (no files), with its steps and restarts.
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

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  const std::vector<Case> cases = {
      {"paper job, continuous (baseline)", [](Scenario&) {}},
      {"sampled 1 kHz", [](Scenario& s) { s.controller.sample_period = 1e-3; }},
      {"sampled 1 kHz, erk dormand-prince-7-4-5",
       [](Scenario& s) {
         s.controller.sample_period = 1e-3;
         s.solver.erk_table = boomsim::sim::ErkTable::dormand_prince_7_4_5;
       }},
      {"sampled 1 kHz + 0.5 ms delay",
       [](Scenario& s) {
         s.controller.sample_period = 1e-3;
         s.controller.delay = 5e-4;
       }},
      {"sampled 1 kHz + noise + 20-bit encoder",
       [](Scenario& s) {
         s.controller.sample_period = 1e-3;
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
         s.controller.sample_period = 1e-3;
       }},
      {"lagged, slew-limited drives at 1 kHz (joints, c = 10)",
       [](Scenario& s) {
         s.controller.actuation = boomsim::sim::Actuation::joints;
         s.controller.c1 = s.controller.c2 = 10;
         s.controller.sample_period = 1e-3;
         s.actuators.torque_limit = {3e5, 1.5e5};
         s.actuators.rate_limit = {2e6, 1e6};
         s.actuators.bandwidth = {60, 60};
       }},
  };
  std::printf("%-54s %10s %9s %9s %9s  %s\n", "case (20 s simulated)", "best ms", "x paper",
              "steps", "restarts", "method");
  double baseline = 0;
  for (const Case& c : cases) {
    Scenario s = paper();
    c.set(s);
    double best = 1e300;
    boomsim::sim::Trajectory last;
    for (int i = 0; i < repeats; ++i) {
      const auto start = std::chrono::steady_clock::now();
      auto t = boomsim::sim::simulate(s);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      if (!t) {
        std::printf("%-54s failed: %s\n", c.name.c_str(), t.error().message.c_str());
        break;
      }
      best = std::min(best, ms);
      last = std::move(*t);
    }
    if (best == 1e300) continue;
    if (baseline == 0) baseline = best;
    std::printf("%-54s %10.2f %9.1f %9ld %9ld  %s\n", c.name.c_str(), best, best / baseline,
                last.stats.steps, last.stats.restarts, boomsim::sim::to_string(last.method.method));
  }
  return 0;
}
