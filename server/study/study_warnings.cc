// An axis is suspect when every value it is checked at gives its own key a warning in that
// value's variant: the warnings of the job parser (server/job/warnings.h), one an axis.
#include "server/study/study_warnings.h"

#include <algorithm>
#include <optional>
#include <string>

namespace boomsim::server {
namespace {

// At most this many values of a grid axis are checked (its extremes and values spread between).
constexpr std::size_t kMaxWarnedValues = 100;

// The warning that variant `i` gives on `key` (or one of its items, "key[0]"), if any.
std::optional<JobWarning> warning_on(const Study& s, std::size_t i, const std::string& key) {
  const std::string text = s.variant_text(i);
  const std::string source = "variant " + std::to_string(i);
  auto job = parse_job(text, source, study_job_context(s));
  if (!job) return std::nullopt;  // the study validator reports it
  for (const JobWarning& w : job_warnings(text, source, *job)) {
    if (w.key == key || w.key.starts_with(key + "[")) return w;
  }
  return std::nullopt;
}

// Every variant of `variants` warns on `key`: the first of those warnings.
std::optional<JobWarning> all_warn(const Study& s, const std::vector<std::size_t>& variants,
                                   const std::string& key) {
  std::optional<JobWarning> first;
  for (std::size_t i : variants) {
    std::optional<JobWarning> w = warning_on(s, i, key);
    if (!w) return std::nullopt;
    if (!first) first = std::move(w);
  }
  return first;
}

JobWarning axis_warning(const Study& s, const toml::source_region& where, const std::string& origin,
                        const std::string& key, std::size_t count, const JobWarning& first) {
  return {
      s.source, std::max<long>(where.begin.line, 1), std::max<long>(where.begin.column, 1), origin,
      (count == 1 ? "its value of " : "every one of its " + std::to_string(count) + " values of ") +
          key + " gives a warning, e.g. " + first.message};
}

}  // namespace

std::vector<JobWarning> study_warnings(const Study& s) {
  std::vector<JobWarning> out;
  std::size_t stride = s.samples > 0 ? static_cast<std::size_t>(s.samples) : 1;
  for (std::size_t k = s.grid.size(); k-- > 0;) {
    const GridAxis& a = s.grid[k];
    std::vector<std::size_t> variants;
    const std::size_t n = a.values.size();
    for (std::size_t j = 0; j < std::min(n, kMaxWarnedValues); ++j) {
      const std::size_t value = n <= kMaxWarnedValues ? j : j * (n - 1) / (kMaxWarnedValues - 1);
      variants.push_back(value * stride);
    }
    if (auto w = all_warn(s, variants, a.key))
      out.push_back(axis_warning(s, a.where, a.origin, a.key, n, *w));
    stride *= n;
  }
  for (std::size_t d = 0; d < s.random.size(); ++d) {
    const RandomAxis& a = s.random[d];
    const auto& x = s.draws[d];
    if (x.empty()) continue;
    const auto lo = static_cast<std::size_t>(std::min_element(x.begin(), x.end()) - x.begin());
    const auto hi = static_cast<std::size_t>(std::max_element(x.begin(), x.end()) - x.begin());
    if (auto w = all_warn(s, {lo, hi}, a.key))
      out.push_back(axis_warning(s, a.where, a.origin, a.key, x.size(), *w));
  }
  std::stable_sort(out.begin(), out.end(), [](const JobWarning& a, const JobWarning& b) {
    return std::pair(a.line, a.column) < std::pair(b.line, b.column);
  });
  return out;
}

}  // namespace boomsim::server
