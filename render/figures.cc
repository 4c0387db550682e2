// Each figure is a function from the runs to a PlotSpec; sets group them. References are drawn
// once (from the first run), black and dashed; runs take the palette's colours in order.
#include "render/figures.h"

#include "render/figure_curves.h"
#include "render/hydraulic_figures.h"
#include "render/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string_view>
#include <utility>

namespace boomsim::render {
namespace {

using Runs = std::vector<FigureRun>;
using sim::Sample;

constexpr const char* kTime = kTimeAxis;

template <class F>
void add_runs(PlotSpec& spec, const Runs& runs, const std::string& quantity, F value) {
  for (std::size_t i = 0; i < runs.size(); ++i) {
    Curve c = time_curve(*runs[i].trajectory, value);
    c.label = run_label(runs, i, quantity);
    c.color = palette()[i % palette().size()];
    c.style = run_style(i);
    spec.curves.push_back(std::move(c));
  }
}

template <class F>
void add_reference(PlotSpec& spec, const Runs& runs, const std::string& quantity, F value) {
  Curve c = time_curve(*runs.front().trajectory, value);
  c.label = quantity;
  c.color = kReferenceColor;
  c.dashed = true;
  spec.curves.push_back(std::move(c));
}

PlotSpec time_plot(const std::string& title, const std::string& y_label) {
  PlotSpec s;
  s.title = title;
  s.x.label = kTime;
  s.y.label = y_label;
  return s;
}

PlotSpec fig1(const Runs& runs) {
  PlotSpec s = time_plot("Fig. 1  Tracking of \\theta_2", "\\theta_2 [rad]");
  add_runs(s, runs, "\\theta_2", [](const Sample& x) { return x.x1[1]; });
  add_reference(s, runs, "r_2 (reference)", [](const Sample& x) { return x.r[1]; });
  return s;
}

PlotSpec fig2(const Runs& runs) {
  PlotSpec s =
      time_plot("Fig. 2  Tracking error of \\theta_2", "e_{\\theta_2} = \\theta_2 - r_2 [rad]");
  add_runs(s, runs, "e_{\\theta_2}", [](const Sample& x) { return x.x1[1] - x.r[1]; });
  return s;
}

// A path's start (circle), end (square) and direction (a triangle pointing along it, at the
// sample halfway through the run); the legend names start and end once.
void add_path_marks(PlotSpec& spec, const Curve& path, bool labelled) {
  if (path.x.size() < 2) return;
  const auto mark = [&](std::size_t k, char glyph, const char* name) {
    Curve m{{path.x[k]}, {path.y[k]}, labelled ? name : "", path.color};
    m.marker = glyph;
    m.line = false;
    spec.curves.push_back(std::move(m));
  };
  mark(0, 'o', "start");
  mark(path.x.size() - 1, 's', "end");
  // Direction where the path moves most in the middle half of the run.
  const std::size_t n = path.x.size(), a = n / 4, b = 3 * n / 4;
  std::size_t best = n / 2;
  double longest = -1;
  for (std::size_t k = a; k + 1 < b; ++k) {
    const double d = std::hypot(path.x[k + 1] - path.x[k], path.y[k + 1] - path.y[k]);
    if (d > longest) longest = d, best = k;
  }
  if (!(longest > 0)) return;  // the platform does not move: no direction to show
  const double dx = path.x[best + 1] - path.x[best], dy = path.y[best + 1] - path.y[best];
  const char glyph = std::abs(dx) >= std::abs(dy) ? (dx > 0 ? '>' : '<') : (dy > 0 ? '^' : 'v');
  mark(best, glyph, labelled ? "direction" : "");
}

PlotSpec fig3(const Runs& runs) {
  PlotSpec s;
  s.title = "Fig. 3  Path of the work platform";
  s.x.label = "x [m]";
  s.y.label = "y [m]";
  s.equal_scale = true;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    Curve c;
    for (const Sample& x : runs[i].trajectory->samples) {
      c.x.push_back(x.platform.x());
      c.y.push_back(x.platform.y());
    }
    c.label = run_label(runs, i, "platform");
    c.color = palette()[i % palette().size()];
    c.style = run_style(i);
    s.curves.push_back(c);
    add_path_marks(s, c, i == 0);
  }
  Curve ref;
  for (const Sample& x : runs.front().trajectory->samples) {
    ref.x.push_back(x.platform_ref.x());
    ref.y.push_back(x.platform_ref.y());
  }
  ref.label = "reference";
  ref.color = kReferenceColor;
  ref.dashed = true;
  s.curves.push_back(std::move(ref));
  if (const auto& w = runs.front().trajectory->waypoints; !w.empty()) {
    Curve marks;
    for (const Eigen::Vector2d& p : w) {
      marks.x.push_back(p.x());
      marks.y.push_back(p.y());
    }
    marks.label = "waypoints";
    marks.color = kReferenceColor;
    marks.marker = 's';
    marks.line = false;
    s.curves.push_back(std::move(marks));
  }
  return s;
}

PlotSpec fig4(const Runs& runs) {
  PlotSpec s = time_plot("Fig. 4  Horizontal error of the work platform", "e_x = x - x_{ref} [m]");
  add_runs(s, runs, "e_x", [](const Sample& x) { return x.platform.x() - x.platform_ref.x(); });
  return s;
}

const char* const kModalNames[] = {"q_{11}", "q_{12}", "q_{21}", "q_{22}"};
const char* const kModalStems[] = {"q11", "q12", "q21", "q22"};

PlotSpec modal(const Runs& runs, int i, const std::string& title) {
  PlotSpec s = time_plot(title, std::string(kModalNames[i]) + " [m]");
  double peak = 0;
  for (const FigureRun& run : runs)
    for (const Sample& x : run.trajectory->samples) peak = std::max(peak, std::abs(x.x1[2 + i]));
  if (peak < runs.front().deflection_floor) {  // say so, rather than draw noise as a signal
    char note[96];
    std::snprintf(note, sizeof note, ": below %.3g m throughout, the solver's resolution",
                  runs.front().deflection_floor);
    s.title += note;
  }
  add_runs(s, runs, kModalNames[i], [i](const Sample& x) { return x.x1[2 + i]; });
  return s;
}

PlotSpec force(const Runs& runs, int i, const std::string& title) {
  const std::string name = "Q_" + std::to_string(i + 1);
  PlotSpec s = time_plot(title, name + (i < 2 ? " [N m]" : " [N]"));
  bool applied = false;
  for (const FigureRun& run : runs) {
    for (const Sample& x : run.trajectory->samples) applied = applied || x.Q[i] != 0;
  }
  if (!applied) {  // not flat zeros: say that nothing applies it, over the run's time axis
    s.title = title + ": not applied (actuation = \"joints\" or no controller)";
    s.x.span_without_data = run_time_span(runs);
    return s;
  }
  add_runs(s, runs, name, [i](const Sample& x) { return x.Q[i]; });
  return s;
}

PlotSpec energy(const Runs& runs) {
  PlotSpec s = time_plot("Total mechanical energy of the plant", "E = T + V [J]");
  add_runs(s, runs, "E", [](const Sample& x) { return x.energy; });
  return s;
}

// V̇2 = −c1 z1ᵀz1 − c2 z2ᵀz2 ≤ −2 min(c1, c2) V2, so V2(t) ≤ V2(0) e^{−2 min(c1,c2) t}.
PlotSpec lyapunov(const Runs& runs) {
  PlotSpec s = time_plot("Lyapunov function V_2 and the decay the proof guarantees", "V_2");
  s.y.log = true;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const sim::Trajectory& traj = *runs[i].trajectory;
    const std::string color = palette()[i % palette().size()];
    Curve v = time_curve(traj, [](const Sample& x) { return x.lyapunov; });
    v.label = run_label(runs, i, "V_2");
    v.color = color;
    v.style = run_style(i);
    s.curves.push_back(std::move(v));
    // The bound wherever it is defined: V2(0) > 0.
    const double rate = 2 * std::min(runs[i].c1, runs[i].c2);
    const double v0 = traj.samples.empty() ? 0 : traj.samples.front().lyapunov;
    if (!(v0 > 0)) continue;
    Curve bound = time_curve(traj, [&](const Sample& x) { return v0 * std::exp(-rate * x.t); });
    char text[96];
    std::snprintf(text, sizeof text, "V_2(0) e^{-%g t} (bound)", rate);
    bound.label = run_label(runs, i, text);
    bound.color = color;
    bound.dashed = true;
    s.curves.push_back(std::move(bound));
  }
  return s;
}

