// The booms' cantilever frequencies (sim::cantilever_boom) and the loop's lightly damped modes
// (sim::loop_spectrum), as JSON for the manifest and as the report's table.
#include "server/outputs/frequencies.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <vector>

#include "server/outputs/linear_model.h"
#include "server/outputs/report.h"
#include "sim/cantilever_modes.h"
#include "sim/hydraulics.h"
#include "sim/integrators.h"
#include "sim/method_choice.h"

namespace boomsim::server {
namespace {

using nlohmann::json;

constexpr double kTwoPi = 2 * std::numbers::pi;

json cantilever_json(const sim::VehicleParameters& p) {
  if (p.modes != sim::ModeFamily::clamped_free) {
    return {{"applies", false},
            {"why",
             "pinned-pinned booms: their modes (modal_frequencies, joints locked) are not "
             "cantilevers and carry no tip mass"}};
  }
  json out = {{"applies", true},
              {"tip_mass_is", "boom 1: m2 + load; boom 2: load (the job's initial load)"}};
  for (int j = 1; j <= 2; ++j) {
    const sim::CantileverBoom b = sim::cantilever_boom(p, j);
    out["boom" + std::to_string(j)] = {{"tip_mass", b.tip_mass},
                                       {"mu", b.tip_mass / b.mass},
                                       {"lambda", {b.modes[0].lambda(), b.modes[1].lambda()}},
                                       {"omega", {b.frequency[0], b.frequency[1]}},
                                       {"f1_hz", b.frequency[0] / kTwoPi},
                                       {"f2_hz", b.frequency[1] / kTwoPi}};
  }
  return out;
}

// Each cylinder's hydraulic natural frequency at the initial pose (sim::hydraulic_modes).
json hydraulic_json(const sim::Scenario& scenario) {
  if (!scenario.actuators.hydraulic_drive())
    return {{"applies", false}, {"why", "no hydraulic drives (actuators.kind = \"torque\")"}};
  const sim::HydraulicSettings& h = scenario.actuators.hydraulic;
  const auto modes = sim::hydraulic_modes(scenario.vehicle, h, scenario.initial.x1[sim::kTheta1],
                                          scenario.initial.x1[sim::kTheta2]);
  json out = {{"applies", true},
              {"at",
               "the initial pose, rigid booms; cylinder 1 with joint 2 held, cylinder 2 with "
               "theta1 held"}};
  for (int j = 0; j < 2; ++j) {
    out["cylinder" + std::to_string(j + 1)] = {{"stiffness", modes[j].stiffness},
                                               {"equivalent_mass", modes[j].mass},
                                               {"omega", modes[j].omega},
                                               {"f_hz", modes[j].omega / kTwoPi},
                                               {"force_gain", h.force_gain[j]}};
  }
  return out;
}

json loop_modes_json(const sim::Scenario& scenario) {
  json out = {{"at", "the closed loop linearised at t = 0 (the initial pose)"},
              {"damping_below", sim::kLightDamping}};
  const sim::ClosedLoop loop(scenario);
  const sim::LoopSpectrum spectrum = sim::loop_spectrum(scenario, loop);
  out["valid"] = spectrum.valid;
  // The oscillating modes (of each pair, Im λ > 0), the lowest first; the lightly damped ones
  // among them in the same order.
  std::vector<std::complex<double>> oscillating, light;
  for (const std::complex<double>& l : spectrum.eigenvalues) {
    if (l.imag() > 0) oscillating.push_back(l);
  }
  std::sort(oscillating.begin(), oscillating.end(),
            [](const auto& a, const auto& b) { return std::abs(a) < std::abs(b); });
  for (const std::complex<double>& l : oscillating) {
    if (-l.real() / std::abs(l) < sim::kLightDamping) light.push_back(l);
  }
  json modes = json::array();
  for (std::size_t i = 0; i < light.size() && i < kListedLoopModes; ++i) {
    modes.push_back(mode_json(sim::mode_of(light[i])));
  }
  out["modes"] = modes;
  out["lightly_damped"] = light.size();
  // The lowest modes whatever their damping: what to set beside the cylinders' ω_h, which the
  // inner force loop damps well above kLightDamping.
  json lowest = json::array();
  for (std::size_t i = 0; i < oscillating.size() && i < kListedLoopModes; ++i)
    lowest.push_back(mode_json(sim::mode_of(oscillating[i])));
  out["lowest"] = lowest;
  return out;
}

// The loop's modes as a table: frequency, damped frequency, damping ratio.
std::string mode_table(const json& modes) {
  std::ostringstream h;
  h << "<table><tr><th>loop mode</th><th>f [Hz]</th><th>damped f [Hz]</th><th>ζ</th></tr>";
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const json& m = modes[i];
    h << "<tr><td>" << i + 1 << "</td><td class=num>"
      << format_metric(m["frequency_hz"].get<double>()) << "</td><td class=num>"
      << format_metric(m["damped_frequency_hz"].get<double>()) << "</td><td class=num>"
      << format_metric(m["damping"].get<double>()) << "</td></tr>";
  }
  h << "</table>";
  return h.str();
}

}  // namespace

