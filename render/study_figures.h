// A study's figures, drawn like the paper's: the heatmaps the data give (a metric over two grid
// axes, reduced over the others, with a colour bar and the cells where an expectation holds
// outlined: heatmap_<...>); one grid axis, each metric against the value; random axes, a
// histogram and an empirical CDF per metric and each metric against each varied key (also for
// more than two grid axes: the points jittered along x, an expectation's bounds dashed across).
// Axis titles are the keys' and metrics' readable titles, the dotted paths in small type under
// the title. Files go to the sink as NAME.png / .svg.
#pragma once

#include <vector>

#include <tl/expected.hpp>

#include "render/study_figure_spec.h"

namespace boomsim::render {

tl::expected<std::vector<DrawnFigure>, std::string> draw_study_figures(const StudyFigureData& data,
                                                                       const FigureSink& sink);

}  // namespace boomsim::render
