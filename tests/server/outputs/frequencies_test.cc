// Tests server/outputs/frequencies.cc: the booms' cantilever frequencies against the frequency
// equation solved here, the loop's lightly damped modes against sim::loop_spectrum, the report's
// table of them.
#include "server/outputs/frequencies.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>

#include "server/job/job.h"
#include "server/outputs/report.h"
#include "sim/cantilever_modes.h"
#include "sim/integrators.h"
#include "sim/method_choice.h"

namespace boomsim::server {
namespace {

using nlohmann::json;

// A root of f in [a, b] (f(a), f(b) of opposite signs) by bisection to rounding.
double bisect(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200 && b - a > 1e-15 * b; ++i) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm < 0) == (fa < 0)) {
      a = m, fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

// The first root of the clamped-free beam's frequency equation with a tip mass μ m, divided by
// cosh λ to keep it of order one.
double first_root(double mu) {
  return bisect(
      [mu](double l) {
        return 1 / std::cosh(l) + std::cos(l) + mu * l * (std::cos(l) * std::tanh(l) - std::sin(l));
      },
      0.5, 1.9);
}

// The example's booms (assets/jobs/vehicle-clamped.toml): joints-only PD, torques at the pins.
constexpr const char* kClampedJob =
    "name = \"clamped\"\n[vehicle]\nmodel = \"full\"\nmodes = \"clamped-free\"\nEI1 = 2.0e7\n"
    "EI2 = 5.0e6\nload = 200\ndamping = 0.02\n[initial]\nplatform = [4.0, 10.0]\n"
    "[controller]\nkind = \"pd\"\n[simulation]\nduration = 2\n";

Job parsed(const std::string& text) {
  auto job = parse_job(text, "test.toml");
  EXPECT_TRUE(job) << job.error().message();
  return *job;
}

// f = λ²/(2π)·√(EI/(ρ l⁴)) with λ the equation's root: for μ = 0 (boom 2 without a load) the
// published 1.8751 (1.875104068711961 to rounding), and for boom 1, carrying boom 2, μ = m2/m1.
TEST(Frequencies, TheCantileverFrequenciesAreTheFrequencyEquationsRoots) {
  Job job = parsed(kClampedJob);
  job.scenario.vehicle.load = 0;
  const sim::VehicleParameters& p = job.scenario.vehicle;
  const json f = frequencies_json(job.scenario)["cantilever"];
  ASSERT_TRUE(f["applies"].get<bool>()) << f.dump();
  const double l0 = first_root(0);
  EXPECT_NEAR(l0, 1.8751, 5e-5);
  EXPECT_NEAR(l0, 1.875104068711961, 1e-12);
  const auto hz = [](double lambda, double EI, double mass, double length) {
    return lambda * lambda / (2 * std::numbers::pi) *
           std::sqrt(EI / (mass / length * std::pow(length, 4)));
  };
  const double boom2 = hz(l0, p.EI2, p.m2, p.l2);
  EXPECT_NEAR(f["boom2"]["f1_hz"].get<double>(), boom2, 1e-6 * boom2);
  EXPECT_EQ(f["boom2"]["tip_mass"].get<double>(), 0);
  const double boom1 = hz(first_root(p.m2 / p.m1), p.EI1, p.m1, p.l1);
  EXPECT_NEAR(f["boom1"]["f1_hz"].get<double>(), boom1, 1e-6 * boom1);
  EXPECT_EQ(f["boom1"]["tip_mass"].get<double>(), p.m2);
  // Both modes of both booms, with the job's load, are cantilever_boom's, to the last bit.
  job.scenario.vehicle.load = 200;
  const json g = frequencies_json(job.scenario)["cantilever"];
  for (int j = 1; j <= 2; ++j) {
    const sim::CantileverBoom b = sim::cantilever_boom(job.scenario.vehicle, j);
    const json& boom = g["boom" + std::to_string(j)];
    EXPECT_EQ(boom["f1_hz"].get<double>(), b.frequency[0] / (2 * std::numbers::pi));
    EXPECT_EQ(boom["f2_hz"].get<double>(), b.frequency[1] / (2 * std::numbers::pi));
    EXPECT_EQ(boom["tip_mass"].get<double>(), b.tip_mass);
  }
  EXPECT_EQ(g["boom2"]["tip_mass"].get<double>(), 200);
}

// The listed loop modes are loop_spectrum's eigenvalues with Im λ > 0 and ζ < 0.2, the lowest
// |λ| first, at most kListedLoopModes of them, with f = |λ|/2π and ζ = −Re λ/|λ|.
TEST(Frequencies, TheLoopModesAreTheLowestLightlyDampedEigenvalues) {
  const Job job = parsed(kClampedJob);
  const json loop = frequencies_json(job.scenario)["loop_modes"];
  ASSERT_TRUE(loop["valid"].get<bool>());
  const sim::ClosedLoop closed(job.scenario);
  const sim::LoopSpectrum spectrum = sim::loop_spectrum(job.scenario, closed);
  std::vector<std::complex<double>> light;
  for (const auto& l : spectrum.eigenvalues)
    if (l.imag() > 0 && -l.real() / std::abs(l) < 0.2) light.push_back(l);
  ASSERT_GE(light.size(), 2u);  // the booms' modes, lightly damped by 2 %
  EXPECT_EQ(loop["lightly_damped"].get<std::size_t>(), light.size());
  const json& modes = loop["modes"];
  ASSERT_EQ(modes.size(), std::min(light.size(), kListedLoopModes));
  double previous = 0;
  for (const json& m : modes) {
    const std::complex<double> l(m["eigenvalue"][0].get<double>(),
                                 m["eigenvalue"][1].get<double>());
    // One of the spectrum's own eigenvalues, and no lighter-damped one lower than it is left out.
    int matches = 0, lower_left_out = 0;
    for (const auto& e : light) matches += e == l;
    EXPECT_EQ(matches, 1) << l;
    EXPECT_NEAR(m["frequency_hz"].get<double>(), std::abs(l) / (2 * std::numbers::pi), 1e-12);
    EXPECT_NEAR(m["damped_frequency_hz"].get<double>(), l.imag() / (2 * std::numbers::pi), 1e-12);
    EXPECT_NEAR(m["damping"].get<double>(), -l.real() / std::abs(l), 1e-15);
    EXPECT_LT(m["damping"].get<double>(), 0.2);
    EXPECT_GE(std::abs(l), previous);
    previous = std::abs(l);
    for (const auto& e : light) lower_left_out += std::abs(e) < std::abs(l);
    EXPECT_LT(lower_left_out, static_cast<int>(modes.size()));
  }
  // "lowest": the lowest oscillating modes whatever their damping, in order, none lower left out.
  std::vector<double> oscillating;
  for (const auto& l : spectrum.eigenvalues)
    if (l.imag() > 0) oscillating.push_back(std::abs(l) / (2 * std::numbers::pi));
  std::sort(oscillating.begin(), oscillating.end());
  const json& lowest = loop["lowest"];
  ASSERT_EQ(lowest.size(), std::min(oscillating.size(), kListedLoopModes));
  for (std::size_t i = 0; i < lowest.size(); ++i)
    EXPECT_NEAR(lowest[i]["frequency_hz"].get<double>(), oscillating[i], 1e-12) << i;
}

// The paper job: pinned-pinned booms (no cantilever table, said why), and its loop is its error
// dynamics, −20 ± 1i (ζ = 0.9988): no lightly damped mode, and the report says so.
TEST(Frequencies, ThePaperJobHasNoCantileverAndNoLightlyDampedMode) {
  const Job job;
  const json f = frequencies_json(job.scenario);
  EXPECT_FALSE(f["cantilever"]["applies"].get<bool>());
  EXPECT_TRUE(f["loop_modes"]["valid"].get<bool>());
  EXPECT_TRUE(f["loop_modes"]["modes"].empty());
  const std::string html = frequencies_html({{"frequencies", f}});
  EXPECT_NE(html.find("No lightly damped mode"), std::string::npos) << html;
  EXPECT_EQ(html.find("f₁ [Hz]"), std::string::npos);
  EXPECT_EQ(frequencies_html(json::object()), "");  // an older manifest: nothing
}

// The report's table shows each boom's f1, f2 and each loop mode's f and ζ as printed numbers.
TEST(Frequencies, TheReportListsThemAsTheManifestHasThem) {
  const json f = frequencies_json(parsed(kClampedJob).scenario);
  const std::string html = frequencies_html({{"frequencies", f}});
  for (const char* boom : {"boom1", "boom2"})
    for (const char* key : {"f1_hz", "f2_hz", "tip_mass"})
      EXPECT_NE(html.find(format_metric(f["cantilever"][boom][key].get<double>())),
                std::string::npos)
          << boom << " " << key;
  for (const json& m : f["loop_modes"]["modes"]) {
    EXPECT_NE(html.find(format_metric(m["frequency_hz"].get<double>())), std::string::npos);
    EXPECT_NE(html.find(format_metric(m["damping"].get<double>())), std::string::npos);
  }
}

}  // namespace
}  // namespace boomsim::server
