// Plain HTML + CSS, no scripts, no external resources: it opens offline and prints cleanly.
#include "server/outputs/report.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "render/markup.h"
#include "server/base/atomic_file.h"
#include "server/base/number_format.h"
#include "server/outputs/frequencies.h"
#include "server/outputs/metrics.h"
#include "server/outputs/report_cards.h"
#include "server/outputs/report_sway.h"
#include "server/outputs/warnings_report.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A figure or still to inline: a regular file, never through a link (the folder may be shared).
tl::expected<std::string, std::string> read_file(const fs::path& p) {
  auto bytes = read_whole_file(p, /*follow_links=*/false);
  if (!bytes) return tl::unexpected("the report cannot inline " + bytes.error());
  return bytes;
}

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::symlink_status(p, ec).type() != fs::file_type::not_found;
}

// " (see docs/MODEL.md#…)" for a check whose metrics name the section that explains it.
std::string doc_note(const json& check) {
  if (!check.is_object() || !check.contains("doc") || !check["doc"].is_string()) return "";
  return " (see <code>" + html_escape(check["doc"].get<std::string>()) +
         "</code> in the boomsim repository)";
}

std::string cell(const json& v) {
  if (v.is_null()) return "<td class=na>—</td>";
  if (v.is_boolean()) return v.get<bool>() ? "<td class=ok>yes</td>" : "<td class=bad>no</td>";
  if (v.is_number()) return "<td class=num>" + format_metric(v.get<double>()) + "</td>";
  return "<td>" + html_escape(v.dump()) + "</td>";
}

struct Row {
  std::string label;
  std::string key;
  std::string unit;
};

const std::vector<Row>& tracked_rows() {
  static const std::vector<Row> rows = {
      {"θ₁", "theta1", "rad"},  {"θ₂", "theta2", "rad"},  {"q₁₁", "q11", "m"},
      {"q₁₂", "q12", "m"},      {"q₂₁", "q21", "m"},      {"q₂₂", "q22", "m"},
      {"platform x", "x", "m"}, {"platform y", "y", "m"}, {"platform distance", "platform", "m"}};
  return rows;
}

const std::vector<std::pair<std::string, std::string>>& tracked_columns() {
  static const std::vector<std::pair<std::string, std::string>> cols = {
      {"initial", "initial error"},
      {"settling_time", "settling time [s]"},
      {"overshoot_percent", "overshoot [%]"},
      {"rms", "RMS"},
      {"max_abs", "max |e|"},
      {"rms_after_settle", "RMS after settling"},
      {"max_abs_after_settle", "max |e| after settling"},
      {"final", "final error"}};
  return cols;
}

// "erk (fehlberg-13-7-8), chosen by auto", "bdf (orders up to 5)": what integrated the run.
std::string integration_method(const json& solver) {
  const std::string used = solver.value("method_used", solver.value("method", std::string("?")));
  std::string out = used;
  if (solver.contains("erk_table") && solver["erk_table"].is_string()) {
    out += " (" + solver["erk_table"].get<std::string>() + ")";
  } else if (solver.contains("max_order") && solver["max_order"].is_number()) {
    out += " (orders up to " + std::to_string(solver["max_order"].get<int>()) + ")";
  }
  if (solver.value("method", std::string()) == "auto") out += ", chosen by auto";
  return out;
}

