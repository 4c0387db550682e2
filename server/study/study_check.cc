// Expectations over a study's variants (see study_check.h), read from each variant's
// metrics.json, so any metric can be checked, not only the summary's columns.
#include "server/study/study_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "server/base/atomic_file.h"
#include "server/base/number_format.h"
#include "server/job/validator.h"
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

// A metric's values over the completed variants that have it: (index, value).
using MetricValues = std::vector<std::pair<std::size_t, json>>;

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

// The file's expectations, one per metric, in its order; `counts` gets the variants table.
std::vector<Expectation> read_expectations(Validator& v, const toml::table& root,
                                           const toml::table*& counts) {
  if (root.empty())
    v.problem(root.source(), "(expectations)", "the file holds no expectation",
              "at least one, e.g. \"settling_time.theta2\" = { quantile = 0.95, below = 0.5 }");
  std::vector<Expectation> wanted;
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    const toml::table* t = node.as_table();
    if (!t || t->empty()) {
      v.problem(node.source(), name, t ? "is an empty table" : "is not a table",
                name == "variants" ? "{ failed = N, missing = N, envelope = N }"
                                   : "a table of conditions, e.g. { all_below = 0.5 } or "
                                     "{ quantile = 0.95, below = 0.5 }");
      continue;
    }
    if (name == "variants") {
      v.reject_unknown_keys(*t, "variants", {"failed", "missing", "envelope"});
      counts = t;
    } else {
      wanted.push_back({name, t, &node, key.source()});
    }
  }
  return wanted;
}

// What the variants hold: the values of every metric named, over the completed variants, and
// which variants failed or are missing.
struct Collected {
  std::map<std::string, MetricValues> values;
  std::vector<std::size_t> failed, missing, envelope;
  std::vector<VariantState> states;  // [variant]
  std::vector<std::string> paths;    // the first completed variant's metric paths
  std::size_t completed = 0;
};

tl::expected<Collected, std::string> collect(const StudyFolder& folder,
                                             const std::vector<Expectation>& wanted) {
  Collected c;
  for (std::size_t i = 0; i < folder.study.variant_count(); ++i) {
    const VariantState s = variant_state(folder, i);
    c.states.push_back(s);
    if (s == VariantState::failed) c.failed.push_back(i);
    if (s == VariantState::missing) c.missing.push_back(i);
    if (s == VariantState::envelope) c.envelope.push_back(i);
    if (s != VariantState::completed) continue;
    ++c.completed;
    const auto flat = variant_metrics(folder, i);
    if (!flat) return tl::unexpected(flat.error());
    if (c.paths.empty())
      for (const auto& [path, value] : *flat) c.paths.push_back(path);
    for (const Expectation& e : wanted) {
      const auto it = flat->find(e.metric);
      if (it != flat->end()) c.values[e.metric].push_back({i, it->second});
    }
  }
  return c;
}

// variants = { failed = N, missing = N, envelope = N }: at most so many of n.
void check_counts(Validator& v, const toml::table& counts, const Collected& c, std::size_t n,
                  CheckOutcome& outcome) {
  for (const auto& [what, list] :
       {std::pair{"failed", &c.failed}, {"missing", &c.missing}, {"envelope", &c.envelope}}) {
    long most = -1;
    if (!counts.get(what)) continue;
    v.integer(counts, "variants", what, most, 0, 1000000000);
    if (most < 0) continue;  // reported
    const bool ok = static_cast<long>(list->size()) <= most;
    std::string line = std::string("variants: ") + std::to_string(list->size()) + " " + what +
                       " of " + std::to_string(n) + ", expected at most " + std::to_string(most);
    if (!ok) line += " (" + variant_list(*list) + ")";
    (ok ? outcome.passed : outcome.failed).push_back(line);
  }
}

// One metric's conditions, checked over its values; each a line of `outcome`, or a problem.
class MetricCheck {
 public:
  MetricCheck(Validator& v, const StudyFolder& folder, const Expectation& e,
              const MetricValues& got, std::size_t completed, CheckOutcome& outcome,
              std::vector<ConditionVerdict>& verdicts)
      : v_(v),
        folder_(folder),
        e_(e),
        got_(got),
        over_(" over " + std::to_string(completed) + " completed variants"),
        outcome_(outcome),
        verdicts_(verdicts) {
    // Nulls and non-numbers fail every numeric bound.
    for (const auto& [i, value] : got_)
      if (!value.is_number()) null_at_.push_back(i);
  }

