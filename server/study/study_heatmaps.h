// A study's heatmaps: per metric and pair of axes, its worst (largest) and best (smallest) value
// over the axes the heatmap leaves out, the cells where an expectation's conditions hold for
// every value of those axes outlined. Grid axes by their values; random axes binned (equal bins
// over the drawn range), each cell showing how many variants it holds.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "render/study_figure_spec.h"
#include "server/study/study_check.h"

namespace boomsim::server {

// The bins of a random axis on a heatmap: about the cube root of the samples, 2 to 8.
std::size_t random_axis_bins(std::size_t samples);

// The heatmaps of `metrics` ([variant][metric] in `results`, NaN: no number): with two grid
// axes and no random one, one heatmap a metric (study_<metric>_heatmap, a cell a variant);
// with more axes (grid and random), two per pair (heatmap_<metric>_<a>_<b>_max and _min).
// `check`: the expectations whose conditions outline the cells (null: none).
std::vector<render::StudyHeatmap> study_heatmaps(const Study& study,
                                                 const std::vector<std::string>& metrics,
                                                 const std::vector<std::vector<double>>& results,
                                                 const StudyCheck* check);

}  // namespace boomsim::server
