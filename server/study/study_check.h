// `boomsim check STUDY_DIR --expect E.toml`: expectations over all of a study's variants.
//   "settling_time.theta2" = { quantile = 0.95, below = 0.5 }   the 0.95-quantile over variants
//   "max_abs_after_settle.platform" = { all_below = 0.01 }        every variant
//   "lyapunov_check.passed" = { all_equal = true }
//   variants = { failed = 0, missing = 0 }                       at most so many
// A variant whose value is null (not settled, not applicable) fails every bound on it; a failed
// or missing variant has no value and is counted by `variants`.
#pragma once

#include <string_view>

#include <tl/expected.hpp>

#include "server/outputs/check.h"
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

// The q-quantile of `sorted` (ascending, not empty), linear between order statistics (as numpy's
// default): q = 0 the smallest, q = 1 the largest.
double quantile(const std::vector<double>& sorted, double q);

}  // namespace boomsim::server
