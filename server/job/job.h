// The job-file language (TOML): parsing, validation with source positions, and the resolved
// job written back out with every default filled in.
#pragma once

#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <tl/expected.hpp>

#include "render/figure_spec.h"
#include "render/video_spec.h"
#include "server/base/text.h"
#include "server/job/outputs.h"
#include "sim/simulate.h"

namespace boomsim::server {

struct Job {
  std::string name = "paper";
  sim::Scenario scenario;
  render::FigureSpec figures;
  render::VideoSpec video;
  // What `run` writes, in the order the job lists them.
  std::vector<Output> outputs{kEveryOutput.begin(), kEveryOutput.end()};
  // [csv] columns: what trajectory.csv adds after its own columns, in this order.
  std::vector<DerivedColumn> csv_columns;

  bool makes(Output output) const {
    return std::find(outputs.begin(), outputs.end(), output) != outputs.end();
  }
  bool operator==(const Job&) const = default;
};

// Every problem found in a job file, each "FILE:LINE:COLUMN: KEY: what is wrong; what is accepted".
struct JobError {
  std::vector<std::string> problems;
  std::string message() const;  // the problems, one per line
};

// Hard limits that keep a job from asking for absurd memory or time.
inline constexpr std::size_t kMaxSamples = 2'000'000;
inline constexpr long kMaxSteps = 20'000'000;  // simulation.max_steps: steps.csv has a row each
inline constexpr std::size_t kMaxJobFileBytes = 1 << 20;
inline constexpr long kMaxVideoFrames = 36'000;  // 20 minutes at 30 fps
inline constexpr std::size_t kMaxStills = 64;

// parse_job refuses a job whose own outputs include a video of more than kMaxVideoFrames frames;
// `boomsim run --only video` can ask for the video of a job whose outputs leave it out, and
// checks this. Empty when the video is within kMaxVideoFrames.
std::optional<std::string> video_too_long(const Job& job);

// What a server allows a job (boomsimd's config); a job over them is REJECTED before it runs.
struct JobLimits {
  double max_duration = 3600;  // simulated seconds
  long max_pixels = 3840L * 2160;
  int max_fps = 120;
  long max_frames = 36000;
  long max_steps = 2'000'000;  // simulation.max_steps: bounds steps.csv and the run's memory

  bool operator==(const JobLimits&) const = default;
};

// The first limit `job` is over, said as "KEY ... is over this server's limit of ..."; the video
// limits bind only a job that makes the video.
std::optional<std::string> over_limits(const Job& job, const JobLimits& limits);

// Where a job's relative paths start (its file's folder: controller.library) and, under a
// server, the only folders a controller plug-in may come from (boomsimd's plugin_dirs).
struct JobContext {
  std::filesystem::path folder;                                   // empty: the current folder
  std::optional<std::vector<std::filesystem::path>> plugin_dirs;  // none: any library
};

tl::expected<Job, JobError> parse_job(std::string_view text, std::string_view source_name,
                                      const JobContext& context = {});

// The embedded default job: the paper's Section IV, every value a default.
std::string_view default_job_text();
// What names it where a file's path would be.
inline constexpr std::string_view default_job_source() {
  return "(embedded paper job)";
}

// The job as TOML with every field present (defaults filled in); parse_job of it gives `job` back.
std::string resolved_job_toml(const Job& job);

}  // namespace boomsim::server
