// A study's figures, drawn like the paper's: one grid axis, each metric against the value; two
// grid axes, a heatmap per metric with the values in the cells; random axes, a histogram and
// an empirical CDF per metric and each metric against each varied key (also for more than two
// grid axes). Files go to the sink as study_<...>.png / .svg.
#pragma once

#include <vector>

#include <tl/expected.hpp>

#include "render/study_figure_spec.h"

namespace boomsim::render {

tl::expected<std::vector<DrawnFigure>, std::string> draw_study_figures(const StudyFigureData& data,
                                                                       const FigureSink& sink);

}  // namespace boomsim::render
