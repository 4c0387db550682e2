// A study's seeded sampling: Latin hypercube and Monte Carlo draws, uniform, truncated normal and
// lognormal values by the inverse CDF (see study_sampling.h).
#include "server/study/study_sampling.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>

namespace boomsim::server {
namespace {

// Uniform on [0, 1) from the top 53 bits (the standard fixes mt19937_64's output).
double unit(std::mt19937_64& g) {
  return static_cast<double>(g() >> 11) * 0x1p-53;
}

// Uniform on [0, n) without modulo bias.
std::uint64_t below(std::mt19937_64& g, std::uint64_t n) {
  const std::uint64_t limit =
      std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t x;
  do x = g();
  while (x >= limit);
  return x % n;
}

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

// u in [0, 1) to the axis's distribution, truncated to [min, max] exactly.
double from_unit(const RandomAxis& a, double u) {
  switch (a.distribution) {
    case Distribution::uniform: {
      const double lo = std::max(a.a, a.min.value_or(a.a)), hi = std::min(a.b, a.max.value_or(a.b));
      return lo + u * (hi - lo);
    }
    case Distribution::normal:
    case Distribution::lognormal: {
      const bool log = a.distribution == Distribution::lognormal;
      const double mu = log ? std::log(a.a) : a.a, sd = a.b;
      const auto z = [&](double x) { return ((log ? std::log(x) : x) - mu) / sd; };
      const double lo = a.min ? normal_cdf(z(*a.min)) : 0.0,
                   hi = a.max ? normal_cdf(z(*a.max)) : 1.0;
      const double p = std::clamp(lo + u * (hi - lo), 1e-300, 1 - 1e-16);
      const double x = mu + sd * inverse_normal_cdf(p);
      return log ? std::exp(x) : x;
    }
  }
  return 0;
}

// n uniforms on [0, 1): Latin hypercube (one in each of n strata, the strata shuffled) or plain
// Monte Carlo.
std::vector<double> unit_draws(std::mt19937_64& g, std::size_t n, SamplingMethod method) {
  std::vector<double> u(n);
  if (method == SamplingMethod::latin_hypercube) {
    std::vector<std::size_t> strata(n);
    for (std::size_t i = 0; i < n; ++i) strata[i] = i;
    for (std::size_t i = n; i > 1; --i) std::swap(strata[i - 1], strata[below(g, i)]);
    for (std::size_t i = 0; i < n; ++i) u[i] = (static_cast<double>(strata[i]) + unit(g)) / n;
  } else {
    for (double& x : u) x = unit(g);
  }
  return u;
}

}  // namespace

std::vector<std::vector<double>> draw_samples(const Study& s) {
  std::vector<std::vector<double>> out;
  const auto n = static_cast<std::size_t>(s.samples);
  for (std::size_t d = 0; d < s.random.size(); ++d) {
    // One stream per axis: an axis's values do not change when another is added after it.
    std::seed_seq seq{static_cast<std::uint32_t>(s.seed), static_cast<std::uint32_t>(s.seed >> 32),
                      static_cast<std::uint32_t>(d)};
    std::mt19937_64 g(seq);
    const std::vector<double> u = unit_draws(g, n, s.method);
    std::vector<double> values(n);
    for (std::size_t i = 0; i < n; ++i) values[i] = from_unit(s.random[d], u[i]);
    out.push_back(std::move(values));
  }
  return out;
}

double inverse_normal_cdf(double p) {
  // Acklam's coefficients.
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - 0.02425) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  // One Halley step on Φ(x) − p.
  const double e = normal_cdf(x) - p;
  const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

}  // namespace boomsim::server
