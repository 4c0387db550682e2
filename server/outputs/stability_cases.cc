// `boomsim stability`'s files and summary, from sim::evaluate_stability_cases.
#include "server/outputs/stability_cases.h"

#include <sstream>

#include "server/base/number_format.h"
#include "server/outputs/report.h"

namespace boomsim::server {

using nlohmann::json;

namespace {

const sim::StabilityPoint& worst_point(const sim::StabilityCaseResult& c) {
  return c.points[c.worst];
}

const char* lighter_pad(const sim::SupportReactions& r) {
  return r.rear_lighter ? "rear" : "front";
}
const char* tipping_line(const sim::SupportReactions& r) {
  return r.rear_lighter ? "front" : "rear";
}

std::vector<std::string> notes(const sim::Scenario& s, const sim::StabilityStudy& study) {
  std::vector<std::string> out = {
      "static: each pose of the reference at rest, the booms held at their joints and their "
      "modes deflected under the case's loads",
      "the cases imitate EN 280's (overload factor, manual force, wind); their figures are "
      "[envelope] keys to check against the standard that applies",
      "the manual force acts at the platform point (the model has no basket height)",
      "vehicle.load is all that is at the platform (the basket too): the overload factor scales "
      "it whole; an empty platform is the same job with vehicle.load set to the basket's mass"};
  if (s.vehicle.model != sim::ModelVariant::full) {
    out.push_back(std::string("vehicle.model = \"") + to_string(s.vehicle.model) +
                  "\": gravity does not bend the modes in its equations, so the poses are those "
                  "of rigid booms (but for the booms' wind)");
  }
  if (s.envelope.case_wind_speed != 0 && !study.booms_catch_wind) {
    out.push_back(
        "the booms catch no wind: [disturbance] boom_area_per_length = 0 (the basket's area "
        "only)");
  }
  return out;
}

}  // namespace

bool stability_holds(const sim::Scenario& scenario, const sim::StabilityStudy& study) {
  const auto& worst = study.cases[study.worst_case];
  return worst_point(worst).reactions.margin >= scenario.envelope.min_stability_margin;
}

json stability_cases_json(const sim::Scenario& scenario, const sim::StabilityStudy& study,
                          const std::string& job) {
  json cases = json::array();
  for (const sim::StabilityCaseResult& c : study.cases) {
    const sim::StabilityPoint& w = worst_point(c);
    cases.push_back({{"name", c.load_case.name},
                     {"description", c.load_case.description},
                     {"load", scenario.vehicle.load * c.load_case.load_factor},
                     {"manual_force", c.load_case.manual_force},
                     {"wind_speed", c.load_case.wind_speed},
                     {"min_margin", w.reactions.margin},
                     {"t", w.t},
                     {"platform", {w.platform.x(), w.platform.y()}},
                     {"lighter_pad", lighter_pad(w.reactions)},
                     {"tipping_line", tipping_line(w.reactions)},
                     {"R_rear", w.reactions.rear},
                     {"R_front", w.reactions.front}});
  }
  return {{"job", job},
          {"step", study.step},
          {"poses", study.cases.front().points.size()},
          {"limit", scenario.envelope.min_stability_margin},
          {"holds", stability_holds(scenario, study)},
          {"cases", cases},
          {"worst", study.cases[study.worst_case].load_case.name},
          {"units",
           {{"min_margin", "of the total weight"},
            {"t, step", "s"},
            {"platform", "m"},
            {"load", "kg"},
            {"manual_force, R_rear, R_front", "N (manual force and wind: + toward the front)"},
            {"wind_speed", "m/s"}}},
          {"notes", notes(scenario, study)}};
}

std::vector<CsvColumnDescription> stability_csv_columns(const sim::StabilityStudy& study) {
  std::vector<CsvColumnDescription> columns = {
      {"t", "s", "double", "the reference's time of the pose", ""}};
  for (const sim::StabilityCaseResult& c : study.cases) {
    const std::string in = ", in case " + c.load_case.name + " (" + c.load_case.description + ")";
    columns.push_back({c.load_case.name + ".x", "m", "double", "the platform's x" + in, ""});
    columns.push_back({c.load_case.name + ".y", "m", "double", "the platform's y" + in, ""});
    columns.push_back(
        {c.load_case.name + ".R_rear", "N", "double", "the rear support's reaction" + in, ""});
    columns.push_back(
        {c.load_case.name + ".R_front", "N", "double", "the front support's reaction" + in, ""});
    columns.push_back({c.load_case.name + ".margin", "1", "double",
                       "the stability margin, the smaller reaction over the total weight" + in,
                       ""});
  }
  return columns;
}

std::string stability_cases_csv(const sim::StabilityStudy& study) {
  std::string out;
  for (const CsvColumnDescription& c : stability_csv_columns(study))
    out += (out.empty() ? "" : ",") + c.name;
  out += "\n";
  const std::size_t rows = study.cases.front().points.size();
  for (std::size_t i = 0; i < rows; ++i) {
    out += csv_number(study.cases.front().points[i].t);
    for (const sim::StabilityCaseResult& c : study.cases) {
      const sim::StabilityPoint& p = c.points[i];
      for (double v : {p.platform.x(), p.platform.y(), p.reactions.rear, p.reactions.front,
                       p.reactions.margin})
        out += "," + csv_number(v);
    }
    out += "\n";
  }
  return out;
}

std::string stability_summary(const sim::Scenario& scenario, const sim::StabilityStudy& study,
                              const std::string& job) {
  std::ostringstream out;
  out << job << ": stability on the outriggers, " << study.cases.front().points.size()
      << " poses of the reference every " << format_metric(study.step) << " s\n";
  for (const sim::StabilityCaseResult& c : study.cases) {
    const sim::StabilityPoint& w = worst_point(c);
    out << "  " << c.load_case.name << " (" << c.load_case.description << "): smallest margin "
        << format_metric(w.reactions.margin) << " at t = " << format_metric(w.t)
        << " s, platform at [" << format_metric(w.platform.x()) << ", "
        << format_metric(w.platform.y()) << "] m, the " << lighter_pad(w.reactions)
        << " pad lightest (tipping over the " << tipping_line(w.reactions) << ")\n";
  }
  const sim::StabilityCaseResult& worst = study.cases[study.worst_case];
  const double margin = worst_point(worst).reactions.margin;
  out << "worst: " << worst.load_case.name << ", margin " << format_metric(margin)
      << (stability_holds(scenario, study) ? " >= " : " < ")
      << "envelope.min_stability_margin = " << format_metric(scenario.envelope.min_stability_margin)
      << (stability_holds(scenario, study) ? ": the vehicle stays on its outriggers in every case"
          : margin < 0                     ? ": the vehicle tips in this case (a pad lifts)"
                                           : ": it stands, but with less margin than the limit")
      << "\n";
  for (const std::string& note : notes(scenario, study)) out << "note: " << note << "\n";
  return out.str();
}

}  // namespace boomsim::server
