// The one command-line parser of boomsim and boomsimd.
#include "server/base/command_line.h"

#include <charconv>
#include <cmath>
#include <sstream>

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

std::optional<long> integer_option(const CommandLine& cl, const std::string& name, long lo,
                                   long hi) {
  const std::optional<std::string> text = cl.get(name);
  if (!text) return std::nullopt;
  const std::optional<long> value = parse_integer(*text, lo, hi);
  if (!value) {
    throw UsageError{name + ": expected a whole number from " + std::to_string(lo) + " to " +
                     std::to_string(hi) + ", got '" + *text + "'"};
  }
  return value;
}

std::optional<double> number_option(const CommandLine& cl, const std::string& name, double lo,
                                    double hi) {
  const std::optional<std::string> text = cl.get(name);
  if (!text) return std::nullopt;
  double value = 0;
  const char* end = text->data() + text->size();
  const auto [ptr, ec] = std::from_chars(text->data(), end, value);
  if (text->empty() || ec != std::errc() || ptr != end || !std::isfinite(value) || value < lo ||
      value > hi) {
    std::ostringstream accepted;
    accepted << "a number from " << lo << " to " << hi;
    throw UsageError{name + ": expected " + accepted.str() + ", got '" + *text + "'"};
  }
  return value;
}

}  // namespace boomsim::server
