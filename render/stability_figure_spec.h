// What `boomsim stability`'s figure is drawn from (passed to the render module; plain data).
#pragma once

#include "render/figure_spec.h"
#include "sim/stability_cases.h"

namespace boomsim::render {

struct StabilityFigureData {
  const sim::StabilityStudy* study = nullptr;
  double limit = 0;  // envelope.min_stability_margin, drawn where not 0
  FigureSpec spec;   // formats and canvas
};

}  // namespace boomsim::render
