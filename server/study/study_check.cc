// Expectations over a study's variants (see study_check.h), read from each variant's
// metrics.json, so any metric can be checked, not only the summary's columns.
#include "server/study/study_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "server/base/number_format.h"
#include "server/job/validator.h"
#include "server/base/atomic_file.h"
#include "server/outputs/metrics.h"

namespace boomsim::server {
namespace {

using nlohmann::json;

struct Expectation {
  std::string metric;
  const toml::table* conditions;
  const toml::node* key_node;
  toml::source_region where;
};

std::string variant_list(const std::vector<std::size_t>& v) {
  std::string out;
  for (std::size_t k = 0; k < v.size() && k < 5; ++k) out += (k ? ", " : "") + std::to_string(v[k]);
  if (v.size() > 5) out += ", ... (" + std::to_string(v.size()) + " in all)";
  return out;
}

// Why variant i's metric is null, as its metrics.json says.
std::string why_null_reason(const StudyFolder& folder, std::size_t i, const std::string& metric) {
  const auto metrics = read_json_file(folder.dir / "runs" / std::to_string(i) / "metrics.json");
  const std::string why = metrics && metrics->is_object() ? why_null(*metrics, metric) : "";
  return why.empty() ? "no reason given" : why;
}

}  // namespace

double quantile(const std::vector<double>& sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  if (std::isinf(sorted[lo]) || std::isinf(sorted[hi])) return h - lo > 0 ? sorted[hi] : sorted[lo];
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

tl::expected<CheckOutcome, JobError> check_study(const StudyFolder& folder, std::string_view text,
                                                 std::string_view source) {
  Validator v(source);
  const std::optional<toml::table> parsed = v.parse(text);
  if (!parsed) return tl::unexpected(JobError{std::move(v.problems())});
  const toml::table& root = *parsed;
  if (root.empty())
    v.problem(root.source(), "(expectations)", "the file holds no expectation",
              "at least one, e.g. \"settling_time.theta2\" = { quantile = 0.95, below = 0.5 }");
  // The values of every metric named, over the completed variants.
  std::vector<Expectation> wanted;
  const toml::table* counts = nullptr;
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    const toml::table* t = node.as_table();
    if (!t || t->empty()) {
      v.problem(node.source(), name, t ? "is an empty table" : "is not a table",
                name == "variants" ? "{ failed = N, missing = N }"
                                   : "a table of conditions, e.g. { all_below = 0.5 } or "
                                     "{ quantile = 0.95, below = 0.5 }");
      continue;
    }
    if (name == "variants") {
      v.reject_unknown_keys(*t, "variants", {"failed", "missing"});
      counts = t;
    } else {
      wanted.push_back({name, t, &node, key.source()});
    }
  }
  if (!v.ok()) return tl::unexpected(JobError{std::move(v.problems())});

  const std::size_t n = folder.study.variant_count();
  std::map<std::string, std::vector<std::pair<std::size_t, json>>> values;
  std::vector<std::size_t> failed, missing;
  std::size_t completed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const VariantState s = variant_state(folder, i);
    if (s == VariantState::failed) failed.push_back(i);
    if (s == VariantState::missing) missing.push_back(i);
    if (s != VariantState::completed) continue;
    ++completed;
    const auto flat = variant_metrics(folder, i);
    for (const Expectation& e : wanted) {
      const auto it = flat.find(e.metric);
      if (it != flat.end()) values[e.metric].push_back({i, it->second});
    }
  }
  CheckOutcome outcome;
  if (counts) {
    for (const auto& [what, list] : {std::pair{"failed", &failed}, {"missing", &missing}}) {
      long most = -1;
      if (!counts->get(what)) continue;
      v.integer(*counts, "variants", what, most, 0, 1'000'000'000);
      if (most < 0) continue;  // reported
      const bool ok = static_cast<long>(list->size()) <= most;
      std::string line = std::string("variants: ") + std::to_string(list->size()) + " " + what +
                         " of " + std::to_string(n) + ", expected at most " + std::to_string(most);
      if (!ok) line += " (" + variant_list(*list) + ")";
      (ok ? outcome.passed : outcome.failed).push_back(line);
    }
  }
  for (const Expectation& e : wanted) {
    const auto& got = values[e.metric];
    if (got.empty() && completed > 0) {
      v.problem(e.where, e.metric, "is in no completed variant's metrics.json",
                "a dotted metric path such as settling_time.theta2 or lyapunov_check.passed");
      continue;
    }
    v.reject_unknown_keys(*e.conditions, e.metric,
                          {"all_below", "all_above", "all_equal", "quantile", "below", "above"});
    const toml::node* q = e.conditions->get("quantile");
    const bool bounds = e.conditions->get("below") || e.conditions->get("above");
    if (bounds != (q != nullptr)) {
      v.problem(e.conditions->source(), e.metric,
                q ? "has a quantile but no bound" : "has below or above without a quantile",
                "{ quantile = 0.95, below = X } (or above), or { all_below = X }, { all_above = "
                "X }, { all_equal = VALUE }");
      continue;
    }
    const std::string over = " over " + std::to_string(completed) + " completed variants";
    if (completed == 0) {
      outcome.failed.push_back(e.metric + ": no variant completed");
      continue;
    }
    // Nulls and non-numbers fail every numeric bound.
    std::vector<std::size_t> null_at;
    for (const auto& [i, value] : got)
      if (!value.is_number()) null_at.push_back(i);
    for (const auto& [op, bound] : *e.conditions) {
      const std::string name(op.str());
      if (name == "quantile" || name == "below" || name == "above") continue;
      if (name == "all_equal") {
        if (!bound.is_boolean() && !bound.is_number()) {
          v.problem(bound.source(), e.metric + ".all_equal", "is not a boolean or a number",
                    "all_equal = true, false or a number");
          continue;
        }
        const json want =
            bound.is_boolean() ? json(*bound.value<bool>()) : json(*bound.value<double>());
        std::vector<std::size_t> differ;
        for (const auto& [i, value] : got)
          if (value != want) differ.push_back(i);
        std::string line = e.metric + ": " + std::to_string(got.size() - differ.size()) + " of " +
                           std::to_string(got.size()) + " equal " + want.dump() + over;
        if (!differ.empty()) line += "; not in variants " + variant_list(differ);
        (differ.empty() ? outcome.passed : outcome.failed).push_back(line);
        continue;
      }
      const std::optional<double> limit = check_threshold(v, bound, e.metric + "." + name);
      if (!limit) continue;
      const bool below = name == "all_below";
      double worst = below ? -INFINITY : INFINITY;
      std::size_t worst_at = 0;
      std::vector<std::size_t> beyond;
      for (const auto& [i, value] : got) {
        if (!value.is_number()) continue;
        const double x = value.get<double>();
        if (below ? x > worst : x < worst) {
          worst = x;
          worst_at = i;
        }
        if (below ? !(x < *limit) : !(x > *limit)) beyond.push_back(i);
      }
      const bool ok = beyond.empty() && null_at.empty();
      std::string line = e.metric + ": " + (below ? "largest" : "smallest") + over + " = " +
                         (std::isinf(worst) ? std::string("none")
                                            : format_number(worst) + " (variant " +
                                                  std::to_string(worst_at) + ")") +
                         ", expected all " + (below ? "below " : "above ") + format_number(*limit);
      if (!beyond.empty()) line += "; beyond it: variants " + variant_list(beyond);
      if (!null_at.empty())
        line += "; no number (null: " + why_null_reason(folder, null_at.front(), e.metric) +
                ") in variants " + variant_list(null_at);
      (ok ? outcome.passed : outcome.failed).push_back(line);
    }
    if (!q) continue;
    const std::optional<double> p = check_threshold(v, *q, e.metric + ".quantile");
    if (!p) continue;
    if (!(*p >= 0 && *p <= 1)) {
      v.problem(q->source(), e.metric + ".quantile", "got " + format_number(*p), "0 to 1");
      continue;
    }
    for (const char* side : {"below", "above"}) {
      const toml::node* b = e.conditions->get(side);
      if (!b) continue;
      const std::optional<double> limit = check_threshold(v, *b, e.metric + "." + side);
      if (!limit) continue;
      const bool below = std::string(side) == "below";
      // A variant without a number counts as the worst possible value.
      std::vector<double> xs;
      for (const auto& [i, value] : got)
        xs.push_back(value.is_number() ? value.get<double>() : below ? INFINITY : -INFINITY);
      std::sort(xs.begin(), xs.end());
      const double x = quantile(xs, *p);
      const bool ok = below ? x < *limit : x > *limit;
      std::string line = e.metric + ": " + format_number(*p) + "-quantile" + over + " = " +
                         (std::isinf(x) ? std::string("none (null: a variant without a number)")
                                        : format_number(x)) +
                         ", expected " + side + " " + format_number(*limit);
      if (!null_at.empty())
        line += " (" + std::to_string(null_at.size()) + " without a number count as the worst)";
      (ok ? outcome.passed : outcome.failed).push_back(line);
    }
  }
  if (!v.ok()) return tl::unexpected(JobError{std::move(v.problems())});
  return outcome;
}

}  // namespace boomsim::server
