// `boomsim study ...`: the commands of studies (study files, their folders, their runs).
#pragma once

#include <string>
#include <vector>

namespace boomsim::server {

extern const char* const kStudyHelp;

// `args` are the words after "study".
int command_study(const std::vector<std::string>& args);

}  // namespace boomsim::server
