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

// A title short enough for an axis: a long one (the figure's title says it whole) as its unit.
std::string axis_title(const std::string& title) {
  constexpr std::size_t kLongest = 44;
  if (title.size() <= kLongest) return title;
  const std::size_t open = title.rfind(" [");
  return open != std::string::npos && title.back() == ']' ? "value" + title.substr(open)
                                                          : title.substr(0, kLongest) + "...";
}

// A dotted path as it is written, in MathGL's TeX ('_' escaped).
std::string literal(const std::string& path) {
  std::string out;
  for (char c : path) out += c == '_' ? std::string("\\_") : std::string(1, c);
  return out;
}

// A key's and a metric's title on the figures: the readable one the data give, else the name.
std::string key_shown(const StudyFigureData& d, std::size_t k) {
  return shown(k < d.key_titles.size() ? d.key_titles[k] : d.keys[k]);
}
std::string metric_shown(const StudyFigureData& d, std::size_t m) {
  return shown(m < d.metric_titles.size() ? d.metric_titles[m] : d.metrics[m]);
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

// Where the points of many variants share an x (a grid axis among others, or ties), each is
// moved by up to a quarter of the smallest gap between distinct x, by its index (the same
// picture every time): a strip of dots instead of one.
std::vector<double> jittered(const std::vector<std::pair<double, double>>& points) {
  std::vector<double> xs;
  for (const auto& [x, y] : points) xs.push_back(x);
  std::vector<double> distinct = xs;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (distinct.size() == xs.size()) return xs;  // no x is shared
  double gap = distinct.size() > 1 ? INFINITY : 1.0;
  for (std::size_t k = 1; k < distinct.size(); ++k)
    gap = std::min(gap, distinct[k] - distinct[k - 1]);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    // A low-discrepancy spread in [-1, 1): the golden ratio's multiples modulo 1.
    const double u = std::fmod(0.6180339887498949 * static_cast<double>(i + 1), 1.0);
    xs[i] += 0.25 * gap * (2 * u - 1);
  }
  return xs;
}

// An expectation's bounds on metric m: dashed lines from `from` to `to` across the plot (along
// x, or along y where the metric is on the x axis), named in the legend beside the data's.
void add_bounds(PlotSpec& p, const StudyFigureData& d, std::size_t m, double from, double to,
                bool metric_on_x) {
  if (m >= d.thresholds.size() || d.thresholds[m].empty() || p.curves.empty()) return;
  p.curves.front().label = "variants";
  for (double t : d.thresholds[m]) {
    Curve bound;
    bound.color = palette()[1];
    bound.dashed = true;
    bound.x = metric_on_x ? std::vector<double>{t, t} : std::vector<double>{from, to};
    bound.y = metric_on_x ? std::vector<double>{from, to} : std::vector<double>{t, t};
    bound.label = "expected bound " + number_text(t);
    p.curves.push_back(bound);
  }
}

PlotSpec against(const StudyFigureData& d, std::size_t m, std::size_t k, bool line) {
  PlotSpec p;
  p.x.label = key_shown(d, k);
  p.y.label = axis_title(metric_shown(d, m));
  p.subtitle = literal(d.metrics[m] + " against " + d.keys[k]);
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
  c.x = line ? std::vector<double>() : jittered(points);
  for (const auto& [x, y] : points) {
    if (line) c.x.push_back(x);
    c.y.push_back(y);
  }
  p.curves.push_back(c);
  if (!c.x.empty()) {
    const auto [lo, hi] = std::minmax_element(c.x.begin(), c.x.end());
    add_bounds(p, d, m, *lo, *hi, false);
  }
  p.title = metric_shown(d, m) + without_text(without);
  return p;
}

PlotSpec heatmap(const StudyHeatmap& s) {
  PlotSpec p;
  Heatmap h;
  h.x_ticks = s.x_ticks;
  h.y_ticks = s.y_ticks;
  h.z = s.z;
  h.missing = "none";
  h.value_label = shown(s.value_label);  // the bar spans the plot's height: room for it whole
  h.outline = s.outline;
  h.counts = s.counts;
  p.heatmap = h;
  p.x.label = shown(s.x_label);
  p.y.label = shown(s.y_label);
  p.title = shown(s.title);
  p.subtitle = literal(s.subtitle);
  return p;
}

PlotSpec histogram(const StudyFigureData& d, std::size_t m) {
  std::size_t without = 0;
  const std::vector<double> x = finite_column(d, m, without);
  PlotSpec p;
  p.x.label = axis_title(metric_shown(d, m));
  p.y.label = "variants";
  p.subtitle = literal(d.metrics[m]);
  p.title =
      metric_shown(d, m) + ": " + std::to_string(x.size()) + " variants" + without_text(without);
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
  add_bounds(p, d, m, 0, *std::max_element(count.begin(), count.end()), true);
  return p;
}

PlotSpec cdf(const StudyFigureData& d, std::size_t m) {
  std::size_t without = 0;
  std::vector<double> x = finite_column(d, m, without);
  std::sort(x.begin(), x.end());
  PlotSpec p;
  p.x.label = axis_title(metric_shown(d, m));
  p.y.label = "fraction of variants at or below";
  p.subtitle = literal(d.metrics[m]);
  p.title = "empirical CDF of " + metric_shown(d, m) + without_text(without);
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
  add_bounds(p, d, m, 0, 1, true);
  return p;
}

}  // namespace

tl::expected<std::vector<DrawnFigure>, std::string> draw_study_figures(const StudyFigureData& d,
                                                                       const FigureSink& sink) {
  std::vector<std::pair<std::string, PlotSpec>> plots;
  for (const StudyHeatmap& h : d.heatmaps) plots.push_back({h.name, heatmap(h)});
  for (std::size_t m = 0; m < d.metrics.size(); ++m) {
    std::size_t without = 0;
    if (finite_column(d, m, without).empty()) continue;  // nothing to draw
    const std::string metric = d.metrics[m];
    if (!d.random && d.grid_axes == 1) {
      plots.push_back({study_figure_slug(metric + "_vs_" + d.keys[0]), against(d, m, 0, true)});
    } else if (!d.random && d.grid_axes == 2) {
      continue;  // the heatmaps the data give
    } else {
      if (d.random) {
        plots.push_back({study_figure_slug(metric + "_histogram"), histogram(d, m)});
        plots.push_back({study_figure_slug(metric + "_cdf"), cdf(d, m)});
      }
      for (std::size_t k = 0; k < d.keys.size(); ++k)
        plots.push_back({study_figure_slug(metric + "_vs_" + d.keys[k]), against(d, m, k, false)});
    }
  }
  Plotter plotter(d.spec);  // one drawing context for all of the report's figures
  std::vector<DrawnFigure> drawn;
  for (const auto& [name, plot] : plots) {
    DrawnFigure figure{name, plotter.draw(plot)};
    if (auto stored = plotter.store(plot, name, d.spec.formats, sink); !stored)
      return tl::unexpected(stored.error());
    drawn.push_back(figure);
  }
  if (auto stored = plotter.stored(); !stored) return tl::unexpected(stored.error());
  return drawn;
}

}  // namespace boomsim::render
