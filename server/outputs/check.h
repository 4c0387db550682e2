// `boomsim check`: a run's metrics.json against an expectations file, for CI.
//   "settling_time.theta2" = { below = 0.5 }
//   "lyapunov_check.passed" = { equals = true }
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>
#include <tl/expected.hpp>

#include "server/job/job.h"

namespace boomsim::server {

struct CheckOutcome {
  std::vector<std::string> passed;  // one line per satisfied expectation
  std::vector<std::string> failed;  // one line per violated expectation, naming the metric
};

class Validator;

// A threshold of an expectation: a finite number (an integer only up to 2^53, which a double
// holds exactly); anything else is a problem of `key`, reported, and nullopt.
std::optional<double> check_threshold(Validator& v, const toml::node& bound,
                                      const std::string& key);

// Problems in the expectations file (syntax, unknown metric, unknown condition) are a JobError:
// they name file, line and key like job-file problems.
tl::expected<CheckOutcome, JobError> check_metrics(const nlohmann::json& metrics,
                                                   std::string_view expect_text,
                                                   std::string_view source_name);

}  // namespace boomsim::server
