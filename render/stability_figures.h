// `boomsim stability`'s figure: stability_margin, each load case's margin along the reference
// with zero (a pad lifts) and the envelope's limit marked, the worst pose of each case marked.
#pragma once

#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "render/stability_figure_spec.h"

namespace boomsim::render {

tl::expected<std::vector<DrawnFigure>, std::string> draw_stability_figures(
    const StabilityFigureData& data, const FigureSink& sink);

}  // namespace boomsim::render
