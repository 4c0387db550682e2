// The spool client: boomsim submit | status | list | wait | cancel | fetch | logs.
#pragma once

#include <string>
#include <vector>

namespace boomsim::server {

int command_submit(const std::vector<std::string>& args);
int command_status(const std::vector<std::string>& args);
int command_list(const std::vector<std::string>& args);
int command_wait(const std::vector<std::string>& args);
int command_cancel(const std::vector<std::string>& args);
int command_fetch(const std::vector<std::string>& args);
int command_logs(const std::vector<std::string>& args);

}  // namespace boomsim::server
