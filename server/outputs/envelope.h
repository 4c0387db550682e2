// The envelope's outcome as the run's files say it: metrics.json's and manifest.json's "ended"
// and "envelope", the lines the CLI prints and the report shows.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sim/simulate.h"

namespace boomsim::server {

// "envelope" where the envelope stopped the run, "end" where it ran to its duration.
const char* run_ended(const sim::EnvelopeOutcome& envelope);

// {"on_violation", "stopped", "stopped_at", "checked" (the limits in force), "violations": [...],
//  "peak_platform_speed", "peak_platform_accel", "lowest_point"}.
nlohmann::json envelope_json(const sim::Scenario& scenario, const sim::Trajectory& trajectory);

// The chassis's stability over the run: the smallest margin, when, and which pad it leaves the
// least on; "applies": false without [vehicle.chassis].
nlohmann::json stability_json(const sim::Scenario& scenario, const sim::Trajectory& trajectory);

// What stopped a run, from its manifest.json: its first violation's line.
std::string what_stopped(const nlohmann::json& manifest);

// One line: "lowest point below envelope.ground = -2 m from t = 3.41 s (boom 2 at 3.1 m from its
// root); worst -19.5 m at t = 6 s; 2.6 s outside".
std::string violation_line(const sim::EnvelopeViolation& v);

}  // namespace boomsim::server
