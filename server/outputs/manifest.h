// manifest.json: what was run (version, commit, job hash, resolved job, library versions, host,
// times per stage, solver statistics) and what came out (every file, its size and SHA-256).
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <tl/expected.hpp>

#include "server/job/job.h"
#include "server/job/warnings.h"

namespace boomsim::server {

std::string sha256_hex(std::string_view bytes);
// "2026-12-16T16:38:44.123Z"
std::string iso_utc(std::chrono::system_clock::time_point t);
tl::expected<std::string, std::string> sha256_file(const std::filesystem::path& path);

struct StageTiming {
  std::string stage;
  double seconds;
};

// What the video stage used, when it ran.
struct VideoRecord {
  std::string encoder;
  std::string gl_version;
  std::string gl_renderer;
  std::string assets;  // the folder the meshes came from
  long frames = 0;
  double exaggeration = 1;
  bool auto_speed = false;
  std::vector<double> frame_times;  // the simulated time of each frame (recorded with auto speed)
  double slowest = 1, fastest = 1;  // the clock's speed factors
};

struct RunRecord {
  std::string job_source;  // the job file's path, or "(embedded paper job)"
  std::string job_text;    // its bytes, hashed
  Job job;
  std::chrono::system_clock::time_point started;
  std::chrono::system_clock::time_point finished;
  std::vector<StageTiming> stages;
  sim::SolverStatistics solver;
  sim::MethodUsed method;         // what integrated the run (the job's method, or auto's pick)
  sim::EnvelopeOutcome envelope;  // the limits crossed, and whether they ended the run
  std::optional<VideoRecord> video;
  std::vector<JobWarning> warnings;  // the job's (server/job/warnings.h)
};

// Everything but the file list (what the report shows as provenance).
nlohmann::json manifest_header(const RunRecord& run);
// Adds every regular file of `folder` (not manifest.json, not temp files) with size and SHA-256.
tl::expected<void, std::string> add_output_files(nlohmann::json& manifest,
                                                 const std::filesystem::path& folder);

}  // namespace boomsim::server
