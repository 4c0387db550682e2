// `boomsim linearize`: the plant and the closed loop of a job linearised at one time of its run,
// written as linear.json and Bode figures, summarised on stdout.
#pragma once

#include <string>
#include <vector>

namespace boomsim::server {

extern const char* const kLinearizeHelp;

// `args` are the words after "linearize".
int command_linearize(const std::vector<std::string>& args);

}  // namespace boomsim::server
