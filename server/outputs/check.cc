// Expectations are TOML: each key a dotted metric path, each value a table of conditions.
#include "server/outputs/check.h"

#include <cmath>
#include <cstdint>
#include <sstream>

#include "server/base/number_format.h"
#include "server/job/validator.h"
#include "server/outputs/metrics.h"

namespace boomsim::server {
namespace {

std::string show(const nlohmann::json& v) {
  if (v.is_number()) return format_number(v.get<double>());
  return v.dump();
}

constexpr std::int64_t kExactIntegers = std::int64_t{1} << 53;  // larger integers are not doubles

}  // namespace

std::optional<double> check_threshold(Validator& v, const toml::node& bound,
                                      const std::string& key) {
  if (auto i = bound.as_integer()) {
    if (i->get() >= -kExactIntegers && i->get() <= kExactIntegers) {
      return static_cast<double>(i->get());
    }
    v.problem(bound.source(), key, "got " + std::to_string(i->get()) + ", not exactly a double",
              "a finite number; integers from -2^53 to 2^53");
    return std::nullopt;
  }
  if (auto f = bound.as_floating_point()) {
    if (std::isfinite(f->get())) return f->get();
    v.problem(bound.source(), key, "got " + format_number(f->get()),
              "a finite number (nan never compares, inf always does)");
    return std::nullopt;
  }
  v.problem(bound.source(), key, std::string("got ") + type_name(bound.type()), "a finite number");
  return std::nullopt;
}

tl::expected<CheckOutcome, JobError> check_metrics(const nlohmann::json& metrics,
                                                   std::string_view text, std::string_view source) {
  Validator v(source);
  const std::optional<toml::table> parsed = v.parse(text);
  if (!parsed) return tl::unexpected(JobError{std::move(v.problems())});
  const toml::table& root = *parsed;
  const auto flat = flatten_metrics(metrics);
  CheckOutcome outcome;
  if (root.empty()) {
    v.problem(root.source(), "(expectations)", "the file holds no expectation",
              "at least one, e.g. \"settling_time.theta2\" = { below = 0.5 }");
  }
  for (const auto& [key, node] : root) {
    const std::string path(key.str());
    const auto metric = flat.find(path);
    if (metric == flat.end()) {
      // The closest path there is, as an unknown job key gets.
      std::vector<std::string_view> paths;
      for (const auto& [p, value] : flat) paths.push_back(p);
      const std::string_view near = closest_name(path, paths);
      v.problem(key.source(), path,
                "no such metric in metrics.json" +
                    (near.empty() ? std::string() : " (did you mean '" + std::string(near) + "'?)"),
                "a dotted metric path such as settling_time.theta2, max_abs_after_settle.x, "
                "lyapunov_check.passed");
      continue;
    }
    const toml::table* conditions = node.as_table();
    if (!conditions || conditions->empty()) {
      v.problem(node.source(), path,
                std::string("got ") + (conditions ? "an empty table" : type_name(node.type())),
                "a table of conditions, e.g. { below = 0.5 }, { above = 0 }, { equals = true }");
      continue;
    }
    // Both bounds of one metric must leave room between them.
    const toml::node* above = conditions->get("above");
    const toml::node* below = conditions->get("below");
    if (above && below && above->is_number() && below->is_number()) {
      const auto lo = above->value<double>(), hi = below->value<double>();
      if (lo && hi && *lo >= *hi) {
        v.problem(below->source(), path,
                  "above = " + format_number(*lo) + " and below = " + format_number(*hi) +
                      " can never both hold",
                  "above < below");
        continue;
      }
    }
    for (const auto& [op, bound] : *conditions) {
      const std::string name(op.str());
      const nlohmann::json& value = metric->second;
      std::string verdict;
      bool ok = false;
      if ((name == "below" || name == "above") && bound.is_number()) {
        const std::optional<double> given = check_threshold(v, bound, path + "." + name);
        if (!given) continue;
        const double limit = *given;
        if (value.is_null() && !why_null(metrics, path).empty()) {
          verdict = "is null: " + why_null(metrics, path);
        } else if (!value.is_number()) {
          verdict = "is " + show(value) + ", not a number";
        } else {
          const double v = value.get<double>();
          ok = name == "below" ? v < limit : v > limit;
          verdict = "= " + show(value) + ", expected " + name + " " + format_number(limit);
        }
      } else if (name == "equals" && (bound.is_boolean() || bound.is_number())) {
        std::optional<double> number;
        if (bound.is_number() && !(number = check_threshold(v, bound, path + "." + name))) continue;
        const nlohmann::json want =
            bound.is_boolean() ? nlohmann::json(*bound.value<bool>()) : nlohmann::json(*number);
        ok = value == want;
        verdict = "= " + show(value) + ", expected " + show(want);
        if (value.is_null() && path.starts_with("lyapunov_check.")) {
          verdict =
              "is not applicable, expected " + show(want) + " (" + why_null(metrics, path) + ")";
        } else if (value.is_null() && !why_null(metrics, path).empty()) {
          verdict += " (" + why_null(metrics, path) + ")";
        }
      } else {
        v.problem(op.source(), path + "." + name, "unknown condition or a value of the wrong type",
                  "below = NUMBER, above = NUMBER, equals = NUMBER or BOOLEAN");
        continue;
      }
      (ok ? outcome.passed : outcome.failed).push_back(path + " " + verdict);
    }
  }
  if (!v.ok()) return tl::unexpected(JobError{std::move(v.problems())});
  return outcome;
}

}  // namespace boomsim::server