// One section per feature of the vehicle as it runs: drives, sampled control, sensors, and the
// response to each disturbance; nothing for a feature the job leaves out.
std::string vehicle_sections(const json& m, const json& provenance) {
  std::ostringstream h;
  if (provenance.is_object() && provenance.contains("shaper") && provenance["shaper"].is_object()) {
    const json& s = provenance["shaper"];
    h << "<h2>Input shaping</h2><p>The reference is convolved with a <b>"
      << html_escape(s["kind"].get<std::string>()) << "</b> shaper for the mode at "
      << format_metric(s["frequency_hz"].get<double>()) << " Hz (damping ratio "
      << format_metric(s["damping"].get<double>()) << "); it adds "
      << format_metric(s["delay"].get<double>())
      << " s to the move.</p><table><tr><th>impulse "
         "time [s]</th><th>amplitude</th></tr>";
    for (const json& i : s["impulses"])
      h << "<tr>" << cell(i["t"]) << cell(i["amplitude"]) << "</tr>";
    h << "</table>";
  }
  auto number_or = [](const json& v, const char* none) {
    return v.is_number() ? format_metric(v.get<double>()) : std::string(none);
  };
  if (m.contains("platform_path")) {
    const json& pp = m["platform_path"];
    h << "<h2>Platform path</h2><table><tr><th>quantity</th><th>value</th><th>note</th></tr>"
      << "<tr><td>cross-track error, max / after the first second / RMS [m]</td><td>"
      << format_metric(pp["cross_track"]["max_abs"].get<double>()) << " / "
      << number_or(pp["cross_track"]["max_abs_after_first_second"], "—") << " / "
      << format_metric(pp["cross_track"]["rms"].get<double>())
      << "</td><td>distance from the platform to the path</td></tr>"
      << "<tr><td>along-track error, max / after the first second / RMS [m]</td><td>"
      << format_metric(pp["along_track"]["max_abs"].get<double>()) << " / "
      << number_or(pp["along_track"]["max_abs_after_first_second"], "—") << " / "
      << format_metric(pp["along_track"]["rms"].get<double>())
      << "</td><td>arc of the closest point less the reference's</td></tr>"
      << "<tr><td>peak platform speed [m/s]</td>" << cell(pp["peak_speed"]) << "<td>limit "
      << format_metric(pp["max_speed"].get<double>()) << "</td></tr>"
      << "<tr><td>peak platform acceleration [m/s²]</td>" << cell(pp["peak_accel"]) << "<td>limit "
      << format_metric(pp["max_accel"].get<double>()) << "; "
      << html_escape(pp["accel_method"].get<std::string>()) << "</td></tr>";
    for (const json& w : pp["waypoints"]) {
      h << "<tr><td>waypoint " << w["index"].get<long>() << ", due at "
        << format_metric(w["due_at"].get<double>()) << " s: distance [m]</td>"
        << cell(w["distance"]) << "<td>" << html_escape(w.value("why", std::string()))
        << "</td></tr>";
    }
    h << "</table>";
  }
  if (m.contains("actuators") && m["actuators"].value("applies", false)) {
    h << "<h2>Drives</h2><p class=note>Saturated: the command beyond the torque limit; "
         "rate-limited: the drive slewing at its limit. Fractions of the samples.</p><table><tr>"
         "<th>joint</th><th>torque limit [N m]</th><th>rate limit [N m/s]</th><th>bandwidth "
         "[rad/s]</th><th>saturated</th><th>first at [s]</th><th>rate-limited</th><th>first at "
         "[s]</th><th>peak commanded [N m]</th><th>peak applied [N m]</th></tr>";
    for (const char* q : {"Q1", "Q2"}) {
      const json& a = m["actuators"][q];
      h << "<tr><td>" << q << "</td><td>" << number_or(a["torque_limit"], "none") << "</td><td>"
        << number_or(a["rate_limit"], "none") << "</td><td>" << number_or(a["bandwidth"], "none")
        << "</td><td>" << format_metric(100 * a["saturated_fraction"].get<double>())
        << " %</td><td>" << number_or(a["first_saturated_at"], "never") << "</td><td>"
        << format_metric(100 * a["rate_limited_fraction"].get<double>()) << " %</td><td>"
        << number_or(a["first_rate_limited_at"], "never") << "</td>" << cell(a["peak_commanded"])
        << cell(a["peak_applied"]) << "</tr>";
    }
    h << "</table>";
  }
  if (m.contains("sampled_control")) {
    const json& c = m["sampled_control"];
    h << "<h2>Sampled control</h2><p>The law is evaluated every "
      << format_metric(c["sample_period"].get<double>()) << " s (" << c["ticks"].get<long>()
      << " samples) and held until the next; each command reaches "
      << "the drives " << format_metric(c["delay"].get<double>())
      << " s after its sample. The integration restarts at every tick and arrival.</p>";
  }
  if (m.contains("sensors")) {
    const json& se = m["sensors"];
    h << "<h2>Sensors</h2><p>Joint angle fed back: <b>"
      << html_escape(se["joint_angle"].get<std::string>()) << "</b>"
      << (se["joint_angle"] == "root-tangent" ? " (the modes leak into the feedback)" : "")
      << ". What the controller saw differed from the state by up to "
      << format_metric(se["max_abs_theta_error"].get<double>()) << " rad in angle and "
      << format_metric(se["max_abs_theta_dot_error"].get<double>()) << " rad/s in rate, over "
      << se["samples"].get<long>() << " samples (measured.csv).</p>";
  }
  if (m.contains("disturbance_response") && !m["disturbance_response"].empty()) {
    h << "<h2>Disturbances</h2><p class=note>Excursion: the platform's tracking error measured "
         "from what it was at the event, up to the next event; recovered: back within "
      << format_metric(100 * m["settling_band"].get<double>())
      << " % of the peak around its final offset for the rest of the window.</p><table><tr>"
         "<th>event</th><th>at [s]</th><th>peak excursion [m]</th><th>peak at [s]</th><th>final "
         "offset [m]</th><th>recovery time [s]</th></tr>";
    for (auto it = m["disturbance_response"].begin(); it != m["disturbance_response"].end(); ++it) {
      const json& e = it.value();
      h << "<tr><td>" << html_escape(it.key()) << "</td>" << cell(e["t"])
        << cell(e["peak_excursion"]) << cell(e.value("peak_at_t", json(nullptr)))
        << cell(e.value("final_offset", json(nullptr)));
      if (e["recovery_time"].is_number()) {
        h << cell(e["recovery_time"]);
      } else {
        h << "<td class=na>not recovered<div class=why>"
          << html_escape(e.value("why", std::string())) << "</div></td>";
      }
      h << "</tr>";
    }
    h << "</table>";
    if (m.contains("wind")) {
      h << "<p>Peak wind force on the basket: "
        << format_metric(m["wind"]["peak_basket_force"].get<double>()) << " N.</p>";
    }
  }
  return h.str();
}