json frequencies_json(const sim::Scenario& scenario) {
  return {{"cantilever", cantilever_json(scenario.vehicle)},
          {"hydraulic", hydraulic_json(scenario)},
          {"loop_modes", loop_modes_json(scenario)}};
}

std::string frequencies_html(const json& provenance) {
  if (!provenance.is_object() || !provenance.contains("frequencies")) return "";
  const json& f = provenance["frequencies"];
  std::ostringstream h;
  h << "<h2>Frequencies</h2>";
  const json& c = f["cantilever"];
  if (c.value("applies", false)) {
    h << "<p class=note>Each boom bends as a cantilever clamped at its root, carrying a point "
         "mass at its tip ("
      << html_escape(c.value("tip_mass_is", std::string()))
      << "); its first two Euler-Bernoulli modes alone, the joints held.</p><table><tr>"
         "<th>boom</th><th>tip mass [kg]</th><th>μ = tip mass / boom mass</th><th>f₁ [Hz]</th>"
         "<th>f₂ [Hz]</th></tr>";
    for (const char* boom : {"boom1", "boom2"}) {
      const json& b = c[boom];
      h << "<tr><td>" << (boom[4] == '1' ? "boom 1" : "boom 2") << "</td>"
        << "<td class=num>" << format_metric(b["tip_mass"].get<double>()) << "</td>"
        << "<td class=num>" << format_metric(b["mu"].get<double>()) << "</td>"
        << "<td class=num>" << format_metric(b["f1_hz"].get<double>()) << "</td>"
        << "<td class=num>" << format_metric(b["f2_hz"].get<double>()) << "</td></tr>";
    }
    h << "</table>";
  }
  const json& hyd = f.contains("hydraulic") ? f["hydraulic"] : json::object();
  if (hyd.value("applies", false)) {
    h << "<p class=note>Each cylinder's hydraulic natural frequency ω<sub>h</sub> = √(β (A_A²/V_A "
         "+ A_B²/V_B) / m_eq) at the initial pose ("
      << html_escape(hyd.value("at", std::string()))
      << ").</p><table><tr><th>cylinder</th><th>oil stiffness [N/m]</th><th>m_eq [kg]</th>"
         "<th>f<sub>h</sub> [Hz]</th><th>force gain [1/N]</th></tr>";
    for (const char* c : {"cylinder1", "cylinder2"}) {
      const json& m = hyd[c];
      h << "<tr><td>" << c[8] << "</td><td class=num>"
        << format_metric(m["stiffness"].get<double>()) << "</td><td class=num>"
        << format_metric(m["equivalent_mass"].get<double>()) << "</td><td class=num>"
        << format_metric(m["f_hz"].get<double>()) << "</td><td class=num>"
        << format_metric(m["force_gain"].get<double>()) << "</td></tr>";
    }
    h << "</table>";
  }
  const json& loop = f["loop_modes"];
  if (!loop.value("valid", false)) {
    h << "<p class=note>"
      << html_escape(loop.value("why", std::string("The closed loop could not be linearised at "
                                                   "t = 0 (a non-finite Jacobian)")))
      << ": no loop modes to list.</p>";
    return h.str();
  }
  if (hyd.value("applies", false) && loop.contains("lowest")) {
    h << "<p class=note>Beside them, the closed loop's lowest modes (its 18 states: the booms', "
         "the chamber pressures and the spools, with the inner force loop) linearised at t = 0, "
         "whatever their damping:</p>"
      << mode_table(loop["lowest"]);
  }
  const json& modes = loop["modes"];
  h << "<p class=note>The closed loop (plant, controller, drives) linearised at t = 0, the "
       "initial pose: its lowest modes with damping ratio ζ below "
    << format_metric(loop["damping_below"].get<double>())
    << ". f = |λ|/2π, the undamped frequency; the damped one is Im λ/2π.</p>";
  if (modes.empty()) {
    h << "<p>No lightly damped mode: every eigenvalue of the loop has ζ ≥ "
      << format_metric(loop["damping_below"].get<double>()) << ".</p>";
    return h.str();
  }
  h << mode_table(modes);
  return h.str();
}

}  // namespace boomsim::server
