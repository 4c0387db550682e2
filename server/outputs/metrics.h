// metrics.json: how well a run tracked, what it cost in deflection and force, and whether the
// paper's Lyapunov claim held — computed from the Trajectory, for CI thresholds and the report.
#pragma once

#include <nlohmann/json.hpp>

#include "server/job/job.h"
#include "sim/trajectory.h"

namespace boomsim::server {

// The settling band: an error has settled once it stays within this fraction of its peak, or
// within kNoiseFloorAtols × atol (errors the integrator cannot resolve), whichever is larger.
inline constexpr double kSettlingBand = 0.02;
inline constexpr double kNoiseFloorAtols = 100;
// An error is settled only if it stays in the band for at least this fraction of the run after
// its last exit: one that leaves the band later has no settling time (null, "not settled within
// the run"), never the run's duration.
inline constexpr double kSettledFraction = 0.1;
// The Lyapunov check ignores times where the bound has fallen below this fraction of V2(0)
// (rounding noise of the integration), and tolerates this relative excess.
inline constexpr double kLyapunovFloor = 1e-12;
inline constexpr double kLyapunovTolerance = 1e-3;

nlohmann::json compute_metrics(const Job& job, const sim::Trajectory& trajectory);

// Every number, boolean or null of a metrics object by its dotted path ("settling_time.theta2").
// Why a metric is null, where metrics.json says (settling times, the Lyapunov check); empty if not.
std::string why_null(const nlohmann::json& metrics, const std::string& path);

std::map<std::string, nlohmann::json> flatten_metrics(const nlohmann::json& metrics);

}  // namespace boomsim::server