// |e_θ2| on a log axis, beside V2 (its own figure: a different quantity and unit).
PlotSpec theta2_error_log(const Runs& runs) {
  PlotSpec s = time_plot("Tracking error of \\theta_2, magnitude", "|e_{\\theta_2}| [rad]");
  s.y.log = true;
  add_runs(s, runs, "|e_{\\theta_2}|", [](const Sample& x) { return std::abs(x.x1[1] - x.r[1]); });
  return s;
}

PlotSpec step_size(const Runs& runs) {
  PlotSpec s = time_plot("Integrator step size", "step size h [s]");
  s.y.log = true;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    Curve c;
    for (const sim::StepRecord& st : runs[i].trajectory->steps) {
      c.x.push_back(st.t);
      c.y.push_back(st.h);
    }
    c.label = run_label(runs, i, "h");
    c.color = palette()[i % palette().size()];
    c.style = run_style(i);
    s.curves.push_back(std::move(c));
  }
  return s;
}

// Vertical dotted lines at the first run's events (wind onset, payload steps), spanning the
// curves drawn so far, each named in the legend.
void mark_events(PlotSpec& spec, const Runs& runs) {
  const sim::DisturbanceSettings* d = runs.front().disturbance;
  if (!d || spec.curves.empty()) return;
  double lo = INFINITY, hi = -INFINITY;
  for (const Curve& c : spec.curves) {
    for (double y : c.y) {
      if (!std::isfinite(y) || (spec.y.log && y <= 0)) continue;
      lo = std::min(lo, y), hi = std::max(hi, y);
    }
  }
  if (!(lo <= hi)) return;
  auto mark = [&](double t, const std::string& text, const char* color) {
    Curve c;
    c.x = {t, t};
    c.y = {lo, hi};
    c.label = text;
    c.color = color;
    c.dashed = true;
    spec.curves.push_back(std::move(c));
  };
  char text[96];
  if (d->windy()) {
    std::snprintf(text, sizeof text, "wind %.3g m/s from %.3g s", d->wind_speed, d->wind_start);
    mark(d->wind_start, text, "0077bb");
  }
  double load = runs.front().trajectory->samples.front().load;
  for (const sim::PayloadStep& step : d->payload_steps) {
    std::snprintf(text, sizeof text, "load %.4g \\to %.4g kg at %.3g s", load, step.load,
                  step.time);
    mark(step.time, text, "aa3377");
    load = step.load;
  }
}