std::string single_run(const ReportRun& run) {
  const json& m = run.metrics;
  const json& ly = m["lyapunov_check"];
  const std::string outcome = lyapunov_outcome(ly);
  const json& solver = run.provenance["solver"];
  std::ostringstream h;
  h << headline_cards(run);

  h << "<h2>Tracking</h2><p class=note>Errors are state − reference. Settled: within "
    << format_metric(100 * m["settling_band"].get<double>()) << " % of the error's peak (or "
    << format_metric(m["settling_noise_floor"].get<double>())
    << ", the integrator's resolution) for the rest of the "
       "run, which must be at least "
    << format_metric(100 * kSettledFraction)
    << " % of it; an error that leaves the band later is not settled within the "
       "run.</p><table><tr><th>coordinate</th><th>unit</th>";
  for (const auto& [key, title] : tracked_columns()) h << "<th>" << title << "</th>";
  h << "</tr>";
  for (const Row& r : tracked_rows()) {
    h << "<tr><td>" << r.label << "</td><td>" << r.unit << "</td>";
    for (const auto& [key, title] : tracked_columns()) {
      const json& v = m[key][r.key];
      const bool unsettled =
          v.is_null() && m.contains("why_null") && m["why_null"].contains(key + "." + r.key);
      h << (unsettled ? std::string("<td class=na>not settled</td>") : cell(v));
    }
    h << "</tr>";
  }
  h << "</table>";

  h << "<h2>Deflection and forces</h2><table><tr><th>quantity</th><th>peak</th><th>unit</th>"
       "<th>where</th></tr>";
  for (const char* boom : {"boom1", "boom2"}) {
    const json& d = m["peak_deflection"][boom];
    h << "<tr><td>deflection of " << (boom[4] == '1' ? "boom 1" : "boom 2") << "</td>"
      << cell(d["value"]) << "<td>m</td><td>s = " << format_metric(d["at_s"].get<double>())
      << " m along the boom, t = " << format_metric(d["at_t"].get<double>()) << " s</td></tr>";
  }
  for (int i = 1; i <= 6; ++i) {
    const std::string q = "Q" + std::to_string(i);
    h << "<tr><td>|" << q << "|" << (i <= 2 ? " (joint torque)" : " (modal force)") << "</td>"
      << cell(m["peak_abs_Q"][q]) << "<td>" << (i <= 2 ? "N m" : "N")
      << "</td><td>t = " << format_metric(m["peak_abs_Q_at_t"][q].get<double>()) << " s</td></tr>";
  }
  h << "</table>";
  h << vehicle_sections(m, run.provenance) << frequencies_html(run.provenance)
    << payload_modes_html(run.provenance);

  h << "<h2>Can the numbers be "
       "trusted?</h2><table><tr><th>check</th><th>value</th><th>note</th></tr>"
    << "<tr><td>Lyapunov bound V₂(t) ≤ V₂(0)·e<sup>−" << format_metric(ly["rate"].get<double>())
    << " t</sup></td><td class="
    << (outcome == "holds"      ? "ok"
        : outcome == "violated" ? "bad"
                                : "na")
    << ">" << html_escape(outcome) << "</td><td>" << html_escape(ly["why"].get<std::string>())
    << ". " << html_escape(ly["rate_reason"].get<std::string>()) << doc_note(ly) << "</td></tr>"
    << "<tr><td>worst excess over the bound (relative)</td>" << cell(ly["worst_violation"])
    << "<td>tolerance " << format_metric(ly["tolerance"].get<double>()) << "</td></tr>"
    << "<tr><td>energy drift (relative)</td>" << cell(m["energy_drift"]["relative"]) << "<td>"
    << html_escape(m["energy_drift"]["why"].get<std::string>()) << doc_note(m["energy_drift"])
    << "</td></tr>"
    << "<tr><td>integration</td><td>" << html_escape(integration_method(solver)) << "</td><td>"
    << html_escape(solver.value("method_reason", std::string())) << "; rtol "
    << format_metric(solver["rtol"].get<double>()) << ", atol "
    << format_metric(solver["atol"].get<double>()) << "; " << solver["steps"].get<long>()
    << " steps, " << solver["rhs_evals"].get<long>() << " right-hand sides, "
    << solver["jacobian_evals"].get<long>() << " Jacobians, "
    << solver["error_test_fails"].get<long>() << " error-test and "
    << solver["nonlinear_conv_fails"].get<long>() << " convergence failures</td></tr></table>";
  return h.str();
}

