// A study's figures (see study_figures.h), built as PlotSpecs and drawn by the Plotter.
#include "render/study_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/plot.h"

namespace boomsim::render {
namespace {

// MathGL reads '_' as a subscript: names are shown with spaces.
std::string shown(const std::string& name) {
  std::string out = name;
  std::replace(out.begin(), out.end(), '_', ' ');
  return out;
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The finite values of metric m, and how many variants have none.
std::vector<double> finite_column(const StudyFigureData& d, std::size_t m, std::size_t& without) {
  std::vector<double> out;
  without = 0;
  for (const auto& r : d.results) {
    if (std::isfinite(r[m]))
      out.push_back(r[m]);
    else
      ++without;
  }
  return out;
}

std::string without_text(std::size_t without) {
  return without ? " (" + std::to_string(without) + " without a number)" : std::string();
}

PlotSpec against(const StudyFigureData& d, std::size_t m, std::size_t k, bool line) {
  PlotSpec p;
  p.x.label = shown(d.keys[k]);
  p.y.label = shown(d.metrics[m]);
  Curve c;
  c.color = palette()[0];
  c.marker = 'o';
  c.line = line;
  std::vector<std::pair<double, double>> points;
  std::size_t without = 0;
  for (std::size_t i = 0; i < d.results.size(); ++i) {
    if (std::isfinite(d.results[i][m]))
      points.push_back({d.values[i][k], d.results[i][m]});
    else
      ++without;
  }
  std::sort(points.begin(), points.end());
  for (const auto& [x, y] : points) {
    c.x.push_back(x);
    c.y.push_back(y);
  }
  p.curves.push_back(c);
  p.title = shown(d.metrics[m]) + " against " + shown(d.keys[k]) + without_text(without);
  return p;
}

PlotSpec heatmap(const StudyFigureData& d, std::size_t m) {
  PlotSpec p;
  Heatmap h;
  // Rows: the first grid axis; columns: the second (the faster one in variant order).
  for (double v : d.grid_values[1]) h.x_ticks.push_back(number_text(v));
  for (double v : d.grid_values[0]) h.y_ticks.push_back(number_text(v));
  const std::size_t cols = d.grid_values[1].size();
  h.z.assign(d.grid_values[0].size(), std::vector<double>(cols, NAN));
  for (std::size_t i = 0; i < d.results.size(); ++i) h.z[i / cols][i % cols] = d.results[i][m];
  h.missing = "none";
  p.heatmap = h;
  p.x.label = shown(d.keys[1]);
  p.y.label = shown(d.keys[0]);
  p.title = shown(d.metrics[m]);
  return p;
}

PlotSpec histogram(const StudyFigureData& d, std::size_t m) {
  std::size_t without = 0;
  const std::vector<double> x = finite_column(d, m, without);
  PlotSpec p;
  p.x.label = shown(d.metrics[m]);
  p.y.label = "variants";
  p.title =
      shown(d.metrics[m]) + ": " + std::to_string(x.size()) + " variants" + without_text(without);
  const auto [lo_it, hi_it] = std::minmax_element(x.begin(), x.end());
  const double lo = *lo_it, hi = *hi_it;
  const std::size_t bins = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::lround(std::sqrt(static_cast<double>(x.size())))), 5, 40);
  // All equal: one bin a unit wide around them.
  const double start = hi > lo ? lo : lo - 0.5;
  const double width = hi > lo ? (hi - lo) / bins : 1.0 / bins;
  std::vector<double> count(bins, 0);
  for (double v : x) count[std::min(bins - 1, static_cast<std::size_t>((v - start) / width))] += 1;
  // The outline of the bars.
  Curve c;
  c.color = palette()[0];
  c.x.push_back(start);
  c.y.push_back(0);
  for (std::size_t b = 0; b < bins; ++b) {
    c.x.insert(c.x.end(), {start + b * width, start + (b + 1) * width});
    c.y.insert(c.y.end(), {count[b], count[b]});
  }
  c.x.push_back(start + bins * width);
  c.y.push_back(0);
  p.curves.push_back(c);
  return p;
}

PlotSpec cdf(const StudyFigureData& d, std::size_t m) {
  std::size_t without = 0;
  std::vector<double> x = finite_column(d, m, without);
  std::sort(x.begin(), x.end());
  PlotSpec p;
  p.x.label = shown(d.metrics[m]);
  p.y.label = "fraction of variants at or below";
  p.title = "empirical CDF of " + shown(d.metrics[m]) + without_text(without);
  Curve c;
  c.color = palette()[0];
  // Over all variants: those without a number never arrive, the curve ends below 1.
  const double n = static_cast<double>(d.results.size());
  double f = 0;
  for (double v : x) {
    c.x.push_back(v);
    c.y.push_back(f);
    f += 1 / n;
    c.x.push_back(v);
    c.y.push_back(f);
  }
  p.curves.push_back(c);
  return p;
}

}  // namespace

tl::expected<std::vector<DrawnFigure>, std::string> draw_study_figures(const StudyFigureData& d,
                                                                       const FigureSink& sink) {
  std::vector<std::pair<std::string, PlotSpec>> plots;
  for (std::size_t m = 0; m < d.metrics.size(); ++m) {
    std::size_t without = 0;
    if (finite_column(d, m, without).empty()) continue;  // nothing to draw
    const std::string metric = d.metrics[m];
    if (!d.random && d.grid_axes == 1) {
      plots.push_back({study_figure_slug(metric + "_vs_" + d.keys[0]), against(d, m, 0, true)});
    } else if (!d.random && d.grid_axes == 2) {
      plots.push_back({study_figure_slug(metric + "_heatmap"), heatmap(d, m)});
    } else {
      if (d.random) {
        plots.push_back({study_figure_slug(metric + "_histogram"), histogram(d, m)});
        plots.push_back({study_figure_slug(metric + "_cdf"), cdf(d, m)});
      }
      for (std::size_t k = 0; k < d.keys.size(); ++k)
        plots.push_back({study_figure_slug(metric + "_vs_" + d.keys[k]), against(d, m, k, false)});
    }
  }
  Plotter curves(d.spec.canvas);
  std::optional<Plotter> cells;  // heatmaps keep their tick labels on their own graph
  std::vector<DrawnFigure> drawn;
  for (const auto& [name, plot] : plots) {
    Plotter& plotter = plot.heatmap ? (cells ? *cells : cells.emplace(d.spec.canvas)) : curves;
    DrawnFigure figure{name, plotter.draw(plot)};
    if (auto stored = plotter.store(plot, name, d.spec.formats, sink); !stored)
      return tl::unexpected(stored.error());
    drawn.push_back(figure);
  }
  return drawn;
}

}  // namespace boomsim::render
