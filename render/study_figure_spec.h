// What a study's figures are drawn from (passed to the render module; plain data, no drawing).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "render/figure_spec.h"

namespace boomsim::render {

// A heatmap the study's server side computed: a metric over two grid axes (reduced over the
// others: its largest or smallest value per cell), the cells where an expectation holds for every
// value of the other axes outlined.
struct StudyHeatmap {
  std::string name;                           // the file stem: heatmap_<metric>_<axisA>_<axisB>_max
  std::string title;                          // the metric's words and what the cells show
  std::string subtitle;                       // small type under the title: the dotted paths
  std::string value_label;                    // the colour bar's: the metric's name and unit
  std::string x_label, y_label;               // the axes' keys, meanings and units
  std::vector<std::string> x_ticks, y_ticks;  // the axes' values (columns: axis b, rows: a)
  std::vector<std::vector<double>> z;         // [row][column]; NaN: no number
  std::vector<std::vector<bool>> outline;     // [row][column]; empty: nothing outlined
  std::vector<std::vector<std::size_t>> counts;  // variants per cell, shown; empty: not shown
};

struct StudyFigureData {
  std::string study;
  std::vector<std::string> keys;                 // the varied job keys, grid axes first
  std::size_t grid_axes = 0;                     // keys[0 .. grid_axes) are grid axes
  bool random = false;                           // the other keys are random axes
  std::vector<std::vector<double>> grid_values;  // each grid axis's values, in its order
  std::vector<std::string> metrics;
  // What the figures call them ("controller.c1: backstepping gains [1/s]", "platform path
  // cross-track, max |·| [m]"), one per key and per metric; empty: the keys and metrics as named.
  std::vector<std::string> key_titles, metric_titles;
  // Per metric, the bounds an expectation puts on it: a line across its scatter plots.
  std::vector<std::vector<double>> thresholds;
  std::vector<StudyHeatmap> heatmaps;        // drawn as given, before the figures per metric
  std::vector<std::vector<double>> values;   // [variant][key]
  std::vector<std::vector<double>> results;  // [variant][metric]; NaN: no number
  FigureSpec spec;                           // formats and canvas
};

// A study figure's file stem: "study_" + what it shows, dots of keys and metrics as '-'.
std::string study_figure_slug(const std::string& name);

}  // namespace boomsim::render