// A job's value as the job writes it: numbers shortest round trip (0.35, not toml++'s
// 0.34999999999999998), arrays and inline tables item by item, the rest as TOML prints it.
std::string value_text(const toml::node& node) {
  if (const auto* f = node.as_floating_point()) return format_number(f->get());
  if (const auto* a = node.as_array()) {
    std::string text = "[";
    for (std::size_t i = 0; i < a->size(); ++i) text += (i ? ", " : "") + value_text((*a)[i]);
    return text + "]";
  }
  if (const auto* t = node.as_table()) {
    std::string text = "{";
    for (const auto& [key, item] : *t)
      text += (text.size() > 1 ? ", " : " ") + std::string(key.str()) + " = " + value_text(item);
    return text + " }";
  }
  std::ostringstream text;
  node.visit([&](const auto& value) { text << value; });
  return text.str();
}

// Every value of a resolved job by its dotted key ("controller.c1" -> "20"), as the job writes it.
std::map<std::string, std::string> job_values(const Job& job) {
  std::map<std::string, std::string> out;
  toml::table parsed;
  try {
    parsed = toml::parse(resolved_job_toml(job));
  } catch (const toml::parse_error& e) {
    // Our own writer's output, which parses back (job_test, the fuzz target): a bug otherwise.
    std::fprintf(stderr, "boomsim: internal error: the resolved job does not parse: %s\n",
                 std::string(e.description()).c_str());
    std::abort();
  }
  const std::function<void(const toml::table&, const std::string&)> walk =
      [&](const toml::table& t, const std::string& prefix) {
        for (const auto& [key, node] : t) {
          const std::string path =
              prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
          if (const toml::table* sub = node.as_table()) {
            walk(*sub, path);
          } else {
            out[path] = value_text(node);
          }
        }
      };
  walk(parsed, "");
  return out;
}

