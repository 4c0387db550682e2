// The load cases' margin figure (see stability_figures.h), a PlotSpec drawn by the Plotter.
#include "render/stability_figures.h"

#include "render/plot.h"

namespace boomsim::render {
namespace {

Curve level(const std::vector<sim::StabilityPoint>& points, double y, const std::string& label,
            const std::string& color) {
  Curve c;
  c.x = {points.front().t, points.back().t};
  c.y = {y, y};
  c.label = label;
  c.color = color;
  c.dashed = true;
  return c;
}

PlotSpec margin_plot(const StabilityFigureData& data) {
  const sim::StabilityStudy& study = *data.study;
  PlotSpec s;
  s.title = "Stability margin along the reference: static load cases";
  s.x.label = "time t on the reference [s]";
  s.y.label = "margin = min(R_{rear}, R_{front}) / total weight";
  for (std::size_t k = 0; k < study.cases.size(); ++k) {
    const sim::StabilityCaseResult& result = study.cases[k];
    Curve c;
    for (const sim::StabilityPoint& p : result.points) {
      c.x.push_back(p.t);
      c.y.push_back(p.reactions.margin);
    }
    c.label = result.load_case.name;
    c.color = palette()[k % palette().size()];
    c.style = run_style(k / palette().size());
    Curve worst;  // the case's smallest margin
    worst.x = {result.points[result.worst].t};
    worst.y = {result.points[result.worst].reactions.margin};
    worst.color = c.color;
    worst.marker = 'o';
    worst.line = false;
    s.curves.push_back(std::move(c));
    s.curves.push_back(std::move(worst));
  }
  const auto& points = study.cases.front().points;
  s.curves.push_back(level(points, 0, "0: a pad lifts", "000000"));
  if (data.limit != 0)
    s.curves.push_back(level(points, data.limit, "envelope.min\\_stability\\_margin", "d62728"));
  return s;
}

}  // namespace

tl::expected<std::vector<DrawnFigure>, std::string> draw_stability_figures(
    const StabilityFigureData& data, const FigureSink& sink) {
  if (!data.study || data.study->cases.empty() || data.study->cases.front().points.empty())
    return tl::unexpected(std::string("no load case to draw"));
  Plotter plotter(data.spec);
  const PlotSpec plot = margin_plot(data);
  std::vector<DrawnFigure> drawn = {{"stability_margin", plotter.draw(plot)}};
  if (auto stored = plotter.store(plot, "stability_margin", data.spec.formats, sink); !stored)
    return tl::unexpected(stored.error());
  if (auto stored = plotter.stored(); !stored) return tl::unexpected(stored.error());
  return drawn;
}

}  // namespace boomsim::render
