// The figure catalogue drawn: the paper's Figs. 1-6 and the extended sets, from one or more
// trajectories (overlaid, with a legend naming each run). Part of the render module.
#pragma once

#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "render/figure_spec.h"

namespace boomsim::render {

tl::expected<std::vector<DrawnFigure>, std::string> draw_figures(
    const std::vector<FigureRun>& runs, const FigureSpec& spec, const FigureSink& sink,
    const FigureProgress& progress = {});

}  // namespace boomsim::render