// Q1, Q2 as the plant received them, as commanded, and the torque limits.
PlotSpec joint_torques(const Runs& runs) {
  PlotSpec s = time_plot("Joint torques: applied (solid) and commanded (dashed)", "Q_j [N m]");
  const sim::ActuatorSettings* a = runs.front().actuators;
  if (!a || !a->any()) s.title += ": no [actuators], the plant receives the command";
  for (int j = 0; j < 2; ++j) {
    const std::string n = "Q_" + std::to_string(j + 1);
    Curve applied = time_curve(*runs.front().trajectory, [j](const Sample& x) { return x.Q[j]; });
    applied.label = n + " applied";
    applied.color = palette()[j];
    s.curves.push_back(std::move(applied));
    if (a && a->any()) {
      Curve cmd = time_curve(*runs.front().trajectory, [j](const Sample& x) { return x.Q_cmd[j]; });
      cmd.label = n + " commanded";
      cmd.color = palette()[j];
      cmd.dashed = true;
      s.curves.push_back(std::move(cmd));
    }
    if (a && a->torque_limit[j] > 0) {
      const auto& samples = runs.front().trajectory->samples;
      for (double sign : {1.0, -1.0}) {
        Curve limit;
        limit.x = {samples.front().t, samples.back().t};
        limit.y = {sign * a->torque_limit[j], sign * a->torque_limit[j]};
        limit.label = sign > 0 ? "\\pm " + n + " limit" : "";
        limit.color = palette()[j];
        limit.style = ':';
        s.curves.push_back(std::move(limit));
      }
    }
  }
  mark_events(s, runs);
  return s;
}

PlotSpec wind_force(const Runs& runs) {
  PlotSpec s = time_plot("Wind force on the basket", "F [N]");
  const sim::DisturbanceSettings* d = runs.front().disturbance;
  if (!d || !d->windy()) {
    s.title += ": no wind in this run";
    return s;
  }
  add_runs(s, runs, "F_x", [](const Sample& x) { return x.wind_force.x(); });
  add_runs(s, runs, "F_y", [](const Sample& x) { return x.wind_force.y(); });
  for (std::size_t i = runs.size(); i < s.curves.size(); ++i) s.curves[i].dashed = true;
  mark_events(s, runs);
  return s;
}

