// The hydraulics figures (render/hydraulic_figures.h): one colour per quantity, one line style
// per run, the limits (relief, full opening, the valve's speed, the stroke) dotted or dashed.
#include "render/hydraulic_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "sim/hydraulics.h"

namespace boomsim::render {
namespace {

using Runs = std::vector<FigureRun>;
using sim::Sample;

bool hydraulic(const FigureRun& run) {
  return run.actuators && run.actuators->hydraulic_drive();
}

// The time plot of the set, the runs without cylinders named in its title; none at all: an empty
// time axis saying so.
PlotSpec hydraulic_plot(const Runs& runs, const std::string& title, const std::string& y_label) {
  PlotSpec s;
  s.title = title;
  s.x.label = kTimeAxis;
  s.y.label = y_label;
  std::string without;
  for (const FigureRun& run : runs) {
    if (!hydraulic(run)) without += (without.empty() ? "" : ", ") + run.label;
  }
  if (std::none_of(runs.begin(), runs.end(), hydraulic)) {
    s.title += runs.size() == 1 ? ": no cylinders in this run (actuators.kind = \"torque\")"
                                : ": no run has cylinders (actuators.kind = \"torque\")";
    s.x.span_without_data = run_time_span(runs);
  } else if (!without.empty()) {
    s.title += " (no cylinders: " + without + ")";
  }
  return s;
}

// One curve per quantity and hydraulic run: colour by quantity, line style by run.
template <class F>
void add_quantity(PlotSpec& s, const Runs& runs, int colour, const std::string& name, F value) {
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!hydraulic(runs[i])) continue;
    Curve c = time_curve(*runs[i].trajectory, value);
    c.label = run_label(runs, i, name);
    c.color = palette()[colour % palette().size()];
    c.style = run_style(i);
    s.curves.push_back(std::move(c));
  }
}

// A horizontal line across the runs' time span.
Curve level(const Runs& runs, double y, const std::string& label, const std::string& colour,
            char style) {
  const auto span = run_time_span(runs);
  Curve c;
  c.x = {span ? span->first : 0.0, span ? span->second : 1.0};
  c.y = {y, y};
  c.label = label;
  c.color = colour;
  c.style = style;
  c.dashed = style == '-';
  return c;
}

const FigureRun* first_hydraulic(const Runs& runs) {
  for (const FigureRun& run : runs)
    if (hydraulic(run)) return &run;
  return nullptr;
}

PlotSpec pressures(const Runs& runs) {
  PlotSpec s = hydraulic_plot(runs, "Chamber pressures and the relief", "p [MPa]");
  const char* names[] = {"p_{1A}", "p_{1B}", "p_{2A}", "p_{2B}"};
  for (int k = 0; k < 4; ++k) {
    add_quantity(s, runs, k, names[k],
                 [k](const Sample& x) { return 1e-6 * x.hydraulic.pressures[k]; });
  }
  std::set<double> reliefs;  // one line per relief the runs have
  for (const FigureRun& run : runs)
    if (hydraulic(run)) reliefs.insert(run.actuators->hydraulic.supply.relief_pressure);
  for (double relief : reliefs) {
    char text[64];
    std::snprintf(text, sizeof text, "relief %.4g MPa", 1e-6 * relief);
    s.curves.push_back(level(runs, 1e-6 * relief, text, kReferenceColor, '-'));
  }
  return s;
}

PlotSpec spools(const Runs& runs) {
  PlotSpec s = hydraulic_plot(runs, "Valve spools (fraction of full opening)", "spool u");
  for (int j = 0; j < 2; ++j) {
    add_quantity(s, runs, j, "u_" + std::to_string(j + 1),
                 [j](const Sample& x) { return x.hydraulic.spool[j]; });
  }
  if (!first_hydraulic(runs)) return s;
  s.curves.push_back(level(runs, 1, "\\pm 1: fully open", kReferenceColor, ':'));
  s.curves.push_back(level(runs, -1, "", kReferenceColor, ':'));
  return s;
}

// The valve's speed limits K √(p_S − p_T) / A of the first hydraulic run: extending (the cap
// side A_A filled) above zero, retracting (the annulus A_B) below.
PlotSpec speeds(const Runs& runs) {
  PlotSpec s = hydraulic_plot(runs, "Cylinder speeds and the valves' limits", "dL/dt [m/s]");
  for (int j = 0; j < 2; ++j) {
    add_quantity(s, runs, j, "dL_" + std::to_string(j + 1) + "/dt",
                 [j](const Sample& x) { return x.hydraulic.speed[j]; });
  }
  const FigureRun* run = first_hydraulic(runs);
  if (!run) return s;
  const sim::HydraulicSettings& h = run->actuators->hydraulic;
  const double flow =
      h.supply.valve_coefficient() * std::sqrt(h.supply.supply_pressure - h.supply.tank_pressure);
  for (int j = 0; j < 2; ++j) {
    const sim::Cylinder& c = h.cylinders[j];
    const std::string colour = palette()[j];
    s.curves.push_back(level(runs, flow / c.piston_area(),
                             "cylinder " + std::to_string(j + 1) + "'s valve limits", colour, ':'));
    s.curves.push_back(level(runs, -flow / c.annulus_area(), "", colour, ':'));
  }
  return s;
}

PlotSpec lengths(const Runs& runs) {
  PlotSpec s = hydraulic_plot(runs, "Cylinder lengths (pin to pin) and the strokes", "L [m]");
  for (int j = 0; j < 2; ++j) {
    add_quantity(s, runs, j, "L_" + std::to_string(j + 1),
                 [j](const Sample& x) { return x.hydraulic.length[j]; });
  }
  const FigureRun* run = first_hydraulic(runs);
  if (!run) return s;
  for (int j = 0; j < 2; ++j) {
    const sim::Cylinder& c = run->actuators->hydraulic.cylinders[j];
    const std::string colour = palette()[j];
    s.curves.push_back(
        level(runs, c.stroke[0], "cylinder " + std::to_string(j + 1) + "'s stroke", colour, ':'));
    s.curves.push_back(level(runs, c.stroke[1], "", colour, ':'));
  }
  return s;
}

}  // namespace

std::map<std::string, FigureBuilder> hydraulic_figure_builders() {
  return {{"hydraulics_pressures", pressures},
          {"hydraulics_spools", spools},
          {"hydraulics_speeds", speeds},
          {"hydraulics_lengths", lengths}};
}

}  // namespace boomsim::render
