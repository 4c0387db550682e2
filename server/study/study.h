// Study files: many variants of one job (full-factorial grid axes, each combined with seeded
// random samples), parsed and validated by the one Validator, each variant a job validated as
// such. Variant i's values depend only on the study file, never on how or where it runs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>
#include <tl/expected.hpp>

#include "server/job/job.h"
#include "sim/enum_names.h"

namespace boomsim::server {

enum class Distribution { uniform, normal, lognormal };
enum class SamplingMethod { monte_carlo, latin_hypercube };

// A grid axis: the job key it sets and its values, and where the study file gives it.
struct GridAxis {
  std::string key;  // a dotted job path, e.g. "controller.c1"
  std::vector<double> values;
  std::string origin;  // "grid[1].values" or "grid[1].range"
  toml::source_region where;
};

// A random axis: uniform [a, b]; normal [mean, sd]; lognormal [median, sd of the log]; min and
// max truncate (sampling within them exactly, by the inverse CDF).
struct RandomAxis {
  std::string key;
  Distribution distribution = Distribution::uniform;
  double a = 0, b = 1;
  std::optional<double> min, max;
  std::string origin;  // "random.vary.\"vehicle.load\""
  toml::source_region where;
};

// A study holds at most this many variants.
inline constexpr std::size_t kMaxVariants = 1'000'000;

// An extra video after the study: variant `index`, or the best or worst variant by a metric.
struct VideoPick {
  enum class Kind { index, best, worst } kind = Kind::index;
  std::size_t index = 0;
  std::string metric;
  std::string text;  // as written: "worst:settling_time.theta2" or "17"
};

struct Study {
  std::string name;
  std::string source;       // the study file
  std::string base_source;  // the base job file, or "(embedded paper job)"
  std::string base_text;
  // The only folders its variants' controller plug-ins may come from (none: any).
  std::optional<std::vector<std::filesystem::path>> plugin_dirs;
  std::vector<std::string> outputs = {};  // per variant, besides metrics.json and manifest.json
  std::vector<std::string> metrics;       // the summary's columns
  std::vector<VideoPick> video_for;
  toml::table overrides;  // [job...]: applied to every variant
  std::vector<GridAxis> grid;
  std::vector<RandomAxis> random;
  long samples = 0;  // 0: no random axes
  std::uint64_t seed = 1;
  SamplingMethod method = SamplingMethod::latin_hypercube;
  // The random axes' values, drawn once: [axis][sample].
  std::vector<std::vector<double>> draws;

  std::size_t variant_count() const;
  // Variant i's values, grid axes first (the last axis fastest), then the random ones.
  std::vector<std::pair<std::string, double>> values(std::size_t i) const;
  // Variant i as a job file's text (the base with the overrides and the values).
  std::string variant_text(std::size_t i) const;
};

// The study with every default spelt out, its grid axes as values, its base job named
// "base.toml" (the study folder holds a copy): parsing it beside that copy gives the same variants.
std::string resolved_study_toml(const Study& study);

// The default summary columns when a study names none.
const std::vector<std::string>& default_study_metrics();

// Parses and validates a study file; `text` is the file's bytes, `path` where it is (the base
// job is relative to it). Every problem at once, each "FILE:LINE:COL: KEY: ...".
// `plugin_dirs`: as a job's (JobContext), for every variant.
tl::expected<Study, JobError> parse_study(
    std::string_view text, const std::filesystem::path& path,
    const std::optional<std::vector<std::filesystem::path>>& plugin_dirs = std::nullopt);

// Where the variants' relative paths start: the base job's folder (the current one for the
// embedded paper job).
JobContext study_job_context(const Study& study);

// Variant i as a validated job, or the job validator's problems.
tl::expected<Job, JobError> variant_job(const Study& study, std::size_t i);

// Φ⁻¹(p) to about 1e-15 (Acklam's rational approximation and one Halley step).
double inverse_normal_cdf(double p);

}  // namespace boomsim::server

namespace boomsim {

template <>
struct EnumNames<server::Distribution> {
  static constexpr std::array<std::pair<server::Distribution, const char*>, 3> names = {{
      {server::Distribution::uniform, "uniform"},
      {server::Distribution::normal, "normal"},
      {server::Distribution::lognormal, "lognormal"},
  }};
};

template <>
struct EnumNames<server::SamplingMethod> {
  static constexpr std::array<std::pair<server::SamplingMethod, const char*>, 2> names = {{
      {server::SamplingMethod::monte_carlo, "monte-carlo"},
      {server::SamplingMethod::latin_hypercube, "latin-hypercube"},
  }};
};

}  // namespace boomsim
