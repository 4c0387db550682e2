// The sway and frequencies of several runs, as table cells (see report_sway.h).
#include "server/outputs/report_sway.h"

#include <sstream>

namespace boomsim::server {
namespace {

using nlohmann::json;

std::string number(double v) {
  return "<td class=num>" + format_metric(v) + "</td>";
}

std::string not_there(const std::string& text, const std::string& why = "") {
  return "<td class=na" + (why.empty() ? std::string() : " title=\"" + html_escape(why) + "\"") +
         ">" + html_escape(text) + "</td>";
}

// manifest.json's frequencies, or null for a run from before they were recorded.
const json* frequencies(const json& provenance) {
  if (!provenance.is_object() || !provenance.contains("frequencies")) return nullptr;
  return &provenance["frequencies"];
}

std::string cantilever_cell(const json& provenance, const char* boom) {
  const json* f = frequencies(provenance);
  if (!f || !f->contains("cantilever")) return not_there("not recorded");
  const json& c = (*f)["cantilever"];
  if (!c.value("applies", false)) return not_there("does not apply", c.value("why", std::string()));
  return number(c[boom]["f1_hz"].get<double>());
}

std::string loop_mode_cell(const json& provenance) {
  const json* f = frequencies(provenance);
  if (!f || !f->contains("loop_modes")) return not_there("not recorded");
  const json& loop = (*f)["loop_modes"];
  if (!loop.value("valid", false))
    return not_there("not computed", loop.value("why", std::string("a non-finite Jacobian")));
  if (loop["modes"].empty())
    return not_there("none lightly damped", "every eigenvalue has ζ ≥ " +
                                                format_metric(loop["damping_below"].get<double>()));
  const json& m = loop["modes"][0];
  return "<td class=num title=\"ζ = " + format_metric(m["damping"].get<double>()) + "\">" +
         format_metric(m["frequency_hz"].get<double>()) + "</td>";
}

}  // namespace

const std::vector<SwayColumn>& sway_columns() {
  static const std::vector<SwayColumn> c = {
      {"peak platform sway (from the rigid kinematics, static sag included)", "m"},
      {"RMS platform sway", "m"},
      {"platform sway after the last move: largest distance from its mean", "m"},
      {"peak tip deflection, boom 1", "m"},
      {"peak tip deflection, boom 2", "m"},
      {"boom 1's first cantilever frequency f₁ (tip mass m2 + load)", "Hz"},
      {"boom 2's first cantilever frequency f₁ (tip mass: the load)", "Hz"},
      {"the closed loop's lowest lightly damped mode at t = 0, |λ|/2π", "Hz"},
  };
  return c;
}

bool sway_applies(const json& metrics) {
  return metrics.is_object() && metrics.contains("platform_sway") &&
         metrics["platform_sway"].value("applies", false);
}

const json* last_move_window(const json& sway) {
  const json* last = nullptr;
  if (!sway.contains("after")) return last;
  for (const json& a : sway["after"]) {
    const std::string event = a["event"].get<std::string>();
    if (event == "the move ends" || (event.starts_with("segment ") && event.ends_with(" ends")))
      last = &a;
  }
  return last;
}

std::vector<std::string> sway_cells(const json& metrics, const json& provenance) {
  std::vector<std::string> out;
  if (!sway_applies(metrics)) {
    const std::string why =
        metrics.is_object() && metrics.contains("platform_sway")
            ? metrics["platform_sway"].value("why", std::string())
            : std::string("metrics.json has no platform_sway (a run from before it was measured)");
    const bool recorded = metrics.is_object() && metrics.contains("platform_sway");
    for (int k = 0; k < 5; ++k)
      out.push_back(not_there(recorded ? "does not apply" : "not recorded", why));
  } else {
    const json& sway = metrics["platform_sway"];
    out.push_back(number(sway["peak"].get<double>()));
    out.push_back(number(sway["rms"].get<double>()));
    const json* last = last_move_window(sway);
    out.push_back(last ? "<td class=num title=\"" +
                             html_escape((*last)["event"].get<std::string>()) + ", " +
                             format_metric((*last)["from"].get<double>()) + " to " +
                             format_metric((*last)["until"].get<double>()) + " s\">" +
                             format_metric((*last)["residual"].get<double>()) + "</td>"
                       : not_there("not measured", "no move ends within the run"));
    for (const char* boom : {"boom1", "boom2"})
      out.push_back(number(sway["peak_tip_deflection"][boom].get<double>()));
  }
  out.push_back(cantilever_cell(provenance, "boom1"));
  out.push_back(cantilever_cell(provenance, "boom2"));
  out.push_back(loop_mode_cell(provenance));
  return out;
}

std::string sway_comparison(const std::vector<ReportRun>& runs) {
  bool any = false;
  for (const ReportRun& r : runs) any |= sway_applies(r.metrics);
  if (!any) return "";
  std::vector<std::vector<std::string>> cells;
  for (const ReportRun& r : runs) cells.push_back(sway_cells(r.metrics, r.provenance));
  std::ostringstream h;
  h << "<h2>Platform sway and frequencies</h2><p class=note>The platform's displacement from "
       "the rigid kinematics of θ1, θ2 (metrics.json's platform_sway; the residual is the "
       "largest distance of the sway from its mean over the window after the last move), and "
       "the frequencies of manifest.json. Pinned-pinned booms' modes vanish at both ends: their "
       "platform does not sway, and their cells say so.</p><table class=sway><tr><th>"
       "quantity</th><th>unit</th>";
  for (const ReportRun& r : runs) h << "<th>" << html_escape(r.label) << "</th>";
  h << "</tr>";
  const auto& columns = sway_columns();
  for (std::size_t k = 0; k < columns.size(); ++k) {
    h << "<tr><td>" << html_escape(columns[k].label) << "</td><td>" << columns[k].unit << "</td>";
    for (const auto& c : cells) h << c[k];
    h << "</tr>";
  }
  h << "</table>";
  return h.str();
}

std::string payload_modes_html(const json& provenance) {
  const json* f = frequencies(provenance);
  if (!f || !f->contains("cantilever") || !(*f)["cantilever"].contains("after_payload_steps"))
    return "";
  const json& after = (*f)["cantilever"]["after_payload_steps"];
  std::ostringstream h;
  h << "<p class=note>The cantilever frequencies above are the initial load's. "
    << html_escape(after["what"].get<std::string>())
    << " (the platform and the tip deflections do not jump):</p><table><tr><th>from t [s]</th>"
       "<th>load [kg]</th><th>boom 1 f₁ [Hz]</th><th>boom 1 f₂ [Hz]</th><th>boom 2 f₁ [Hz]</th>"
       "<th>boom 2 f₂ [Hz]</th></tr>";
  for (const json& step : after["steps"]) {
    h << "<tr>" << number(step["t"].get<double>()) << number(step["load"].get<double>());
    for (const char* boom : {"boom1", "boom2"})
      h << number(step[boom]["f1_hz"].get<double>()) << number(step[boom]["f2_hz"].get<double>());
    h << "</tr>";
  }
  h << "</table>";
  return h.str();
}

}  // namespace boomsim::server
