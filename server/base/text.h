// Text from users, read and shown safely: whole numbers parsed strictly, control characters
// escaped before they reach a terminal or a log, and the rule for names that become folders.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace boomsim::server {

// A whole number from lo to hi in `text`, or nullopt; no sign games, no trailing text.
std::optional<long> parse_integer(const std::string& text, long lo, long hi);

// `text` with every control character written as \xNN, so that it can be printed as it is.
std::string printable(std::string_view text);

// A name of 1 to 64 letters, digits, '-', '_' or '.', not starting with '.' or '-': it names an
// output folder (jobs and studies).
bool valid_name(std::string_view name);

}  // namespace boomsim::server