// What the controller saw minus the state, at its samples: noise, quantisation, the modes'
// leak into a root-tangent encoder.
PlotSpec feedback_error(const Runs& runs) {
  PlotSpec s = time_plot("Feedback error: measured minus true joint angle", "[rad]");
  const sim::Trajectory& t = *runs.front().trajectory;
  if (t.measured.empty()) {
    s.title += ": no [sensors] (or a run read back without measured.csv)";
    return s;
  }
  for (int j = 0; j < 2; ++j) {
    Curve c;
    std::size_t k = 0;
    for (const sim::MeasuredSample& m : t.measured) {
      while (k + 1 < t.samples.size() && t.samples[k].t < m.t) ++k;
      if (t.samples[k].t != m.t) continue;
      c.x.push_back(m.t);
      c.y.push_back(m.x1[j] - t.samples[k].x1[j]);
    }
    c.label = "\\theta_" + std::to_string(j + 1) + " measured - true";
    c.color = palette()[j];
    s.curves.push_back(std::move(c));
  }
  mark_events(s, runs);
  return s;
}

// The sway set: the platform's displacement from the rigid kinematics of θ1, θ2 and each boom's
// tip deflection, which only clamped-free booms have. Where no run has them the figure says why
// (pinned-pinned modes vanish at the boom ends) instead of drawing zeros as if measured.
bool any_run_sways(const Runs& runs) {
  return std::any_of(runs.begin(), runs.end(), [](const FigureRun& r) {
    return r.trajectory->vehicle.modes == sim::ModeFamily::clamped_free;
  });
}
constexpr const char* kNoSway =
    ": none, pinned-pinned modes vanish at the boom ends (vehicle.modes = \"clamped-free\" "
    "booms sway)";

// Each run's second quantity dashed; with one run, in the palette's second colour as well.
void dash_second_quantity(PlotSpec& s, const Runs& runs) {
  for (std::size_t i = runs.size(); i < s.curves.size(); ++i) {
    s.curves[i].dashed = true;
    if (runs.size() == 1) s.curves[i].color = palette()[1];
  }
}

PlotSpec platform_sway(const Runs& runs) {
  PlotSpec s = time_plot(
      "Platform sway: displacement from the rigid kinematics of \\theta_1, "
      "\\theta_2",
      "sway [m]");
  if (!any_run_sways(runs)) {
    s.title += kNoSway;
    return s;
  }
  add_runs(s, runs, "sway_x", [](const Sample& x) { return x.sway.x(); });
  add_runs(s, runs, "sway_y", [](const Sample& x) { return x.sway.y(); });
  dash_second_quantity(s, runs);
  return s;
}

PlotSpec tip_deflection(const Runs& runs) {
  PlotSpec s = time_plot("Tip deflection of each boom", "w_j(l_j) [m]");
  if (!any_run_sways(runs)) {
    s.title += kNoSway;
    return s;
  }
  add_runs(s, runs, "tip_1 = w_1(l_1)", [](const Sample& x) { return x.tip[0]; });
  add_runs(s, runs, "tip_2 = w_2(l_2)", [](const Sample& x) { return x.tip[1]; });
  dash_second_quantity(s, runs);
  return s;
}

// The transient of the first run: until its θ2 error last leaves 2 % of its peak. A window of
// 2.5 times that from the start when it lasts under a tenth of the run; none otherwise.
std::optional<std::pair<double, double>> transient_window(const Runs& runs) {
  const auto& samples = runs.front().trajectory->samples;
  if (samples.size() < 3) return std::nullopt;
  double peak = 0;
  for (const Sample& x : samples) peak = std::max(peak, std::abs(x.x1[1] - x.r[1]));
  if (!(peak > 0)) return std::nullopt;
  double last = 0;
  for (const Sample& x : samples)
    if (std::abs(x.x1[1] - x.r[1]) > 0.02 * peak) last = x.t;
  const double start = samples.front().t, end = samples.back().t;
  if (last <= start || last - start > 0.1 * (end - start)) return std::nullopt;
  return std::pair{start, start + 2.5 * (last - start)};
}

// The chassis's support reactions against time, zero (a pad lifting: the vehicle tips) marked.
PlotSpec reactions(const Runs& runs) {
  PlotSpec s = time_plot("Support reactions of the outrigger pads (below 0: the vehicle tips)",
                         "reaction R [N]");
  std::string without;  // the runs without a chassis, named in the title
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].chassis || !runs[i].chassis->given()) {
      without += (without.empty() ? "" : ", ") + runs[i].label;
      continue;
    }
    for (int pad = 0; pad < 2; ++pad) {
      Curve c = time_curve(*runs[i].trajectory, [pad](const Sample& x) { return x.supports[pad]; });
      c.label = run_label(runs, i, pad == 0 ? "R_{rear}" : "R_{front}");
      c.color = palette()[pad];
      c.style = run_style(i);
      s.curves.push_back(std::move(c));
    }
  }
  if (s.curves.empty()) {
    s.title = "Support reactions: no [vehicle.chassis] in the job";
    s.x.span_without_data = run_time_span(runs);
    return s;
  }
  if (!without.empty()) s.title += " (no chassis: " + without + ")";
  const auto span = run_time_span(runs);
  Curve zero;
  zero.x = {span ? span->first : 0.0, span ? span->second : 1.0};
  zero.y = {0, 0};
  zero.label = "0: a pad lifts";
  zero.color = kReferenceColor;
  zero.dashed = true;
  s.curves.push_back(std::move(zero));
  return s;
}

