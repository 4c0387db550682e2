// What a study's figures are drawn from (passed to the render module; plain data, no drawing).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "render/figure_spec.h"

namespace boomsim::render {

struct StudyFigureData {
  std::string study;
  std::vector<std::string> keys;                 // the varied job keys, grid axes first
  std::size_t grid_axes = 0;                     // keys[0 .. grid_axes) are grid axes
  bool random = false;                           // the other keys are random axes
  std::vector<std::vector<double>> grid_values;  // each grid axis's values, in its order
  std::vector<std::string> metrics;
  std::vector<std::vector<double>> values;   // [variant][key]
  std::vector<std::vector<double>> results;  // [variant][metric]; NaN: no number
  FigureSpec spec;                           // formats and canvas
};

// A study figure's file stem: "study_" + what it shows, dots of keys and metrics as '-'.
std::string study_figure_slug(const std::string& name);

}  // namespace boomsim::render
