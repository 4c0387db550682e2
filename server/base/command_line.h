// The words of one boomsim command: positional arguments, --options with a value, --flags.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "server/base/text.h"

namespace boomsim::server {

// A command used wrongly: the message is printed with the usage, exit code 1.
struct UsageError {
  std::string message;
};

struct CommandLine {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  std::set<std::string> flags;
  std::optional<std::string> get(const std::string& name) const {
    const auto it = options.find(name);
    return it == options.end() ? std::nullopt : std::optional<std::string>(it->second);
  }
  bool has(const std::string& flag) const { return flags.count(flag) > 0; }
};

// `accepted` options take a value; `flags` take none. Anything else starting with '-' is a
// UsageError.
CommandLine parse_command_line(const std::vector<std::string>& args,
                               const std::set<std::string>& accepted,
                               const std::set<std::string>& flags = {});

// The option's value as a whole number from lo to hi (nullopt when absent); anything else is a
// UsageError naming the option and what it accepts.
std::optional<long> integer_option(const CommandLine& cl, const std::string& name, long lo,
                                   long hi);
// The same for a finite number, e.g. seconds.
std::optional<double> number_option(const CommandLine& cl, const std::string& name, double lo,
                                    double hi);

}  // namespace boomsim::server
