// report.html's cards of a hydraulic run: per cylinder, its peak chamber pressure against the
// relief, the time at the relief, at a stroke end and with the spool saturated, its peak speeds
// against the valve's limits and the pump's energy (metrics.json hydraulics.cylinderN).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace boomsim::server {

// The cards, one per cylinder; "" for a run without cylinders (no `hydraulics` metrics, or
// `applies` false). A card is "bad" where a pressure reached the relief or a cylinder its stroke's
// end, "ok" where neither happened and no spool saturated, plain otherwise.
std::string hydraulic_cards(const nlohmann::json& metrics);

}  // namespace boomsim::server
