// The Bode figures of linear systems (`boomsim linearize`): for each system and each input, the
// magnitude (dB) and the phase (degrees, unwrapped) of every output against frequency on a log
// axis, as bode_<system>_<input>_magnitude and _phase (.png / .svg). An output whose response
// to the input is nil (below 1e-9 of the largest) is left out of that input's figures.
#pragma once

#include <vector>

#include <tl/expected.hpp>

#include "render/bode_figure_spec.h"

namespace boomsim::render {

tl::expected<std::vector<DrawnFigure>, std::string> draw_bode_figures(const BodeFigureData& data,
                                                                      const FigureSink& sink);

}  // namespace boomsim::render
