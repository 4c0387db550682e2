// report.html: one self-contained page (inline CSS, figures inlined as data URIs) that tells a
// person what was simulated, whether the controller did its job, and whether to trust the numbers.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <tl/expected.hpp>

#include "server/job/job.h"
#include "server/outputs/metrics.h"

namespace boomsim::server {

struct ReportRun {
  std::string label;
  Job job;
  nlohmann::json metrics;
  nlohmann::json provenance;  // manifest.json without its file list
};

// Text for HTML, a file's bytes as base64 (data URIs), and the reports' one style sheet.
std::string html_escape(const std::string& s);
std::string base64(std::string_view bytes);
const char* report_style();

// How every number is printed in the report (tests read the page with the same rule).
std::string format_metric(double v);

// One run: its own report. Several: side by side, differences against the first run.
// Figures are read from `figure_folder` (PNG preferred, else SVG) and inlined; a video.mp4 there
// is linked with its first still as poster. A figure file that is there but cannot be read (or is
// a link, or not a regular file) is an error naming it; a figure not drawn is left out.
tl::expected<std::string, std::string> render_report(const std::vector<ReportRun>& runs,
                                                     const std::filesystem::path& figure_folder,
                                                     const std::vector<std::string>& figure_names);

}  // namespace boomsim::server