// The metrics a comparison leads with: label, metric path, unit; lower is better for each.
struct KeyMetric {
  const char* label;
  const char* path;
  const char* unit;
};
constexpr KeyMetric kKeyMetrics[] = {
    {"θ₂ settling time", "settling_time.theta2", "s"},
    {"platform settling time", "settling_time.platform", "s"},
    {"θ₂ max |error|", "max_abs.theta2", "rad"},
    {"θ₂ RMS error", "rms.theta2", "rad"},
    {"platform max distance from reference", "max_abs.platform", "m"},
    {"platform residual after settling (max)", "max_abs_after_settle.platform", "m"},
    {"platform final distance", "final.platform", "m"},
    {"peak deflection, boom 1", "peak_deflection.boom1.value", "m"},
    {"peak deflection, boom 2", "peak_deflection.boom2.value", "m"},
    {"peak joint torque |Q₁|", "peak_joint_torque.Q1", "N m"},
    {"peak joint torque |Q₂|", "peak_joint_torque.Q2", "N m"},
};

// "+0.012 (+4.1 %) worse": a run's value against the first run's, where lower is better. A base
// within `floor` of 0 (the solver's resolution) has no relative change to speak of: "from ~0".
std::string change_cell(const json& base, const json& v, double floor) {
  if (!base.is_number() || !v.is_number()) return "<td class=na>—</td>";
  const double b = base.get<double>(), x = v.get<double>(), d = x - b;
  std::string text = (d > 0 ? "+" : "") + format_metric(d);
  if (std::abs(b) <= floor) {
    if (d != 0) text += " (from ~0)";
  } else {
    char rel[48];
    std::snprintf(rel, sizeof rel, " (%+.3g %%)", 100 * d / std::abs(b));
    text += rel;
  }
  // Within rounding of each other: the same.
  if (std::abs(d) <= 1e-12 * std::max(std::abs(b), std::abs(x)) || d == 0)
    return "<td class=num>" + html_escape(text) + " same</td>";
  return d < 0 ? "<td class=\"num ok\">" + html_escape(text) + " better</td>"
               : "<td class=\"num bad\">" + html_escape(text) + " worse</td>";
}

std::string value_cell(const json& metrics, const std::string& path, const json& v) {
  if (v.is_null() && !why_null(metrics, path).empty())
    return "<td class=na title=\"" + html_escape(why_null(metrics, path)) + "\">not settled</td>";
  return cell(v);
}

