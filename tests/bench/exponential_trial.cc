// The trial behind the README's statement on exponential integrators for sampled control: the
// paper job at 1 kHz stepped one tick at a time by ETDRK4 (Cox and Matthews) with the linear part
// A the closed loop's Jacobian, refreshed every N ticks (its φ-functions by the exponential of an
// augmented 48 x 48 matrix). Prints the time, the cost of one refresh, the right-hand sides, and
// the largest error in θ and q against erk at rtol 1e-13, beside the erk run at the job's
// tolerances. Not a method boomsim offers: the refreshes cost more than erk's whole run, and
// without them the error grows past the continuous run's.
//   build/release/tests/bench/exponential_trial [N ...]   (default 1 10 100)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <unsupported/Eigen/MatrixFunctions>

#include "sim/integrators.h"
#include "sim/simulate.h"

namespace {

using boomsim::sim::Matrix12;
using boomsim::sim::Vector12;
using Matrix48 = Eigen::Matrix<double, 48, 48>;

struct Phi {
  Matrix12 e, phi1, phi2, phi3;  // e^X, φ1(X), φ2(X), φ3(X)
};

// exp([X I 0 0; 0 0 I 0; 0 0 0 I; 0 0 0 0]) holds e^X, φ1, φ2, φ3 in its first block row.
Phi phi_functions(const Matrix12& X) {
  Matrix48 B = Matrix48::Zero();
  B.block<12, 12>(0, 0) = X;
  for (int k = 0; k < 3; ++k) B.block<12, 12>(12 * k, 12 * (k + 1)).setIdentity();
  const Matrix48 E = B.exp();
  return {E.block<12, 12>(0, 0), E.block<12, 12>(0, 12), E.block<12, 12>(0, 24),
          E.block<12, 12>(0, 36)};
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> refresh;
  for (int i = 1; i < argc; ++i) refresh.push_back(std::max(1, std::atoi(argv[i])));
  if (refresh.empty()) refresh = {1, 10, 100};

  boomsim::sim::Scenario s;
  s.controller.model = s.vehicle;
  s.controller.timing = boomsim::sim::SampledTiming{1e-3};
  s.solver.sample_interval = 1e-3;  // a sample at every tick, to compare there
  boomsim::sim::Scenario tight = s;
  tight.solver.method = boomsim::sim::IntegrationMethod::erk;
  tight.solver.rtol = 1e-13;
  tight.solver.atol = 1e-15;
  const auto reference = boomsim::sim::simulate(tight);
  const auto erk_start = std::chrono::steady_clock::now();
  const auto erk = boomsim::sim::simulate(s);
  const double erk_ms = ms_since(erk_start);
  if (!reference || !erk) {
    std::fprintf(stderr, "the erk runs failed\n");
    return 1;
  }
  const double h = s.sampled()->period;
  const long ticks = std::lround(s.solver.duration / h);
  auto errors = [&](const auto& state_at, double& theta, double& q) {
    theta = q = 0;
    for (long k = 1; k <= ticks; ++k) {
      const Vector12 d =
          (state_at(k) -
           (Vector12() << reference->samples[k].x1, reference->samples[k].x2).finished())
              .cwiseAbs();
      theta = std::max(theta, d.head<2>().maxCoeff());
      q = std::max(q, d.segment<4>(2).maxCoeff());
    }
  };
  double erk_theta = 0, erk_q = 0;
  errors([&](long k) { return (Vector12() << erk->samples[k].x1, erk->samples[k].x2).finished(); },
         erk_theta, erk_q);
  std::printf("%-34s %9s %12s %10s %10s %10s\n", "run (paper job, 1 kHz, 20 s)", "ms", "refresh us",
              "rhs", "err theta", "err q");
  std::printf("%-34s %9.1f %12s %10ld %10.1e %10.1e\n", "erk at the job's tolerances", erk_ms, "-",
              erk->stats.rhs_evals, erk_theta, erk_q);

  for (int every : refresh) {
    boomsim::sim::ClosedLoop loop(s);
    Vector12 y;
    y << s.initial.x1, s.initial.x2;
    std::vector<Vector12> states(static_cast<std::size_t>(ticks) + 1);
    states[0] = y;
    Matrix12 A = Matrix12::Zero();
    Phi full, half;
    long rhs = 0;
    double refresh_ms = 0;
    long refreshes = 0;
    const auto start = std::chrono::steady_clock::now();
    for (long k = 0; k < ticks; ++k) {
      const double t = static_cast<double>(k) * h;
      // The controller's tick, as sim::simulate makes it (no delay, no drives, exact sensors).
      const boomsim::sim::ReferenceSample ref = evaluate(s.reference, t);
      const boomsim::sim::Vector6 command = loop.controller.forces(y.head<6>(), y.tail<6>(), ref);
      loop.controller.integrate(h, y.head<6>(), ref);
      loop.apply(t, command);
      if (k == 0) {
        for (int j = 0; j < 2; ++j) loop.drives[j].start(0, command[j], command[j]);
      }
      Vector12 f0;
      loop.rate(t, y.data(), f0.data());
      ++rhs;
      if (k % every == 0) {
        const auto r0 = std::chrono::steady_clock::now();
        const Vector12 w = (1e-8 * y.cwiseAbs().array() + 1e-10).inverse();
        A = loop.jacobian(t, y, f0, w);
        rhs += 12;
        full = phi_functions(h * A);
        half = phi_functions(0.5 * h * A);
        refresh_ms += ms_since(r0);
        ++refreshes;
      }
      auto N = [&](double tt, const Vector12& u) {
        Vector12 fu;
        loop.rate(tt, u.data(), fu.data());
        ++rhs;
        return Vector12(fu - A * u);
      };
      const Vector12 Nu = f0 - A * y;
      const Vector12 half_y = half.e * y;
      const Vector12 a = half_y + 0.5 * h * (half.phi1 * Nu);
      const Vector12 Na = N(t + h / 2, a);
      const Vector12 b = half_y + 0.5 * h * (half.phi1 * Na);
      const Vector12 Nb = N(t + h / 2, b);
      const Vector12 c = half.e * a + 0.5 * h * (half.phi1 * (2 * Nb - Nu));
      const Vector12 Nc = N(t + h, c);
      y = full.e * y +
          h * ((full.phi1 - 3 * full.phi2 + 4 * full.phi3) * Nu +
               2 * (full.phi2 - 2 * full.phi3) * (Na + Nb) + (4 * full.phi3 - full.phi2) * Nc);
      states[static_cast<std::size_t>(k) + 1] = y;
    }
    const double ms = ms_since(start);
    double theta = 0, q = 0;
    errors([&](long k) { return states[static_cast<std::size_t>(k)]; }, theta, q);
    char name[64];
    std::snprintf(name, sizeof name, "etdrk4, A every %d tick%s", every, every == 1 ? "" : "s");
    std::printf("%-34s %9.1f %12.1f %10ld %10.1e %10.1e\n", name, ms,
                1e3 * refresh_ms / static_cast<double>(refreshes), rhs, theta, q);
  }
  return 0;
}