// How each figure of the catalogue (figure_spec.cc names them) is built.
const std::map<std::string, FigureBuilder>& builders() {
  static const std::map<std::string, FigureBuilder> b = [] {
    std::map<std::string, FigureBuilder> m = {
        {"fig1_theta2_tracking", fig1},
        {"fig2_theta2_error", fig2},
        {"fig3_platform_path", fig3},
        {"fig4_platform_x_error", fig4},
        {"fig5_q11",
         [](const Runs& r) { return modal(r, 0, "Fig. 5  Deflection variable q_{11}"); }},
        {"fig6_Q2", [](const Runs& r) { return force(r, 1, "Fig. 6  Generalized force Q_2"); }},
        {"energy_total", energy},
        {"energy_lyapunov", lyapunov},
        {"energy_theta2_error_log", theta2_error_log},
        {"solver_step_size", step_size},
        {"vehicle_joint_torques", joint_torques},
        {"vehicle_wind_force", wind_force},
        {"vehicle_feedback_error", feedback_error},
        {"sway_platform", platform_sway},
        {"sway_tip_deflection", tip_deflection},
        {"stability_reactions", reactions},
    };
    for (int i = 0; i < 4; ++i) {
      m[std::string("modes_") + kModalStems[i]] = [i](const Runs& r) {
        return modal(r, i, std::string("Modal coordinate ") + kModalNames[i]);
      };
    }
    for (int i = 0; i < 6; ++i) {
      m["forces_Q" + std::to_string(i + 1)] = [i](const Runs& r) {
        return force(r, i, "Applied generalized force Q_" + std::to_string(i + 1));
      };
    }
    for (auto& [name, build] : hydraulic_figure_builders()) m[name] = std::move(build);
    return m;
  }();
  return b;
}

const FigureBuilder& builder(const std::string& name) {
  const auto it = builders().find(name);
  if (it == builders().end()) {
    // The catalogue names a figure no builder draws: a bug, not an input error.
    std::fprintf(stderr, "boomsim: internal error: no builder for figure %s\n", name.c_str());
    std::abort();
  }
  return it->second;
}

}  // namespace

tl::expected<std::vector<DrawnFigure>, std::string> draw_figures(const Runs& runs,
                                                                 const FigureSpec& spec,
                                                                 const FigureSink& sink,
                                                                 const FigureProgress& progress) {
  if (runs.empty()) return tl::unexpected(std::string("no run to draw"));
  for (const FigureRun& run : runs) {
    if (!run.trajectory || run.trajectory->samples.empty()) {
      return tl::unexpected("run '" + run.label + "' has no samples to draw");
    }
  }
  const std::vector<std::string> names = figure_names(spec);
  // One thread draws (MathGL is one process-wide state: render/plot.h), the Plotter's storing
  // thread encodes and hands each figure to the sink beside the next one's drawing.
  std::vector<DrawnFigure> drawn(names.size());
  Plotter plotter(spec);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    PlotSpec plot = builder(name)(runs);
    // Events on every time axis (the vehicle figures mark their own), and a zoomed inset of a
    // transient much shorter than the run.
    if (plot.x.label == kTime && !name.starts_with("vehicle_") && !name.starts_with("solver_")) {
      mark_events(plot, runs);
      if (name != "fig5_q11" && !plot.x.log) plot.zoom = transient_window(runs);
    }
    drawn[k] = DrawnFigure{name, plotter.draw(plot)};
    if (auto stored = plotter.store(plot, name, spec.formats, sink); !stored)
      return tl::unexpected(stored.error());
    // The last share is for the storing thread's last figures.
    if (progress) progress(static_cast<double>(k + 1) / (names.size() + 1));
  }
  if (auto stored = plotter.stored(); !stored) return tl::unexpected(stored.error());
  if (progress) progress(1.0);
  return drawn;
}

}  // namespace boomsim::render
