// The job language's keys, one row each: where a key stands, which kinds of its section take it,
// its default, what it accepts and what it means. The parser's lists of accepted keys and the key
// reference (docs/JOB-KEYS.md) come from these rows.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace boomsim::server {

struct JobKey {
  std::string_view section;  // "" (top level), "vehicle", ..., "sensors.sigma" (an inline table)
  std::string_view name;
  // The kinds of the section that take the key, space-separated ("quintic platform-path"); empty:
  // every kind. `[vehicle]`'s ranges are "top-level": not in `[controller.model]`.
  std::string_view kinds;
  std::string_view default_value;  // as the reference shows it (Markdown)
  std::string_view accepted;
  std::string_view meaning;
};

// A table of the job file, as the reference heads it.
struct JobSection {
  std::string_view name;
  std::string_view default_value;
  std::string_view meaning;
};

std::span<const JobKey> job_keys();
std::span<const JobSection> job_sections();

// The keys a table of `section` of this kind accepts, in the rows' order (which is the order an
// unknown key's message lists them in). The top level ("") also takes every section's table.
std::vector<std::string_view> accepted_keys(std::string_view section, std::string_view kind = {});

// docs/JOB-KEYS.md, made from the rows.
std::string job_keys_markdown();

}  // namespace boomsim::server