  // all_equal = VALUE: every value equals it.
  void all_equal(const toml::node& bound) {
    if (!bound.is_boolean() && !bound.is_number()) {
      v_.problem(bound.source(), e_.metric + ".all_equal", "is not a boolean or a number",
                 "all_equal = true, false or a number");
      return;
    }
    const json want =
        bound.is_boolean() ? json(*bound.value<bool>()) : json(*bound.value<double>());
    std::vector<std::size_t> differ;
    for (const auto& [i, value] : got_)
      if (value != want) differ.push_back(i);
    std::string line = e_.metric + ": " + std::to_string(got_.size() - differ.size()) + " of " +
                       std::to_string(got_.size()) + " equal " + want.dump() + over_;
    if (!differ.empty()) line += "; not in variants " + variant_list(differ);
    MetricCondition c{MetricCondition::Kind::all_equal, 0, 0, want};
    record(c, differ.empty(), line);
  }

  // all_below = X (`name`; anything else as all_above = X): every value a number beyond X.
  void all_bound(const std::string& name, const toml::node& bound) {
    const std::optional<double> limit = check_threshold(v_, bound, e_.metric + "." + name);
    if (!limit) return;
    const bool below = name == "all_below";
    using Kind = MetricCondition::Kind;
    const MetricCondition c{below ? Kind::all_below : Kind::all_above, *limit, 0, {}};
    double worst = below ? -INFINITY : INFINITY;
    std::size_t worst_at = 0;
    std::vector<std::size_t> beyond;
    for (const auto& [i, value] : got_) {
      if (!value.is_number()) continue;
      const double x = value.get<double>();
      if (below ? x > worst : x < worst) {
        worst = x;
        worst_at = i;
      }
      if (below ? !(x < *limit) : !(x > *limit)) beyond.push_back(i);
    }
    const bool ok = beyond.empty() && null_at_.empty();
    std::string line =
        e_.metric + ": " + (below ? "largest" : "smallest") + over_ + " = " +
        (std::isinf(worst) ? std::string("none")
                           : format_number(worst) + " (variant " + std::to_string(worst_at) + ")") +
        ", expected all " + (below ? "below " : "above ") + format_number(*limit);
    if (!beyond.empty()) line += "; beyond it: variants " + variant_list(beyond);
    if (!null_at_.empty())
      line += "; no number (null: " + why_null_reason(folder_, null_at_.front(), e_.metric) +
              ") in variants " + variant_list(null_at_);
    record(c, ok, line);
  }

  // quantile = P with below = X and/or above = X.
  void quantile_bounds(const toml::node& q) {
    const std::optional<double> p = check_threshold(v_, q, e_.metric + ".quantile");
    if (!p) return;
    if (!(*p >= 0 && *p <= 1)) {
      v_.problem(q.source(), e_.metric + ".quantile", "got " + format_number(*p), "0 to 1");
      return;
    }
    for (const char* side : {"below", "above"}) {
      const toml::node* b = e_.conditions->get(side);
      if (!b) continue;
      const std::optional<double> limit = check_threshold(v_, *b, e_.metric + "." + side);
      if (!limit) continue;
      const bool below = std::string(side) == "below";
      // A variant without a number counts as the worst possible value.
      std::vector<double> xs;
      for (const auto& [i, value] : got_)
        xs.push_back(value.is_number() ? value.get<double>() : below ? INFINITY : -INFINITY);
      std::sort(xs.begin(), xs.end());
      const double x = quantile(xs, *p);
      const bool ok = below ? x < *limit : x > *limit;
      std::string line = e_.metric + ": " + format_number(*p) + "-quantile" + over_ + " = " +
                         (std::isinf(x) ? std::string("none (null: a variant without a number)")
                                        : format_number(x)) +
                         ", expected " + side + " " + format_number(*limit);
      if (!null_at_.empty())
        line += " (" + std::to_string(null_at_.size()) + " without a number count as the worst)";
      using Kind = MetricCondition::Kind;
      record({below ? Kind::quantile_below : Kind::quantile_above, *limit, *p, {}}, ok, line);
    }
  }

 private:
  void record(const MetricCondition& c, bool ok, const std::string& line) {
    (ok ? outcome_.passed : outcome_.failed).push_back(line);
    verdicts_.push_back({e_.metric, c, ok, line, {}, {}, {}});
  }

  Validator& v_;
  const StudyFolder& folder_;
  const Expectation& e_;
  const MetricValues& got_;
  std::vector<std::size_t> null_at_;
  std::string over_;
  CheckOutcome& outcome_;
  std::vector<ConditionVerdict>& verdicts_;
};

