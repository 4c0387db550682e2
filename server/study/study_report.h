// What a study shows: DIR/figures/ (PNG and SVG, drawn by the render module) and DIR/report.html
// (self-contained: axes and counts, best and worst variant per metric linked to their folders,
// rank correlations, the figures, the videos of video_for, the summary table), both from
// DIR/summary.json; and the extra videos that video_for asks for.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "server/study/study_check.h"
#include "server/study/study_run.h"

namespace boomsim::server {

// Spearman's rank correlation of x and y (ties share their mean rank); NaN with fewer than 3
// pairs or a constant side.
double spearman(const std::vector<double>& x, const std::vector<double>& y);

// The variant a video_for pick names, from DIR/summary.json ("best:M" the smallest number of M
// over completed variants, "worst:M" the largest, M read from each variant's metrics.json when it
// is not a summary column); nullopt when none has a number, an error when a completed variant's
// metrics.json cannot be read.
tl::expected<std::optional<std::size_t>, std::string> resolve_pick(const StudyFolder& folder,
                                                                   const VideoPick& pick);

// Renders the video (and stills) of each pick into its variant's folder: the variant is run again
// with its outputs and the video, and published whole. A variant that has its video is left.
tl::expected<void, std::string> render_study_videos(const StudyFolder& folder);

// The expectations a report shows: the file's name and the check of the study against it.
struct ReportExpectations {
  std::string source;
  StudyCheck check;
};

// DIR/figures/ and DIR/report.html. Without the render module the report has no figures and
// says why. With two grid axes or more, per metric and pair of grid axes a heatmap of its
// largest and smallest value over the other axes (heatmap_<metric>_<a>_<b>_{max,min}; with two
// axes and one variant a cell, the one heatmap study_<metric>_heatmap); with `expect`, the cells
// where each condition on the metric holds for every value of the other axes outlined, its
// bounds drawn across the scatter plots, and who passes listed.
tl::expected<void, std::string> write_study_report(const StudyFolder& folder,
                                                   const ReportExpectations* expect = nullptr);

}  // namespace boomsim::server
