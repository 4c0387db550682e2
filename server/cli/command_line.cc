#include "server/cli/command_line.h"

namespace boomsim::server {

CommandLine parse_command_line(const std::vector<std::string>& args,
                               const std::set<std::string>& accepted,
                               const std::set<std::string>& flags) {
  CommandLine out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (!args[i].starts_with("-")) {
      out.positional.push_back(args[i]);
    } else if (flags.count(args[i])) {
      out.flags.insert(args[i]);
    } else if (!accepted.count(args[i])) {
      throw UsageError{"unknown option " + args[i]};
    } else if (i + 1 >= args.size()) {
      throw UsageError{args[i] + " needs a value"};
    } else {
      out.options[args[i]] = args[i + 1];
      ++i;
    }
  }
  return out;
}

}  // namespace boomsim::server
