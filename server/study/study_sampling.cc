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

// Q(x) = P(Z > x) for a standard normal Z and x >= 0, as log Q and the Mills ratio R = Q/φ: by
// erfc while Q is far above the smallest double, else by R's continued fraction
// R = 1/(x + 1/(x + 2/(x + 3/(x + ...)))), which converges fast this far out; never underflows.
struct UpperTail {
  double log_q;
  double mills;
};

UpperTail upper_tail(double x) {
  const double log_root_two_pi = 0.5 * std::log(2 * std::numbers::pi);
  if (x < 30) {
    const double q = 0.5 * std::erfc(x / std::numbers::sqrt2);
    return {std::log(q), q * std::exp(0.5 * x * x + log_root_two_pi)};
  }
  double t = x;
  for (int k = 40; k >= 1; --k) t = x + k / t;
  return {-0.5 * x * x - log_root_two_pi - std::log(t), 1 / t};
}

// The x in [a, b] (0 <= a < b, b may be +inf) with P(a < Z < x) = v P(a < Z < b), v in [0, 1]:
// solved in log space, log Q(x) = L, by Newton's method (d log Q/dx = -1/R), which converges
// monotonically from the right (log Q is concave and decreasing): as accurate however far out in
// the tail [a, b] lies.
double upper_tail_quantile(double a, double b, double v) {
  if (std::isinf(b)) v = std::min(v, 1 - 0x1p-53);  // v = 1 would be +inf
  const double log_qa = upper_tail(a).log_q;
  const double d = std::isinf(b) ? -INFINITY : upper_tail(b).log_q - log_qa;  // <= 0
  const double target = log_qa + std::log1p(v * std::expm1(d));
  double x = a;
  for (int i = 0; i < 200; ++i) {
    const UpperTail tail = upper_tail(x);
    const double step = (tail.log_q - target) * tail.mills;
    x += step;
    if (!(std::abs(step) > 4 * std::numeric_limits<double>::epsilon() * std::max(1.0, x))) break;
  }
  return std::clamp(x, a, b);
}

// The standard normal truncated to [lo, hi] (either end may be infinite) at u in [0, 1): its
// inverse CDF, each half of the line through the upper tail (the lower by symmetry), so that a
// truncation far out in either tail is drawn as accurately as one around the mean.
double truncated_standard_normal(double lo, double hi, double u) {
  if (lo >= 0) return upper_tail_quantile(lo, hi, u);
  if (hi <= 0) return -upper_tail_quantile(-hi, -lo, 1 - u);
  // Straddling 0: the mass on each side, then the side u falls in.
  const double below = 0.5 - std::exp(upper_tail(-lo).log_q);
  const double above = 0.5 - std::exp(upper_tail(hi).log_q);
  const double t = u * (below + above);
  if (t < below) return -upper_tail_quantile(0, -lo, 1 - t / below);
  return upper_tail_quantile(0, hi, std::min(1.0, (t - below) / above));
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
      const double z_lo = a.min ? z(*a.min) : -INFINITY, z_hi = a.max ? z(*a.max) : INFINITY;
      const double y = mu + sd * truncated_standard_normal(z_lo, z_hi, u);
      // The last rounding of mu + sd z (and of exp) may step a draw one ulp past its bound.
      return std::clamp(log ? std::exp(y) : y, a.min.value_or(-INFINITY), a.max.value_or(INFINITY));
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
