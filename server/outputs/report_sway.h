// The platform's sway and the frequencies of a run as cells of a table: what a report of several
// runs (a comparison, a study) shows of each, one run a row or a column. For clamped-free booms
// the numbers of metrics.json's platform_sway and manifest.json's frequencies; for pinned-pinned
// ones "does not apply" (the platform does not sway) with the reason, never a number the run
// does not have.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/outputs/report.h"

namespace boomsim::server {

// The columns, each with its unit ("" for none).
struct SwayColumn {
  const char* label;
  const char* unit;
};
const std::vector<SwayColumn>& sway_columns();

// Whether metrics.json's platform_sway applies (clamped-free booms).
bool sway_applies(const nlohmann::json& metrics);

// The last move's window of platform_sway.after (the move's end, or the last path segment's),
// null where no move ends within the run.
const nlohmann::json* last_move_window(const nlohmann::json& sway);

// One run's cells (<td>...</td>), one per column: the peak and RMS of the sway, the residual
// after the last move, each boom's peak tip deflection, each boom's first cantilever frequency
// with its tip mass, and the closed loop's lowest lightly damped mode at t = 0 (for every run).
std::vector<std::string> sway_cells(const nlohmann::json& metrics,
                                    const nlohmann::json& provenance);

// A comparison's section: metric rows, a column per run; empty when no run's booms are
// clamped-free (nothing sways).
std::string sway_comparison(const std::vector<ReportRun>& runs);

// One run's report, after its frequencies: for clamped-free booms with payload steps, each
// step's cantilever frequencies with the new tip masses (manifest.json's
// frequencies.cantilever.after_payload_steps); empty otherwise.
std::string payload_modes_html(const nlohmann::json& provenance);

}  // namespace boomsim::server
