// report.html's headline cards: what a person reads first of one run (its envelope, how it
// tracked: a path's tracking or the settling of a move, the Lyapunov check, torque, solver, sway,
// stability, cylinders).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "server/outputs/report.h"

namespace boomsim::server {

// One card: its title (escaped here) and its value (HTML, as given), with a class (ok, bad, na).
std::string card(const std::string& key, const std::string& value, const std::string& cls = "");

// "holds", "violated" or "not applicable" (older metrics: from `passed`).
std::string lyapunov_outcome(const nlohmann::json& ly);

// The cards of one run, in their <div class=cards>. A platform path's run leads with the tracking
// of the path (cross-track and along-track peaks after the first second, each waypoint's
// distance when due); a run without a path with the settling of θ₂ and of the platform. A card
// never claims more than the run shows: what it did not measure says so.
std::string headline_cards(const ReportRun& run);

}  // namespace boomsim::server
