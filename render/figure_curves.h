// What the figure builders share (figures.cc, hydraulic_figures.cc): a scalar of the samples as a
// curve against time, legend text for one run among several, the runs' time span.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/figure_spec.h"
#include "render/plot.h"

namespace boomsim::render {

using FigureBuilder = std::function<PlotSpec(const std::vector<FigureRun>&)>;

inline constexpr const char* kTimeAxis = "time t [s]";
inline constexpr const char* kReferenceColor = "000000";

// A curve of one scalar of the samples against time.
template <class F>
Curve time_curve(const sim::Trajectory& traj, F value) {
  Curve c;
  c.x.reserve(traj.samples.size());
  c.y.reserve(traj.samples.size());
  for (const sim::Sample& s : traj.samples) {
    c.x.push_back(s.t);
    c.y.push_back(value(s));
  }
  return c;
}

// Legend text: the quantity alone for one run, "quantity (run)" for several.
inline std::string run_label(const std::vector<FigureRun>& runs, std::size_t i,
                             const std::string& quantity) {
  return runs.size() == 1 ? quantity : quantity + " (" + runs[i].label + ")";
}

// The first and last sample time over all runs (nothing when no run has two distinct times).
inline std::optional<std::pair<double, double>> run_time_span(const std::vector<FigureRun>& runs) {
  double first = std::numeric_limits<double>::infinity(), last = -first;
  for (const FigureRun& run : runs) {
    if (run.trajectory->samples.empty()) continue;
    first = std::min(first, run.trajectory->samples.front().t);
    last = std::max(last, run.trajectory->samples.back().t);
  }
  if (!(first < last)) return std::nullopt;
  return std::pair{first, last};
}

}  // namespace boomsim::render