std::string comparison(const std::vector<ReportRun>& runs) {
  std::ostringstream h;
  // 1. What differs between the jobs.
  std::vector<std::map<std::string, std::string>> values;
  for (const ReportRun& r : runs) values.push_back(job_values(r.job));
  std::set<std::string> keys;
  for (const auto& v : values)
    for (const auto& [k, _] : v) keys.insert(k);
  std::vector<std::string> differing;
  for (const std::string& k : keys) {
    if (k == "name") continue;  // every run has its own
    const auto first = values.front().find(k);
    for (const auto& v : values) {
      const auto it = v.find(k);
      if ((it == v.end()) != (first == values.front().end()) ||
          (it != v.end() && it->second != first->second)) {
        differing.push_back(k);
        break;
      }
    }
  }
  h << "<h2>What differs between the jobs</h2>";
  if (differing.empty()) {
    h << "<p class=note>Nothing: the resolved jobs are the same but for their names.</p>";
  } else {
    h << "<table class=differs><tr><th>job key</th>";
    for (const ReportRun& r : runs) h << "<th>" << html_escape(r.label) << "</th>";
    h << "</tr>";
    for (const std::string& k : differing) {
      h << "<tr><td>" << html_escape(k) << "</td>";
      for (const auto& v : values) {
        const auto it = v.find(k);
        h << "<td>" << (it == v.end() ? "—" : html_escape(it->second)) << "</td>";
      }
      h << "</tr>";
    }
    h << "</table>";
  }
  // 2. The key metrics, with units, and each run's change against the first.
  std::vector<std::map<std::string, json>> flat;
  for (const ReportRun& r : runs) flat.push_back(flatten_metrics(r.metrics));
  const auto get = [&](std::size_t i, const std::string& path) {
    const auto it = flat[i].find(path);
    return it == flat[i].end() ? json() : it->second;
  };
  h << "<h2>Key metrics</h2><p class=note>Change: each run against the first ("
    << html_escape(runs.front().label)
    << "), absolute and relative; lower is better for every one of these.</p><table "
       "class=key><tr><th>metric</th><th>unit</th>";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    h << "<th>" << html_escape(runs[i].label) << "</th>";
    if (i > 0) h << "<th>change</th>";
  }
  h << "</tr>";
  // The first run's resolution: a value within it is zero as far as the run can tell.
  const json& base = runs.front().metrics;
  const double floor =
      base.contains("settling_noise_floor") && base["settling_noise_floor"].is_number()
          ? base["settling_noise_floor"].get<double>()
          : 0.0;
  for (const KeyMetric& k : kKeyMetrics) {
    h << "<tr><td>" << k.label << "</td><td>" << k.unit << "</td>";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      h << value_cell(runs[i].metrics, k.path, get(i, k.path));
      if (i > 0) h << change_cell(get(0, k.path), get(i, k.path), floor);
    }
    h << "</tr>";
  }
  h << "<tr><td>Lyapunov check</td><td></td>";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    h << "<td>" << html_escape(lyapunov_outcome(runs[i].metrics["lyapunov_check"])) << "</td>";
    if (i > 0) h << "<td></td>";
  }
  h << "</tr></table>" << sway_comparison(runs);
  // 3. Every metric, folded.
  h << "<details><summary>All " << flat.front().size()
    << " metrics side by side</summary><table><tr><th>metric</th>";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    h << "<th>" << html_escape(runs[i].label) << "</th>";
    if (i > 0) h << "<th>Δ " << html_escape(runs[i].label) << "</th>";
  }
  h << "</tr>";
  for (const auto& [path, value] : flat.front()) {
    if (path.rfind("units.", 0) == 0) continue;
    h << "<tr><td>" << html_escape(path) << "</td>" << value_cell(runs[0].metrics, path, value);
    for (std::size_t i = 1; i < runs.size(); ++i) {
      const json v = get(i, path);
      h << value_cell(runs[i].metrics, path, v);
      h << (value.is_number() && v.is_number() ? cell(v.get<double>() - value.get<double>())
                                               : std::string("<td class=na>—</td>"));
    }
    h << "</tr>";
  }
  h << "</table></details>";
  return h.str();
}

}  // namespace

std::string html_escape(const std::string& s) {
  return render::escape_xml(s);
}

