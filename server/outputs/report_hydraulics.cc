// The hydraulic cards of report.html (report_hydraulics.h), from metrics.json alone.
#include "server/outputs/report_hydraulics.h"

#include <algorithm>

#include "server/outputs/report.h"
#include "server/outputs/report_cards.h"

namespace boomsim::server {
namespace {

using nlohmann::json;

std::string line(const std::string& text) {
  return "<div class=why>" + html_escape(text) + "</div>";
}

std::string percent(double fraction) {
  return format_metric(100 * fraction) + " %";
}

std::string cylinder_card(const json& c, int j, double relief) {
  const double peak =
      std::max(c["peak_pressure_A"].get<double>(), c["peak_pressure_B"].get<double>());
  const double at_relief = c["fraction_at_relief"].get<double>();
  const double at_stop = c["fraction_at_stroke_end"].get<double>();
  const double saturated = c["fraction_spool_saturated"].get<double>();
  const std::string title =
      j == 1 ? "cylinder 1 (turntable to boom 1)" : "cylinder 2 (boom 1 to boom 2)";
  const std::string value =
      format_metric(1e-6 * peak) + " MPa peak, " + percent(peak / relief) + " of the relief (" +
      format_metric(1e-6 * relief) + " MPa)" +
      line("chamber A peak " + format_metric(1e-6 * c["peak_pressure_A"].get<double>()) +
           " MPa, chamber B " + format_metric(1e-6 * c["peak_pressure_B"].get<double>()) + " MPa") +
      line("samples at the relief (relief valve passing oil): " + percent(at_relief) +
           "; at a stroke end: " + percent(at_stop) +
           "; spool command saturated: " + percent(saturated)) +
      line("peak speed extending " + format_metric(c["peak_extending_speed"].get<double>()) +
           " m/s of the valve's " + format_metric(c["extending_speed_limit"].get<double>()) +
           " m/s; retracting " + format_metric(c["peak_retracting_speed"].get<double>()) +
           " m/s of " + format_metric(c["retracting_speed_limit"].get<double>()) + " m/s") +
      line("pump: peak " + format_metric(1e-3 * c["peak_supply_power"].get<double>()) + " kW, " +
           format_metric(1e-3 * c["supply_energy"].get<double>()) + " kJ over the run") +
      line("hydraulic mode at the start: ω_h " + format_metric(c["omega_h"].get<double>()) +
           " rad/s (" + format_metric(c["f_h_hz"].get<double>()) + " Hz)");
  const std::string cls = at_relief > 0 || at_stop > 0 ? "bad" : saturated > 0 ? "" : "ok";
  return card(title + ": chamber pressure against the relief", value, cls);
}

}  // namespace

std::string hydraulic_cards(const json& m) {
  if (!m.contains("hydraulics") || !m["hydraulics"].value("applies", false)) return "";
  const json& h = m["hydraulics"];
  std::string out;
  for (int j = 1; j <= 2; ++j) {
    const std::string key = "cylinder" + std::to_string(j);
    if (h.contains(key)) out += cylinder_card(h[key], j, h["relief_pressure"].get<double>());
  }
  return out;
}

}  // namespace boomsim::server
