// Expectations are TOML: each key a dotted metric path, each value a table of conditions.
#include "server/outputs/check.h"

#include <cmath>
#include <sstream>

#include "server/job/number_format.h"
#include "server/job/validator.h"
#include "server/outputs/metrics.h"

namespace boomsim::server {
namespace {

std::string show(const nlohmann::json& v) {
  if (v.is_number()) return format_number(v.get<double>());
  return v.dump();
}

}  // namespace

tl::expected<CheckOutcome, JobError> check_metrics(const nlohmann::json& metrics,
                                                   std::string_view text, std::string_view source) {
  Validator v(source);
  const std::optional<toml::table> parsed = v.parse(text);
  if (!parsed) return tl::unexpected(JobError{std::move(v.problems())});
  const toml::table& root = *parsed;
  const auto flat = flatten_metrics(metrics);
  CheckOutcome outcome;
  for (const auto& [key, node] : root) {
    const std::string path(key.str());
    const auto metric = flat.find(path);
    if (metric == flat.end()) {
      v.problem(key.source(), path, "no such metric in metrics.json",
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
    for (const auto& [op, bound] : *conditions) {
      const std::string name(op.str());
      const nlohmann::json& value = metric->second;
      std::string verdict;
      bool ok = false;
      if ((name == "below" || name == "above") && bound.is_number()) {
        const double limit = *bound.value<double>();
        if (!value.is_number()) {
          verdict = "is " + show(value) + ", not a number";
        } else {
          const double v = value.get<double>();
          ok = name == "below" ? v < limit : v > limit;
          verdict = "= " + show(value) + ", expected " + name + " " + format_number(limit);
        }
      } else if (name == "equals" && (bound.is_boolean() || bound.is_number())) {
        const nlohmann::json want = bound.is_boolean() ? nlohmann::json(*bound.value<bool>())
                                                       : nlohmann::json(*bound.value<double>());
        ok = value == want;
        verdict = "= " + show(value) + ", expected " + show(want);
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