// One metric's expectation: its conditions checked, or the problems of how they are written.
void check_expectation(Validator& v, const StudyFolder& folder, const Expectation& e,
                       const Collected& c, CheckOutcome& outcome,
                       std::vector<ConditionVerdict>& verdicts) {
  static const MetricValues kNone;
  const auto found = c.values.find(e.metric);
  const MetricValues& got = found == c.values.end() ? kNone : found->second;
  if (got.empty() && c.completed > 0) {
    // The closest path of a completed variant's metrics.json, as an unknown job key gets.
    const std::vector<std::string_view> paths(c.paths.begin(), c.paths.end());
    const std::string_view near = closest_name(e.metric, paths);
    v.problem(e.where, e.metric,
              "is in no completed variant's metrics.json" +
                  (near.empty() ? std::string() : " (did you mean '" + std::string(near) + "'?)"),
              "a dotted metric path such as settling_time.theta2 or lyapunov_check.passed");
    return;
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
    return;
  }
  // Both bounds of one metric must leave room between them, as a run's checks require.
  for (const auto& [lo_key, hi_key] : {std::pair{"all_above", "all_below"}, {"above", "below"}}) {
    const toml::node* above = e.conditions->get(lo_key);
    const toml::node* below = e.conditions->get(hi_key);
    if (!above || !below || !above->is_number() || !below->is_number()) continue;
    const double lo = above->value<double>().value_or(0), hi = below->value<double>().value_or(0);
    if (lo >= hi) {
      v.problem(below->source(), e.metric,
                std::string(lo_key) + " = " + format_number(lo) + " and " + hi_key + " = " +
                    format_number(hi) + " can never both hold",
                std::string(lo_key) + " < " + hi_key);
      return;
    }
  }
  if (c.completed == 0) {
    outcome.failed.push_back(e.metric + ": no variant completed");
    return;
  }
  MetricCheck check(v, folder, e, got, c.completed, outcome, verdicts);
  for (const auto& [op, bound] : *e.conditions) {
    const std::string name(op.str());
    if (name == "quantile" || name == "below" || name == "above") continue;
    if (name == "all_equal")
      check.all_equal(bound);
    else
      check.all_bound(name, bound);
  }
  if (q) check.quantile_bounds(*q);
}

}  // namespace

double quantile(const std::vector<double>& sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  if (std::isinf(sorted[lo]) || std::isinf(sorted[hi])) return h - lo > 0 ? sorted[hi] : sorted[lo];
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

tl::expected<CheckOutcome, StudyCheckError> check_study(const StudyFolder& folder,
                                                        std::string_view text,
                                                        std::string_view source) {
  auto checked = check_study_verdicts(folder, text, source);
  if (!checked) return tl::unexpected(std::move(checked.error()));
  return std::move(checked->outcome);
}

tl::expected<StudyCheck, StudyCheckError> check_study_verdicts(const StudyFolder& folder,
                                                               std::string_view text,
                                                               std::string_view source) {
  auto problems = [](std::vector<std::string> p) {
    return tl::unexpected(StudyCheckError{{std::move(p)}, false});
  };
  Validator v(source);
  const std::optional<toml::table> parsed = v.parse(text);
  if (!parsed) return problems(std::move(v.problems()));
  const toml::table* counts = nullptr;
  const std::vector<Expectation> wanted = read_expectations(v, *parsed, counts);
  if (!v.ok()) return problems(std::move(v.problems()));
  // The values of every metric named, over the completed variants; a metrics.json that cannot
  // be read is the study folder's problem, named as such.
  auto collected = collect(folder, wanted);
  if (!collected) return tl::unexpected(StudyCheckError{{{collected.error()}}, true});
  StudyCheck out;
  if (counts) check_counts(v, *counts, *collected, folder.study.variant_count(), out.outcome);
  for (const Expectation& e : wanted)
    check_expectation(v, folder, e, *collected, out.outcome, out.verdicts);
  if (!v.ok()) return problems(std::move(v.problems()));
  // Variant by variant: a variant without a result has no value, and fails.
  out.states = collected->states;
  for (ConditionVerdict& verdict : out.verdicts) {
    verdict.values.assign(folder.study.variant_count(), json(nullptr));
    for (const auto& [i, value] : collected->values[verdict.metric]) verdict.values[i] = value;
    for (std::size_t i = 0; i < verdict.values.size(); ++i)
      (variant_passes(verdict.condition, verdict.values[i]) ? verdict.passing : verdict.failing)
          .push_back(i);
  }
  return out;
}

}  // namespace boomsim::server
