// The Bode figures (see bode_figures.h), built as PlotSpecs and drawn by the Plotter.
#include "render/bode_figures.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "render/plot.h"

namespace boomsim::render {
namespace {

// Below this fraction of the largest response of an input, an output does not respond to it.
constexpr double kNil = 1e-9;

// arg H in degrees, unwrapped along the frequencies (a jump over 180° is a turn around zero).
std::vector<double> unwrapped_phase(const std::vector<std::complex<double>>& h) {
  std::vector<double> out;
  double offset = 0;
  for (const std::complex<double> v : h) {
    const double phase = std::arg(v) * 180 / std::numbers::pi;
    if (!out.empty()) {
      const double jump = phase + offset - out.back();
      offset -= 360 * std::round(jump / 360);
    }
    out.push_back(phase + offset);
  }
  return out;
}

double largest(const std::vector<std::complex<double>>& h) {
  double most = 0;
  for (const std::complex<double> v : h) most = std::max(most, std::abs(v));
  return most;
}

// The magnitude and phase figures of one input of one system; none where nothing responds.
std::vector<std::pair<std::string, PlotSpec>> input_figures(const BodeSystem& s, std::size_t in) {
  const auto& response = s.response[in];
  double most = 0;
  for (const auto& h : response) most = std::max(most, largest(h));
  if (!(most > 0)) return {};
  PlotSpec magnitude, phase;
  for (PlotSpec* p : {&magnitude, &phase}) {
    p->x.label = "frequency [Hz]";
    p->x.log = true;
  }
  magnitude.y.label = "|H| [dB re 1 output unit per input unit]";
  phase.y.label = "phase [deg]";
  magnitude.title = s.title + ": from " + s.inputs[in] + ", magnitude";
  phase.title = s.title + ": from " + s.inputs[in] + ", phase";
  for (std::size_t out = 0; out < response.size(); ++out) {
    if (largest(response[out]) <= kNil * most) continue;
    Curve c;
    c.x = s.hz;
    c.label = s.outputs[out];
    c.color = palette()[out % palette().size()];
    c.style = run_style(out / palette().size());
    for (const std::complex<double> v : response[out]) c.y.push_back(20 * std::log10(std::abs(v)));
    magnitude.curves.push_back(c);
    c.y = unwrapped_phase(response[out]);
    phase.curves.push_back(c);
  }
  const std::string stem = "bode_" + s.name + "_" + s.input_stems[in];
  return {{stem + "_magnitude", magnitude}, {stem + "_phase", phase}};
}

}  // namespace

tl::expected<std::vector<DrawnFigure>, std::string> draw_bode_figures(const BodeFigureData& data,
                                                                      const FigureSink& sink) {
  Plotter plotter(data.spec);
  std::vector<DrawnFigure> drawn;
  for (const BodeSystem& system : data.systems) {
    for (std::size_t in = 0; in < system.inputs.size(); ++in) {
      for (const auto& [name, plot] : input_figures(system, in)) {
        drawn.push_back({name, plotter.draw(plot)});
        if (auto stored = plotter.store(plot, name, data.spec.formats, sink); !stored)
          return tl::unexpected(stored.error());
      }
    }
  }
  if (auto stored = plotter.stored(); !stored) return tl::unexpected(stored.error());
  return drawn;
}

}  // namespace boomsim::render
