// Frequencies a user can check, in manifest.json ("frequencies") and the report: each boom's
// cantilever modes with its tip mass (clamped-free booms) and the closed loop's lowest lightly
// damped modes at the initial pose (every job).
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/simulate.h"

namespace boomsim::server {

// How many of the loop's lightly damped modes are listed, the lowest first.
inline constexpr std::size_t kListedLoopModes = 4;

// {"cantilever": {"applies", boom1/boom2: {tip_mass, mu, lambda, f_hz, omega}} or why not,
//  "loop_modes": {"valid", "damping_below", "modes": [{frequency_hz, damped_frequency_hz,
//  damping, eigenvalue}], "lowest": the same for the lowest oscillating modes whatever their
//  damping}}. The loop is `scenario`'s as simulate() builds it, linearised at
// t = 0 by sim::loop_spectrum; a mode is a pair λ, λ̄ with Im λ > 0 and ζ = −Re λ/|λ| below
// sim::kLightDamping; frequency_hz = |λ|/2π (undamped), damped_frequency_hz = Im λ/2π.
nlohmann::json frequencies_json(const sim::Scenario& scenario);

// The report's section on them, from manifest.json's "frequencies"; empty when absent (a run
// from before they were recorded).
std::string frequencies_html(const nlohmann::json& provenance);

}  // namespace boomsim::server
