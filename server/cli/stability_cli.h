// `boomsim stability`: the chassis's static load cases along a job's reference (EN 280's style),
// written as stability.json, stability.csv and the margin figure, summarised on stdout.
#pragma once

#include <string>
#include <vector>

namespace boomsim::server {

extern const char* const kStabilityHelp;

// `args` are the words after "stability".
int command_stability(const std::vector<std::string>& args);

}  // namespace boomsim::server
