// report.html's headline cards, from metrics.json and the manifest of one run.
#include "server/outputs/report_cards.h"

#include <algorithm>
#include <sstream>

#include "server/outputs/report_hydraulics.h"
#include "server/outputs/report_sway.h"

namespace boomsim::server {
namespace {

using nlohmann::json;

// "0.31 s", or "not settled within the run" where the metric is null.
std::string settling_text(const json& v) {
  return v.is_number() ? format_metric(v.get<double>()) + " s" : "not settled within the run";
}

std::string why(const std::string& text) {
  return "<div class=why>" + html_escape(text) + "</div>";
}

// Clamped-free booms: the platform's peak sway and what still rings after the last move (from
// metrics.json's platform_sway); nothing for pinned-pinned booms, whose platform does not sway.
std::string sway_cards(const json& m) {
  if (!sway_applies(m)) return "";
  const json& sway = m["platform_sway"];
  std::string out =
      card("peak platform sway (displacement from the rigid kinematics, static sag included)",
           format_metric(sway["peak"].get<double>()) + " m");
  const json* last_move = last_move_window(sway);
  if (!last_move) {
    return out + card("platform sway after the last move",
                      "not measured: no move ends within the run", "na");
  }
  const json& a = *last_move;
  return out +
         card("platform sway after the last move (" + a["event"].get<std::string>() + ", " +
                  format_metric(a["from"].get<double>()) + " to " +
                  format_metric(a["until"].get<double>()) + " s): largest distance from its mean",
              format_metric(a["residual"].get<double>()) + " m");
}

// The envelope: what stopped the run, or the limits it crossed (warned), or that it stayed in.
std::string envelope_card(const json& m) {
  if (!m.contains("envelope") || !m["envelope"].is_object()) return "";
  const json& e = m["envelope"];
  std::string lines;
  for (const json& v : e["violations"]) lines += why(v["text"].get<std::string>());
  if (e["stopped"].get<bool>())
    return card(
        "left its envelope: stopped at t = " + format_metric(e["stopped_at"].get<double>()) + " s",
        "ENVELOPE" + lines, "bad");
  if (!e["violations"].empty())
    return card("envelope crossed (on_violation = \"warn\": the run went on)",
                std::to_string(e["violations"].size()) + " limits" + lines, "bad");
  return card("envelope (ground, joint ranges, platform speed and acceleration)",
              "within it at every output sample", "ok");
}

// The chassis on its outriggers: the smallest stability margin, when and over which line; none
// without [vehicle.chassis] (nothing was computed).
std::string stability_card(const json& m) {
  if (!m.contains("stability") || !m["stability"].value("applies", false)) return "";
  const json& s = m["stability"];
  const double margin = s["min_margin"].get<double>();
  return card("stability on the outriggers: smallest margin (of the total weight)",
              format_metric(100 * margin) + " % at t = " + format_metric(s["t"].get<double>()) +
                  " s" +
                  why("the " + s["lighter_pad"].get<std::string>() +
                      " pad lightest: tipping over the " + s["tipping_line"].get<std::string>() +
                      " line" + (margin < 0 ? "; below 0 the vehicle tips" : "")),
              margin < 0 ? "bad" : "ok");
}

// A move's settling: θ₂'s and the platform's, with its final error.
std::string settling_cards(const json& m) {
  return card("θ₂ settling time (2 % band)", settling_text(m["settling_time"]["theta2"])) +
         card("platform settling time / final error",
              settling_text(m["settling_time"]["platform"]) + " / " +
                  format_metric(m["final"]["platform"].get<double>()) + " m");
}

// A platform path's tracking: the errors' peaks after the path's first second (where the run
// lasts that long) and each waypoint's distance at the sample when it is due.
std::string path_cards(const json& pp) {
  std::string out;
  for (const auto& [key, title] : {std::pair{"cross_track",
                                             "cross-track error (distance to the "
                                             "path), peak after the first second"},
                                   std::pair{"along_track",
                                             "along-track error (behind or ahead "
                                             "of the reference), peak after the "
                                             "first second"}}) {
    const json& v = pp[key]["max_abs_after_first_second"];
    out += v.is_number()
               ? card(title, format_metric(v.get<double>()) + " m" +
                                 why("peak over the whole run: " +
                                     format_metric(pp[key]["max_abs"].get<double>()) + " m"))
               : card(title, "not measured: the run ends within the path's first second", "na");
  }
  std::string lines;
  double largest = -1;
  std::size_t measured = 0;
  for (const json& w : pp["waypoints"]) {
    const std::string name = "waypoint " + std::to_string(w["index"].get<long>()) + ", due at " +
                             format_metric(w["due_at"].get<double>()) + " s: ";
    if (w["distance"].is_number()) {
      ++measured;
      largest = std::max(largest, w["distance"].get<double>());
      lines += why(name + format_metric(w["distance"].get<double>()) + " m away");
    } else {
      lines += why(name + "not measured (" + w.value("why", std::string("no sample")) + ")");
    }
  }
  const std::size_t total = pp["waypoints"].size();
  if (measured == 0)
    return out +
           card("waypoints on time", "not measured: the run ends before any is due" + lines, "na");
  return out + card("waypoints on time: the platform's distance from each when it is due",
                    "at most " + format_metric(largest) + " m (" + std::to_string(measured) +
                        " of " + std::to_string(total) + " measured)" + lines,
                    measured < total ? "na" : "");
}

}  // namespace

std::string card(const std::string& key, const std::string& value, const std::string& cls) {
  return "<div class=\"card " + cls + "\"><div class=k>" + html_escape(key) +
         "</div><div class=v>" + value + "</div></div>";
}

std::string lyapunov_outcome(const json& ly) {
  if (ly.contains("outcome") && ly["outcome"].is_string()) return ly["outcome"].get<std::string>();
  if (ly["passed"].is_boolean()) return ly["passed"].get<bool>() ? "holds" : "violated";
  return "not applicable";
}

std::string headline_cards(const ReportRun& run) {
  const json& m = run.metrics;
  const json& ly = m["lyapunov_check"];
  const std::string outcome = lyapunov_outcome(ly);
  const json& solver = run.provenance["solver"];
  std::ostringstream h;
  h << "<div class=cards>" << envelope_card(m)
    << (m.contains("platform_path") && m["platform_path"].is_object()
            ? path_cards(m["platform_path"])
            : settling_cards(m))
    << card("Lyapunov decay at rate " + format_metric(ly["rate"].get<double>()) + " 1/s",
            html_escape(outcome) +
                (outcome == "not applicable" ? why(ly["why"].get<std::string>()) : ""),
            outcome == "holds"      ? "ok"
            : outcome == "violated" ? "bad"
                                    : "na")
    << card("peak joint torque |Q₂|",
            format_metric(m["peak_joint_torque"]["Q2"].get<double>()) + " N m")
    << card("solver", std::to_string(solver["steps"].get<long>()) + " steps (" +
                          std::to_string(solver["error_test_fails"].get<long>()) + " retried)")
    << sway_cards(m) << stability_card(m) << hydraulic_cards(m) << "</div>";
  return h.str();
}

}  // namespace boomsim::server