std::string base64(std::string_view bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += {table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], table[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += {table[v >> 18], table[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += {table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], '='};
  }
  return out;
}

const char* report_style() {
  return R"(
:root { --ink: #1b1f24; --muted: #5b6470; --line: #d8dde3; --accent: #0072b2; --ok: #18794e;
        --bad: #b42318; --bg: #f7f8fa; }
* { box-sizing: border-box; }
body { font: 15px/1.5 -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif;
       color: var(--ink); background: var(--bg); margin: 0; }
main { max-width: 1120px; margin: 0 auto; padding: 28px 28px 60px; background: #fff; }
h1 { font-size: 26px; margin: 0 0 4px; }
h2 { font-size: 19px; margin: 34px 0 10px; padding-bottom: 4px; border-bottom: 2px solid var(--line); }
.sub { color: var(--muted); margin: 0 0 18px; }
.cards { display: grid; grid-template-columns: repeat(auto-fit, minmax(220px, 1fr)); gap: 12px; }
.card { border: 1px solid var(--line); border-radius: 8px; padding: 12px 14px; }
.card .k { color: var(--muted); font-size: 13px; }
.card .v { font-size: 20px; font-weight: 600; }
.card.ok .v { color: var(--ok); } .card.bad .v { color: var(--bad); }
.card.na .v { color: var(--muted); } .card .why { font-size: 12px; font-weight: 400; }
table { border-collapse: collapse; width: 100%; font-size: 14px; margin: 6px 0; }
th, td { padding: 5px 8px; border-bottom: 1px solid var(--line); text-align: left; }
th { background: #f0f2f5; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; font-family: ui-monospace, Menlo, monospace; }
td.ok { color: var(--ok); font-weight: 600; } td.bad { color: var(--bad); font-weight: 600; }
td.na { color: var(--muted); text-align: right; }
tr:nth-child(even) td { background: #fafbfc; }
.figs { display: grid; grid-template-columns: repeat(auto-fit, minmax(480px, 1fr)); gap: 16px; }
figure { margin: 0; border: 1px solid var(--line); border-radius: 6px; padding: 6px; }
figure img, video { width: 100%; height: auto; display: block; }
figcaption { color: var(--muted); font-size: 13px; padding: 4px 2px 0; }
pre { background: #f4f5f7; border: 1px solid var(--line); border-radius: 6px; padding: 10px;
      font-size: 12.5px; overflow-x: auto; }
.note { color: var(--muted); font-size: 13px; }
@media print { body { background: #fff; } main { padding: 0; max-width: none; }
  figure, table, .card { break-inside: avoid; } h2 { break-after: avoid; } }
)";
}

std::string format_metric(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

tl::expected<std::string, std::string> render_report(const std::vector<ReportRun>& runs,
                                                     const fs::path& figure_folder,
                                                     const std::vector<std::string>& figure_names) {
  const ReportRun& first = runs.front();
  const sim::Scenario& s = first.job.scenario;
  std::ostringstream h;
  std::string title =
      runs.size() == 1 ? first.job.name : "comparison of " + std::to_string(runs.size()) + " runs";
  h << "<!doctype html><html lang=en><head><meta charset=utf-8>"
    << "<meta name=viewport content=\"width=device-width, initial-scale=1\">"
    << "<title>boomsim report: " << html_escape(title) << "</title><style>" << report_style()
    << "</style></head><body><main>";
  h << "<h1>boomsim report: " << html_escape(title) << "</h1><p class=sub>";
  if (runs.size() == 1) {
    h << "Folding-boom aerial platform, model <b>" << sim::to_string(s.vehicle.model)
      << "</b>, controller <b>" << sim::to_string(s.controller.kind)
      << "</b> (c1 = " << format_metric(s.controller.c1)
      << ", c2 = " << format_metric(s.controller.c2) << ", actuation "
      << sim::to_string(s.controller.actuation) << "), reference <b>"
      << sim::to_string(s.reference.kind()) << "</b>, " << format_metric(s.solver.duration)
      << " s simulated.";
    if (s.controller.kind == sim::ControllerKind::plugin && s.controller.plugin.host) {
      h << " The law is <b>" << html_escape(s.controller.plugin.host->name)
        << "</b>, handed to the run in its own process and called once a tick.";
    } else if (s.controller.kind == sim::ControllerKind::plugin) {
      const sim::PluginSettings& plugin = s.controller.plugin;
      h << " The law is the plug-in <b>" << html_escape(plugin.library) << "</b> (SHA-256 "
        << html_escape(plugin.sha256) << "), parameters ";
      for (std::size_t i = 0; i < plugin.parameters.size(); ++i) {
        h << (i ? ", " : "") << html_escape(plugin.parameters[i].first) << " = "
          << format_number(plugin.parameters[i].second);
      }
      h << (plugin.parameters.empty() ? "none." : ".");
    }
  } else {
    for (std::size_t i = 0; i < runs.size(); ++i) {
      h << (i ? ", " : "Runs: ") << "<b>" << html_escape(runs[i].label) << "</b>";
    }
  }
  h << "</p>" << warnings_html(runs);
  h << (runs.size() == 1 ? single_run(first) : comparison(runs));

  h << "<h2>Figures</h2><div class=figs>";
  int shown = 0;
  for (const std::string& name : figure_names) {
    fs::path file = figure_folder / (name + ".png");
    std::string mime = "image/png";
    if (!present(file)) {
      file = figure_folder / (name + ".svg");
      mime = "image/svg+xml";
    }
    if (!present(file)) continue;
    auto data = read_file(file);
    if (!data) return tl::unexpected(data.error());
    h << "<figure><img alt=\"" << html_escape(name) << "\" src=\"data:" << mime << ";base64,"
      << base64(*data) << "\"><figcaption>" << html_escape(name) << "</figcaption></figure>";
    ++shown;
  }
  h << "</div>";
  if (shown == 0) h << "<p class=note>No figures were drawn for this report (see --only).</p>";
  if (fs::exists(figure_folder / "video.mp4")) {
    // The first still (still_<t>.png, from the video stage) is the poster, inlined.
    std::vector<fs::path> stills;
    for (const auto& entry : fs::directory_iterator(figure_folder)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("still_", 0) == 0 && entry.path().extension() == ".png") {
        stills.push_back(entry.path());
      }
    }
    std::sort(stills.begin(), stills.end());
    h << "<h2>Video</h2><video controls preload=metadata src=\"video.mp4\"";
    if (!stills.empty()) {
      auto poster = read_file(stills[0]);
      if (!poster) return tl::unexpected(poster.error());
      h << " poster=\"data:image/png;base64," << base64(*poster) << "\"";
    }
    h << "></video><p><a href=\"video.mp4\">video.mp4</a> (opens beside this report)";
    const json& v = first.provenance.is_object() && first.provenance.contains("video")
                        ? first.provenance["video"]
                        : json();
    if (v.is_object()) {
      h << ": " << v["frames"].get<long>() << " frames; "
        << (v["exaggeration"].get<double>() == 0
                ? std::string("the booms are drawn straight: the run's deflection stays below "
                              "what the solver resolves (said on every frame)")
                : "deflections drawn " + format_metric(v["exaggeration"].get<double>()) +
                      "&times; (the factor is on every frame)");
    }
    h << "</p>";
  } else {
    h << "<p class=note>No video in this run.</p>";
  }

  for (const ReportRun& run : runs) {
    const json& p = run.provenance;
    h << "<h2>What was run" << (runs.size() > 1 ? ": " + html_escape(run.label) : "") << "</h2>"
      << "<table><tr><th>boomsim</th><td>"
      << html_escape(p["boomsim"]["version"].get<std::string>()) << " ("
      << html_escape(p["boomsim"]["commit"].get<std::string>())
      << (p["boomsim"].value("tree_clean", true) ? "" : ", with uncommitted changes")
      << ")</td></tr>"
      << "<tr><th>job</th><td>" << html_escape(p["job"]["source"].get<std::string>())
      << ", SHA-256 " << html_escape(p["job"]["sha256"].get<std::string>()) << "</td></tr>"
      << "<tr><th>host, times</th><td>" << html_escape(p["host"].get<std::string>()) << ", "
      << html_escape(p["started"].get<std::string>()) << " to "
      << html_escape(p["finished"].get<std::string>()) << "</td></tr><tr><th>wall time</th><td>";
    for (auto it = p["wall_seconds"]["stages"].begin(); it != p["wall_seconds"]["stages"].end();
         ++it) {
      h << html_escape(it.key()) << " " << format_metric(it.value().get<double>()) << " s; ";
    }
    h << "</td></tr><tr><th>libraries</th><td>";
    for (auto it = p["libraries"].begin(); it != p["libraries"].end(); ++it) {
      if (it.value().is_string()) {
        h << html_escape(it.key()) << " " << html_escape(it.value().get<std::string>()) << "; ";
      }
    }
    h << "</td></tr></table><details><summary>The resolved job (every parameter)</summary><pre>"
      << html_escape(p["job"]["resolved"].get<std::string>()) << "</pre></details>";
  }
  h << "</main></body></html>\n";
  return h.str();
}

}  // namespace boomsim::server
