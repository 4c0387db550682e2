// `boomsim stability`'s outputs: stability.json (each load case's smallest margin, when, where
// and over which line; the worst case), stability.csv (every pose of every case), the printed
// summary (the figure: render/stability_figures.h).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/outputs/csv_metadata.h"
#include "sim/stability_cases.h"

namespace boomsim::server {

// {"job", "step", "limit" (envelope.min_stability_margin), "holds", "cases": [{"name",
//  "description", "load", "manual_force", "wind_speed", "min_margin", "t", "platform",
//  "lighter_pad", "tipping_line", "R_rear", "R_front"}], "worst", "notes"}.
nlohmann::json stability_cases_json(const sim::Scenario& scenario, const sim::StabilityStudy& study,
                                    const std::string& job);

// t, then per case <name>.x, <name>.y (the platform), <name>.R_rear, <name>.R_front [N] and
// <name>.margin: one row per pose.
std::string stability_cases_csv(const sim::StabilityStudy& study);
// Its columns, for its header and its CSVW metadata (csv_metadata.h).
std::vector<CsvColumnDescription> stability_csv_columns(const sim::StabilityStudy& study);

// A line per case and the worst, against the limit.
std::string stability_summary(const sim::Scenario& scenario, const sim::StabilityStudy& study,
                              const std::string& job);

// The worst case's smallest margin is at least envelope.min_stability_margin.
bool stability_holds(const sim::Scenario& scenario, const sim::StabilityStudy& study);

}  // namespace boomsim::server
