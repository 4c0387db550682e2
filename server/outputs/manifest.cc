// SHA-256 through OpenSSL's EVP interface; versions from the libraries' own headers.
#include "server/outputs/manifest.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <numbers>

#include <mgl2/config.h>
#include <openssl/evp.h>
#include <sundials/sundials_config.h>
#include <toml++/impl/version.h>
#include <unistd.h>
#include <Eigen/Core>
#include <opencv2/core/version.hpp>

#include "server/base/drawing_memory.h"
#include "server/outputs/envelope.h"
#include "server/outputs/frequencies.h"
#include "server/outputs/warnings_report.h"
#include "sim/cantilever_modes.h"
#include "sim/version.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string hex(const unsigned char* data, unsigned n) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < n; ++i) out += {digits[data[i] >> 4], digits[data[i] & 15]};
  return out;
}

// The reference's input shaper: its impulses and the delay it adds to the move; null if none.
json shaper_json(const sim::Reference& r) {
  const sim::Shaping* s = r.shaping();
  if (!s || s->shaper == sim::Shaper::none) return nullptr;
  json impulses = json::array();
  const auto list = sim::shaper_impulses(s->shaper, s->frequency, s->damping);
  for (const sim::ShaperImpulse& i : list) impulses.push_back({{"t", i.t}, {"amplitude", i.a}});
  return {{"kind", sim::to_string(s->shaper)},
          {"frequency_hz", s->frequency},
          {"damping", s->damping},
          {"impulses", impulses},
          {"delay", list.back().t}};
}

// The video's record; with speed = "auto" the time of every frame and the clock's range.
json video_json(const VideoRecord& v) {
  json out = {{"frames", v.frames},
              {"exaggeration", v.exaggeration},
              {"drawn_straight", v.exaggeration == 0},
              {"assets", v.assets}};
  if (v.auto_speed) {
    out["speed"] = "auto";
    out["frame_times"] = v.frame_times;
    out["slowest"] = v.slowest;
    out["fastest"] = v.fastest;
  }
  return out;
}

}  // namespace

std::string iso_utc(std::chrono::system_clock::time_point t) {
  const std::time_t seconds = std::chrono::system_clock::to_time_t(t);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buf[80];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

std::string sha256_hex(std::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned length = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr);
  return hex(digest, length);
}

tl::expected<std::string, std::string> sha256_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected("cannot read " + path.string());
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    EVP_DigestUpdate(ctx, buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned length = 0;
  EVP_DigestFinal_ex(ctx, digest, &length);
  EVP_MD_CTX_free(ctx);
  return hex(digest, length);
}

// What the envelope did: whether it stopped the run, and each limit crossed as one line.
static json envelope_record(const sim::EnvelopeOutcome& e) {
  json violations = json::array();
  for (const sim::EnvelopeViolation& v : e.violations) violations.push_back(violation_line(v));
  return {{"stopped", e.stopped},
          {"stopped_at", e.stopped ? json(e.stopped_at) : json(nullptr)},
          {"violations", violations}};
}

// A plug-in controller: its library, the library's SHA-256 and its parameters (a host law: its
// name); null for a built-in law.
static json plugin_json(const sim::ControllerSettings& c) {
  if (c.kind != sim::ControllerKind::plugin) return nullptr;
  if (c.plugin.host)
    return {{"host_law", c.plugin.host->name}, {"step_timeout", c.plugin.step_timeout}};
  json parameters = json::object();
  for (const auto& [name, value] : c.plugin.parameters) parameters[name] = value;
  return {{"library", c.plugin.library},
          {"sha256", c.plugin.sha256},
          {"parameters", parameters},
          {"step_timeout", c.plugin.step_timeout}};
}

// frequencies_json, and for clamped-free booms with payload steps each step's cantilever modes:
// the plant goes on in the modes of the new tip masses (its modal coordinates carried into them,
// sim::carry_modal_state), which the initial load's table does not show.
static json frequencies_with_payload_steps(const sim::Scenario& s) {
  json out = frequencies_json(s);
  if (s.vehicle.modes != sim::ModeFamily::clamped_free || s.disturbance.payload_steps.empty())
    return out;
  json steps = json::array();
  sim::VehicleParameters p = s.vehicle;
  for (const sim::PayloadStep& step : s.disturbance.payload_steps) {
    p.load = step.load;
    json row = {{"t", step.time}, {"load", step.load}};
    for (int j = 1; j <= 2; ++j) {
      const sim::CantileverBoom b = sim::cantilever_boom(p, j);
      row["boom" + std::to_string(j)] = {{"tip_mass", b.tip_mass},
                                         {"f1_hz", b.frequency[0] / (2 * std::numbers::pi)},
                                         {"f2_hz", b.frequency[1] / (2 * std::numbers::pi)}};
    }
    steps.push_back(row);
  }
  out["cantilever"]["after_payload_steps"] = {
      {"what",
       "from each payload step on, the plant bends in the cantilever modes of the new tip masses; "
       "the modal coordinates are carried into them with each boom's tip deflection kept and the "
       "shape fitted by least squares"},
      {"steps", steps}};
  return out;
}

