// `boomsim check STUDY_DIR --expect E.toml`: expectations over all of a study's variants.
//   "settling_time.theta2" = { quantile = 0.95, below = 0.5 }   the 0.95-quantile over variants
//   "max_abs_after_settle.platform" = { all_below = 0.01 }        every variant
//   "lyapunov_check.passed" = { all_equal = true }
//   variants = { failed = 0, missing = 0 }                       at most so many
// A variant whose value is null (not settled, not applicable) fails every bound on it; a failed
// or missing variant has no value and is counted by `variants`.
#pragma once

#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <tl/expected.hpp>

#include "server/outputs/check.h"
#include "server/study/study_regions.h"
#include "server/study/study_run.h"

namespace boomsim::server {

// The expectations file's problems (each with line and key), or the study folder's: a completed
// variant's metrics.json that cannot be read is no fault of the expectations.
struct StudyCheckError : JobError {
  bool of_the_folder = false;
};

tl::expected<CheckOutcome, StudyCheckError> check_study(const StudyFolder& folder,
                                                        std::string_view expect_text,
                                                        std::string_view source_name);

// One condition of the file ("all_below = 0.005" of a metric), judged over the study (`holds`,
// `line`: as the outcome says it, over the completed variants) and variant by variant.
struct ConditionVerdict {
  std::string metric;
  MetricCondition condition;
  bool holds = false;
  std::string line;
  // [variant]: its value; null where it has none (no number, or no result: failed, missing,
  // left the envelope), which fails the condition.
  std::vector<nlohmann::json> values;
  std::vector<std::size_t> passing, failing;  // variant indices, ascending
};

// The outcome, and every metric condition's verdict in the file's order.
struct StudyCheck {
  CheckOutcome outcome;
  std::vector<ConditionVerdict> verdicts;
  std::vector<VariantState> states;  // [variant]
};

tl::expected<StudyCheck, StudyCheckError> check_study_verdicts(const StudyFolder& folder,
                                                               std::string_view expect_text,
                                                               std::string_view source_name);

// The q-quantile of `sorted` (ascending, not empty), linear between order statistics (as numpy's
// default): q = 0 the smallest, q = 1 the largest.
double quantile(const std::vector<double>& sorted, double q);

}  // namespace boomsim::server
