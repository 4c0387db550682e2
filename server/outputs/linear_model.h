// `boomsim linearize`'s outputs: linear.json (the plant and the closed loop with their signals,
// units, the operating point, poles and modes), the printed summary, and what the Bode figures
// are drawn from.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "render/bode_figure_spec.h"
#include "sim/linearize.h"

namespace boomsim::server {

// {"frequency_hz": |λ|/2π, "damped_frequency_hz": Im λ/2π, "damping": ζ, "eigenvalue": [re, im]}:
// a mode as linear.json and manifest.json's loop modes both write it.
nlohmann::json mode_json(const sim::Mode& mode);

// linear.json: {"job", "at", "scheme", "notes", "operating_point", "plant", "closed_loop"}, each
// system {"states", "inputs", "outputs" (name, unit), "A", "B", "C", "D" (rows), "poles",
// "modes"}, the closed loop with its "E1", "E2" (ξ = y − E1 r − E2 ṙ).
nlohmann::json linear_json(const sim::Linearization& model, const std::string& job);

// The summary printed on stdout: each system's size and its modes.
std::string linear_summary(const sim::Linearization& model, const std::string& job);

// Both systems' frequency responses over the decades around their poles, for the render
// module's draw_bode_figures.
render::BodeFigureData bode_data(const sim::Linearization& model, const render::FigureSpec& spec);

}  // namespace boomsim::server