json manifest_header(const RunRecord& run) {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  json stages = json::object();
  double total = 0;
  for (const StageTiming& s : run.stages) {
    stages[s.stage] = s.seconds;
    total += s.seconds;
  }
  const sim::SolverStatistics& st = run.solver;
  return {
      {"boomsim",
       {{"version", build_info().version},
        {"commit", build_info().commit},
        {"tree_clean", build_info().tree_clean}}},
      {"job",
       {{"name", run.job.name},
        {"source", run.job_source},
        {"sha256", sha256_hex(run.job_text)},
        {"resolved", resolved_job_toml(run.job)}}},
      {"libraries",
       {{"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                      "." + std::to_string(EIGEN_MINOR_VERSION)},
        {"sundials", SUNDIALS_VERSION},
        {"opencv", CV_VERSION},
        {"mathgl", std::to_string(MGL_VER_MAJOR) + "." + std::to_string(MGL_VER_MINOR)},
        {"tomlplusplus", std::to_string(TOML_LIB_MAJOR) + "." + std::to_string(TOML_LIB_MINOR) +
                             "." + std::to_string(TOML_LIB_PATCH)},
        {"ffmpeg_encoder", run.video ? nlohmann::json(run.video->encoder) : nullptr},
        {"gl_version", run.video ? nlohmann::json(run.video->gl_version) : nullptr},
        {"gl_renderer", run.video ? nlohmann::json(run.video->gl_renderer) : nullptr}}},
      {"video", run.video ? video_json(*run.video) : nlohmann::json(nullptr)},
      {"shaper", shaper_json(run.job.scenario.reference)},
      {"controller_plugin", plugin_json(run.job.scenario.controller)},
      {"frequencies", frequencies_with_payload_steps(run.job.scenario)},
      {"ended", run_ended(run.envelope)},
      {"envelope", envelope_record(run.envelope)},
      {"warnings", warnings_json(run.warnings)},
      {"host", host},
      // The malloc settings the run had (the drawing commands set them: server/base/
      // drawing_memory.h); null where none.
      {"glibc_tunables", glibc_tunables_in_effect() ? nlohmann::json(*glibc_tunables_in_effect())
                                                    : nlohmann::json(nullptr)},
      {"started", iso_utc(run.started)},
      {"finished", iso_utc(run.finished)},
      {"wall_seconds", {{"stages", stages}, {"total", total}}},
      {"solver",
       {{"method", sim::to_string(run.job.scenario.solver.method)},
        {"method_used", sim::to_string(run.method.method)},
        {"method_reason", run.method.reason},
        {"max_order", run.method.method == sim::IntegrationMethod::erk
                          ? nlohmann::json(nullptr)
                          : nlohmann::json(run.method.max_order)},
        {"erk_table", run.method.method == sim::IntegrationMethod::erk
                          ? nlohmann::json(sim::to_string(run.method.erk_table))
                          : nlohmann::json(nullptr)},
        {"rtol", run.job.scenario.solver.rtol},
        {"atol", run.job.scenario.solver.atol},
        {"steps", st.steps},
        {"rhs_evals", st.rhs_evals},
        {"jacobian_evals", st.jacobian_evals},
        {"jacobian_rhs_evals", st.jacobian_rhs_evals},
        {"linear_setups", st.linear_setups},
        {"error_test_fails", st.error_test_fails},
        {"nonlinear_iters", st.nonlinear_iters},
        {"nonlinear_conv_fails", st.nonlinear_conv_fails},
        {"last_step", st.last_step},
        {"restarts", st.restarts},
        {"controller_ticks", st.controller_ticks},
        {"wall_seconds", st.wall_seconds}}},
  };
}

tl::expected<void, std::string> add_output_files(json& manifest, const fs::path& folder) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || name == "manifest.json" ||
        name.find(".tmp.") != std::string::npos) {
      continue;
    }
    files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  json list = json::array();
  for (const fs::path& f : files) {
    auto digest = sha256_file(f);
    if (!digest) return tl::unexpected(digest.error());
    list.push_back(
        {{"name", f.filename().string()}, {"bytes", fs::file_size(f)}, {"sha256", *digest}});
  }
  manifest["outputs"] = list;
  return {};
}

}  // namespace boomsim::server
